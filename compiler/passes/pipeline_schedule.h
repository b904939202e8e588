// The pipeline's schedule: the clock edge after which each op's value is valid, chosen so that
// the delay registers the schedule needs hold the fewest bits (min-area retiming, the problem of
// Leiserson and Saxe, here over a DAG with the latency fixed at its minimum).
#pragma once

#include "compiler/ir/ir.h"

#include <vector>

namespace shiftlaw::passes {

struct PipelineSchedule {
  /// Per op of the module: its level (-1: a constant, never registered nor delayed).
  std::vector<int> level;
  int latency = 1;
  /// Delay-register bits of this schedule and of the as-soon-as-possible one (for reports).
  long delayBits = 0, asapDelayBits = 0;
};

/// Cycles op `op` costs: 0 for wiring, 1 for a registered op, 2 for a multiply split into
/// partial products (their sum gets a register of its own).
int pipelineCost(const ir::Module& m, const ir::Op& op);

/// The schedule at the minimum latency that needs the fewest delay-register bits, found by
/// descent from the as-soon-as-possible and as-late-as-possible schedules: moves shift one op
/// (and whatever it pushes) one cycle while the bits fall. Deterministic. `quick`: no descent,
/// the better of the two starting schedules (an estimate, for callers comparing many modules).
PipelineSchedule schedulePipeline(const ir::Module& m, bool quick = false);

} // namespace shiftlaw::passes
