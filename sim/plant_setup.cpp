#include "sim/plant_setup.h"

#include "support/diagnostics.h"

#include <fmt/format.h>

#include <cmath>

namespace shiftlaw::sim {

PlantSetup plantSetup(EnvId env, const std::string& task, double controlHz,
                      const ScenarioRequest& scenario) {
  PlantSetup s;
  if (env != EnvId::DelFly) {
    if (scenario.any())
      userError(nullptr, {}, "E-usage",
                "--perturb, --obs-noise, --obs-noise-scale and --delay apply to the delfly only");
    return s;
  }
  if (task != "A" && task != "B" && task != "C")
    userError(nullptr, {}, "E-usage", "--task must be A, B or C");
  int divisor = controlHz > 0 ? static_cast<int>(1000 / controlHz + 0.5) : 0;
  if (divisor < 1 || std::abs(1000.0 / divisor - controlHz) > 1e-9)
    userError(nullptr, {}, "E-usage", "--control-hz must divide 1000 (e.g. 100, 200, 500, 1000)");
  s.delflyTask = task == "A" ? DelFly::Task::A : task == "B" ? DelFly::Task::B : DelFly::Task::C;
  s.delflyControlHz = controlHz;
  DelFlyScenario& sc = s.delflyScenario;
  sc.perturb = scenario.perturb.value_or(0);
  if (!(sc.perturb >= 0 && sc.perturb <= 0.5))
    userError(nullptr, {}, "E-usage", "--perturb must lie in [0, 0.5]");
  if (scenario.obsNoise || scenario.obsNoiseScale)
    sc.obsNoiseScale = scenario.obsNoiseScale.value_or(1);
  if (!(sc.obsNoiseScale >= 0 && sc.obsNoiseScale <= 100))
    userError(nullptr, {}, "E-usage", "--obs-noise-scale must lie in [0, 100]");
  sc.delay = scenario.delay.value_or(0);
  if (sc.delay < 0 || sc.delay > DelFlyScenario::kMaxDelay)
    userError(nullptr, {}, "E-usage",
              fmt::format("--delay must lie in 0..{} control steps", DelFlyScenario::kMaxDelay));
  return s;
}

const char* taskName(DelFly::Task task) {
  switch (task) {
  case DelFly::Task::A:
    return "A";
  case DelFly::Task::B:
    return "B";
  case DelFly::Task::C:
    return "C";
  }
  return "B";
}

} // namespace shiftlaw::sim
