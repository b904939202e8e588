// center-rounding: centres each output's accumulated rounding error on zero.
//
// Requires: each output is sat(trunc(acc)) or sat(acc). Guarantees: only the offset of the
// output trunc changes; the new offset, in [1, 2^d - 1], minimises the proven output error bound.
//
// Every internal trunc floors, so the error E(acc) = [elo, ehi] is one-sided. The output trunc
// floors (acc + k ulp) to d fewer bits, adding [k - (2^d - 1), k] ulp. The k that balances
// |elo + (k - 2^d + 1) ulp| against |ehi + k ulp| is k* = (2^d - 1)/2 - (elo + ehi)/(2 ulp):
// with no internal error this is round-half-up, and otherwise it also cancels the bias. The
// offset is never 0, even where floors on subtracted operands make the errors positive: a trunc
// with an offset is a registered op, and the output's saturation compares are registered beside
// it (early-compares), which keeps them off the last adder's path (one internal ulp at most).
#include "compiler/passes/passes.h"
#include "compiler/passes/rewrite.h"

#include <algorithm>
#include <cmath>

namespace shiftlaw::passes {

using namespace ir;

Module centerRounding(const Module& m) {
  ErrorInfo info = errorAnalysis(m);
  std::vector<int64_t> newOffset(m.size(), -1);
  for (const auto& op : m.ops) {
    if (op.kind != OpKind::Output) continue;
    const Op& sat = m.op(op.a);
    if (sat.kind != OpKind::Sat || m.op(sat.a).kind != OpKind::Trunc) continue;
    const Op& trunc = m.op(sat.a);
    int d = m.op(trunc.a).type.frac - static_cast<int>(trunc.imm0);
    if (d <= 0) {
      newOffset[sat.a.index] = 0; // nothing to round: an offset would only add error
      continue;
    }
    if (d > 60) continue;
    double ulp = std::ldexp(1.0, -m.op(trunc.a).type.frac);
    RealInterval e = info.error[trunc.a.index];
    double span = std::ldexp(1.0, d) - 1;
    double best = span / 2 - (e.lo + e.hi) / (2 * ulp);
    auto cost = [&](double k) {
      return std::max(std::fabs(e.lo + (k - span) * ulp), std::fabs(e.hi + k * ulp));
    };
    // Centring by more than one output ulp never helps, and error intervals of hopeless
    // candidate precisions can be astronomically wide (or not finite): stay within [1, span].
    double k = std::isfinite(best) ? std::clamp(std::floor(best), 1.0, span) : std::floor(span / 2);
    if (k + 1 <= span && cost(k + 1) < cost(k)) k += 1;
    newOffset[sat.a.index] = static_cast<int64_t>(k);
  }
  uint32_t index = 0;
  return rebuild(m, [&](Builder& b, Op op) -> ValueId {
    int64_t k = newOffset[index++];
    if (k >= 0) op.imm1 = k;
    return keep(b, op);
  });
}

} // namespace shiftlaw::passes
