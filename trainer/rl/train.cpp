#include "support/diagnostics.h"
#include "trainer/rl/config.h"

#include <fmt/format.h>

namespace shiftlaw::rl {

long plannedSteps(const RunConfig& run) {
  if (run.algo != "ppo") return run.steps;
  long rollout = static_cast<long>(run.ppo.nSteps) * run.ppo.nEnvs;
  return (run.steps + rollout - 1) / rollout * rollout;
}

TrainResult train(sim::EnvId env, const EnvOptions& envOptions, const RunConfig& run,
                  const ProgressFn& progress) {
  if (run.algo == "ppo") return trainPpo(env, envOptions, run, progress);
  if (run.algo == "sac") return trainSac(env, envOptions, run, progress);
  if (run.algo == "td3") return trainTd3(env, envOptions, run, progress);
  userError(nullptr, {}, "E-usage",
            fmt::format("unknown algorithm '{}' (ppo, sac or td3)", run.algo));
}

} // namespace shiftlaw::rl
