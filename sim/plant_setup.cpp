#include "sim/plant_setup.h"

#include "support/diagnostics.h"

#include <cmath>

namespace shiftlaw::sim {

PlantSetup plantSetup(EnvId env, const std::string& task, double controlHz) {
  PlantSetup s;
  if (env != EnvId::DelFly) return s;
  if (task != "A" && task != "B") userError(nullptr, {}, "E-usage", "--task must be A or B");
  int divisor = controlHz > 0 ? static_cast<int>(1000 / controlHz + 0.5) : 0;
  if (divisor < 1 || std::abs(1000.0 / divisor - controlHz) > 1e-9)
    userError(nullptr, {}, "E-usage", "--control-hz must divide 1000 (e.g. 100, 200, 500, 1000)");
  s.delflyTask = task == "A" ? DelFly::Task::A : DelFly::Task::B;
  s.delflyControlHz = controlHz;
  return s;
}

} // namespace shiftlaw::sim
