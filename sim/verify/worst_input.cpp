#include "sim/verify/worst_input.h"

#include <algorithm>
#include <random>

namespace shiftlaw::sim {

namespace {

// The tape's outputs at x and the largest of their errors as `errorOf(k, x, out_k, frac_k)`
// measures them, and which output it is.
template <typename ErrorOf>
double worstOutputError(const runtime::Tape& tape, const int64_t* x, size_t* output,
                        ErrorOf&& errorOf) {
  thread_local std::vector<int64_t> scratch, out;
  scratch.resize(tape.numSlots);
  out.resize(tape.outputs.size());
  tape.run(x, out.data(), scratch.data());
  double worst = -1;
  for (size_t k = 0; k < out.size(); ++k) {
    double e = errorOf(k, x, out[k], tape.outputs[k].frac);
    if (e > worst) {
      worst = e;
      if (output) *output = k;
    }
  }
  return worst;
}

// The search ranks inputs by approximateError; the witness's error is then computed exactly.
double rankedError(const runtime::Tape& tape, const ExactReference& exact, const int64_t* x,
                   size_t* output) {
  return worstOutputError(tape, x, output, [&](size_t k, const int64_t* v, int64_t o, int f) {
    return exact.approximateError(k, v, o, f);
  });
}

} // namespace

double inputError(const runtime::Tape& tape, const ExactReference& exact, const int64_t* x,
                  size_t* output) {
  return worstOutputError(tape, x, output, [&](size_t k, const int64_t* v, int64_t o, int f) {
    return exact.error(k, v, o, f);
  });
}

WorstInput searchWorstInput(const runtime::Tape& tape, const ExactReference& exact,
                            const std::vector<std::vector<int64_t>>& starts, uint64_t budget) {
  WorstInput best;
  size_t n = tape.inputs.size();
  auto evaluate = [&](const std::vector<int64_t>& x, size_t* output) {
    ++best.evaluations;
    return rankedError(tape, exact, x.data(), output);
  };
  // Coordinate ascent from x: each input in turn moves to the best code within kWindow or at
  // +-2^j beyond, until a round moves none.
  constexpr int64_t kWindow = 8;
  auto ascend = [&](std::vector<int64_t> x) {
    size_t output = 0;
    double err = evaluate(x, &output);
    for (bool improved = true; improved && best.evaluations < budget;) {
      improved = false;
      for (size_t i = 0; i < n && best.evaluations < budget; ++i) {
        const runtime::PortFormat& p = tape.inputs[i];
        std::vector<int64_t> deltas;
        for (int64_t d = -kWindow; d <= kWindow; ++d)
          if (d != 0) deltas.push_back(d);
        for (int64_t step = 2 * kWindow; step < p.qhi - p.qlo; step *= 2)
          deltas.insert(deltas.end(), {step, -step});
        int64_t home = x[i], bestCode = home;
        for (int64_t d : deltas) {
          int64_t code = home + d;
          if (code < p.qlo || code > p.qhi) continue;
          x[i] = code;
          size_t o = 0;
          double e = evaluate(x, &o);
          if (e > err) {
            err = e;
            output = o;
            bestCode = code;
          }
          if (best.evaluations >= budget) break;
        }
        x[i] = bestCode;
        improved = improved || bestCode != home;
      }
    }
    if (err > best.error || best.input.empty()) {
      best.error = err;
      best.input = x;
      best.output = output;
    }
  };
  for (const auto& start : starts) {
    if (best.evaluations >= budget) break;
    ascend(start);
  }
  // Then iterated local search: kick the worst input so far (about half its inputs moved by
  // up to a random power of two, small moves as likely as large ones) and climb again, until
  // the budget is spent. The floors that line up depend on the low bits, which one climb
  // cannot see past.
  std::mt19937_64 rng(0x5eed);
  while (best.evaluations < budget && !best.input.empty()) {
    std::vector<int64_t> x = best.input;
    for (size_t i = 0; i < n; ++i) {
      if (n > 1 && rng() % 2) continue;
      const runtime::PortFormat& p = tape.inputs[i];
      uint64_t span = static_cast<uint64_t>(p.qhi - p.qlo) + 1;
      int bits = 1;
      while (bits < 62 && (uint64_t(1) << bits) < span)
        ++bits;
      int64_t reach = int64_t(1) << (rng() % static_cast<uint64_t>(bits));
      int64_t d = static_cast<int64_t>(rng() % static_cast<uint64_t>(2 * reach + 1)) - reach;
      x[i] = std::clamp(x[i] + d, p.qlo, p.qhi);
    }
    ascend(std::move(x));
  }
  if (!best.input.empty()) best.error = inputError(tape, exact, best.input.data(), &best.output);
  return best;
}

} // namespace shiftlaw::sim
