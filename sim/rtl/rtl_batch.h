// Lockstep episodes through one RTL instance: the pipeline accepts a vector every cycle, so B
// episodes advance one control step in B + latency - 1 cycles instead of B * latency. Each
// vector is still checked bit for bit against the interpreter, and each episode sees exactly
// the actions it would see alone (episodes do not interact), so returns equal evaluate()'s.
#pragma once

#include "sim/controllers.h"
#include "sim/episode.h"
#include "sim/rtl/rtl_model.h"

#include <fmt/format.h>

namespace shiftlaw::sim {

template <typename Plant>
std::vector<EpisodeRecord> evaluateRtlBatched(const Plant& prototype, RtlLaw& rtl,
                                              const runtime::Tape& tape,
                                              const std::vector<uint64_t>& seeds, size_t batch) {
  std::vector<EpisodeRecord> out(seeds.size());
  const size_t ni = tape.inputs.size(), no = tape.outputs.size();
  std::vector<int64_t> scratch(tape.numSlots), ref(no);
  for (size_t first = 0; first < seeds.size(); first += batch) {
    size_t n = std::min(batch, seeds.size() - first);
    std::vector<Plant> plants(n, prototype);
    std::vector<Metrics<Plant>> metrics(n);
    std::vector<bool> active(n, true);
    for (size_t b = 0; b < n; ++b) {
      plants[b].reset(seeds[first + b]);
      metrics[b].begin(plants[b]);
      out[first + b].seed = seeds[first + b];
    }
    std::vector<int64_t> in(n * ni), res(n * no);
    std::vector<size_t> who(n);
    std::vector<int> step(n, 0);
    float obs[Plant::kObs];
    size_t live = n;
    while (live > 0) {
      size_t k = 0;
      for (size_t b = 0; b < n; ++b) {
        if (!active[b]) continue;
        plants[b].observe(obs);
        for (size_t i = 0; i < ni; ++i)
          in[k * ni + i] = quantizeInput(obs[i], tape.inputs[i]);
        who[k++] = b;
      }
      rtl.runBatch(in.data(), res.data(), static_cast<int>(k));
      for (size_t j = 0; j < k; ++j) {
        size_t b = who[j];
        tape.run(&in[j * ni], ref.data(), scratch.data());
        for (size_t o = 0; o < no; ++o)
          if (ref[o] != res[j * no + o])
            throw RtlMismatch(fmt::format(
                "RTL/interpreter mismatch in episode {} (seed) at control step {}: output {} "
                "RTL {} vs interpreter {}",
                seeds[first + b], step[b], tape.outputs[o].name, res[j * no + o], ref[o]));
        double action[Plant::kAct] = {};
        for (size_t o = 0; o < no; ++o)
          action[o] = dequantizeOutput(res[j * no + o], tape.outputs[o]);
        StepResult s = plants[b].step(action);
        metrics[b].step(plants[b], action);
        EpisodeRecord& r = out[first + b];
        r.ret += s.reward;
        ++r.steps;
        ++step[b];
        if (s.terminated || s.truncated) {
          r.terminated = s.terminated;
          metrics[b].end(plants[b], r);
          active[b] = false;
          --live;
        }
      }
    }
  }
  return out;
}

} // namespace shiftlaw::sim
