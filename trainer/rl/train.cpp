#include "support/diagnostics.h"
#include "trainer/rl/config.h"

#include <fmt/format.h>

namespace shiftlaw::rl {

long plannedSteps(const RunConfig& run) {
  if (run.algo != "ppo") return run.steps;
  long rollout = static_cast<long>(run.ppo.nSteps) * run.ppo.nEnvs;
  return (run.steps + rollout - 1) / rollout * rollout;
}

TrainResult train(const EnvSource& env, const RunConfig& run, const ProgressFn& progress) {
  if (run.algo == "ppo") return trainPpo(env, run, progress);
  if (run.algo == "sac") return trainSac(env, run, progress);
  if (run.algo == "td3") return trainTd3(env, run, progress);
  userError(nullptr, {}, "E-usage",
            fmt::format("unknown algorithm '{}' (ppo, sac or td3)", run.algo));
}

TrainResult train(sim::EnvId env, const EnvOptions& envOptions, const RunConfig& run,
                  const ProgressFn& progress) {
  TrainResult r = train(envSource(env, envOptions), run, progress);
  r.policy.prior = envOptions.prior; // the policy acts as it learnt: on top of the prior
  return r;
}

} // namespace shiftlaw::rl
