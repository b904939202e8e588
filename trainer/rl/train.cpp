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
  TrainResult r;
  if (run.algo == "ppo")
    r = trainPpo(env, envOptions, run, progress);
  else if (run.algo == "sac")
    r = trainSac(env, envOptions, run, progress);
  else if (run.algo == "td3")
    r = trainTd3(env, envOptions, run, progress);
  else
    userError(nullptr, {}, "E-usage",
              fmt::format("unknown algorithm '{}' (ppo, sac or td3)", run.algo));
  r.policy.prior = envOptions.prior; // the policy acts as it learnt: on top of the prior
  return r;
}

} // namespace shiftlaw::rl
