// schedule-dsp: resource-constrained list scheduling of the multiplies onto `budget` shared DSPs.
//
// Requires: widths inferred; not pipelined. Guarantees: every mul's binding gets a step
// (1..steps) and a DSP unit (0..units-1); at most `budget` muls per step, no unit used twice in
// a step; a mul's operands depend only on muls of earlier steps (everything between muls is
// combinational); the module is marked dsp-shared (the verifier checks all of it). The numbers
// do not change: a schedule only says when each product is computed. Latency = II = steps + 2:
// one cycle to take the inputs, the steps, one to register the outputs.
//
// Priority: the longest chain of multiplies from a mul to an output (critical path first),
// ties by value number, so the schedule is deterministic.
#include "compiler/passes/passes.h"

#include <algorithm>

namespace shiftlaw::passes {

using namespace ir;

Module scheduleDsp(const Module& m, int budget) {
  SHIFTLAW_ASSERT(budget >= 1, "DSP budget must be positive");
  SHIFTLAW_ASSERT(!m.stage.pipelined, "schedule-dsp on a pipelined module");
  size_t n = m.size();
  Module s = m;
  s.stage.dspShared = true;
  // lastMul[v]: the latest step among the muls v depends on (0: none), filled as muls get steps.
  // height[v]: multiplies on the longest path from v to an output.
  std::vector<int> height(n, 0);
  for (uint32_t i = n; i-- > 0;) {
    const Op& op = m.ops[i];
    int h = height[i] + (op.kind == OpKind::Mul ? 1 : 0);
    for (ValueId v : {op.a, op.b})
      if (v.valid()) height[v.index] = std::max(height[v.index], h);
  }
  std::vector<uint32_t> muls;
  for (uint32_t i = 0; i < n; ++i)
    if (m.ops[i].kind == OpKind::Mul) muls.push_back(i);
  std::vector<int> ready(n, 0); // the first step at which value i is available (0: from the inputs)
  auto readyAfter = [&](uint32_t i) {
    const Op& op = m.ops[i];
    int r = 0;
    for (ValueId v : {op.a, op.b})
      if (v.valid()) r = std::max(r, ready[v.index]);
    return r;
  };
  std::vector<bool> done(n, false);
  size_t remaining = muls.size();
  int step = 0;
  while (remaining > 0) {
    ++step;
    // Recompute readiness of every value in order (muls scheduled so far are fixed).
    for (uint32_t i = 0; i < n; ++i) {
      if (m.ops[i].kind == OpKind::Mul)
        ready[i] = done[i] ? s.ops[i].binding.step : INT32_MAX / 2;
      else
        ready[i] = readyAfter(i);
    }
    std::vector<uint32_t> candidates;
    for (uint32_t i : muls)
      if (!done[i] && readyAfter(i) < step) candidates.push_back(i);
    SHIFTLAW_ASSERT(!candidates.empty(), "no multiply is ready: a dependency cycle");
    std::stable_sort(candidates.begin(), candidates.end(),
                     [&](uint32_t a, uint32_t b) { return height[a] > height[b]; });
    int unit = 0;
    for (uint32_t i : candidates) {
      if (unit == budget) break;
      s.ops[i].binding.step = step;
      s.ops[i].binding.unit = unit++;
      done[i] = true;
      --remaining;
    }
  }
  return s;
}

} // namespace shiftlaw::passes
