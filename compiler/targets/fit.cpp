#include "compiler/targets/fit.h"

#include <fmt/format.h>

#include <algorithm>

namespace shiftlaw {

int ResourceUse::logicCellsAtLeast() const {
  if (placedLogicCells) return *placedLogicCells;
  return std::max({luts, ffs, carries});
}

bool fitKnown(const TargetCaps& t) {
  return t.dspBlocks >= 0 && t.logicCells >= 0 && t.blockRams >= 0;
}

std::vector<FitProblem> fitProblems(const TargetCaps& t, const ResourceUse& use) {
  std::vector<FitProblem> out;
  if (!fitKnown(t)) return out;
  auto check = [&](const char* resource, int needs, int has) {
    if (needs > has) out.push_back({resource, needs, has});
  };
  check("DSPs", use.dsps, t.dspBlocks);
  check("logic cells", use.logicCellsAtLeast(), t.logicCells);
  check("block RAMs", use.blockRams, t.blockRams);
  return out;
}

std::string describeFitProblems(const std::vector<FitProblem>& problems) {
  std::string out;
  for (size_t i = 0; i < problems.size(); ++i)
    out += fmt::format("{}{} {} ({} on the part)", i ? ", " : "", problems[i].needs,
                       problems[i].resource, problems[i].has);
  return out;
}

} // namespace shiftlaw
