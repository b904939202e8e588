// Whether a netlist fits its part: one check over every resource the target table knows (DSPs,
// logic cells, block RAMs), used by synth before it places, by run's synth stage and by the
// report's "fits the device" (issue 32: the check used to look at DSPs only, so a baseline of
// 11,090 LUTs "fit" a part of 7,680 logic cells).
//
// Before placement the logic cells are known only within bounds. An iCE40 logic cell holds one
// LUT4, one flip-flop and one carry, so a netlist needs at least max(LUTs, FFs, carries) of
// them: above the part's count it cannot fit, whatever the packer does. Below it, only nextpnr
// can tell; the placed count is then the truth.
#pragma once

#include "compiler/targets/targets.h"

#include <optional>
#include <string>
#include <vector>

namespace shiftlaw {

/// What a synthesised (or placed) netlist uses.
struct ResourceUse {
  int dsps = 0, luts = 0, ffs = 0, carries = 0, blockRams = 0;
  std::optional<int> placedLogicCells; ///< nextpnr's, when it placed the design
  /// The logic cells it needs at least: the placed count, else max(LUTs, FFs, carries).
  int logicCellsAtLeast() const;
};

/// One resource over the part's count.
struct FitProblem {
  std::string resource; ///< "DSPs", "logic cells", "block RAMs"
  int needs = 0, has = 0;
};

/// Every resource of `use` beyond `target`'s part; empty when it fits or the target is a family
/// with no part's counts (generic, xc7, ecp5: then fitKnown() is false).
std::vector<FitProblem> fitProblems(const TargetCaps& target, const ResourceUse& use);
/// Whether the target names one part, so that fitting it means something.
bool fitKnown(const TargetCaps& target);
/// "20 DSPs (the part has 8), 146 block RAMs (30)".
std::string describeFitProblems(const std::vector<FitProblem>& problems);

} // namespace shiftlaw
