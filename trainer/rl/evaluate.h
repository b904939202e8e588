// Closed-loop evaluation of a trained policy (deterministic) on the plant's seeded resets,
// with sim's episode runner: the same episodes eval --law runs.
#pragma once

#include "sim/episode.h"
#include "trainer/rl/env.h"
#include "trainer/rl/policy.h"

#include <vector>

namespace shiftlaw::rl {

std::vector<sim::EpisodeRecord> evaluatePolicy(const Policy& policy,
                                               const std::vector<uint64_t>& seeds,
                                               const EnvOptions& envOptions, unsigned threads);

/// sim's controller interface for a policy.
struct PolicyController {
  const Policy* policy;
  void act(const float* obs, double* action) { policy->plantAction(obs, action); }
};

/// The policy as the closed-loop analysis's controller (sim/analysis/linearize.h): an
/// observation in double, rounded to the float32 the network takes (exact enough at an
/// operating point, where the observations a difference moves sit near zero or do not move).
inline auto observationController(const Policy& policy) {
  return [&policy](const double* obs, double* action) {
    std::vector<float> o(obs, obs + policy.obsSize);
    policy.plantAction(o.data(), action);
  };
}

} // namespace shiftlaw::rl
