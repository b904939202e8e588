// Closed-loop evaluation of a trained policy (deterministic) on the plant's seeded resets,
// with sim's episode runner: the same episodes eval --law runs.
#pragma once

#include "sim/episode.h"
#include "trainer/rl/env.h"
#include "trainer/rl/policy.h"

namespace shiftlaw::rl {

std::vector<sim::EpisodeRecord> evaluatePolicy(const Policy& policy,
                                               const std::vector<uint64_t>& seeds,
                                               const EnvOptions& envOptions, unsigned threads);

/// sim's controller interface for a policy.
struct PolicyController {
  const Policy* policy;
  void act(const float* obs, double* action) { policy->plantAction(obs, action); }
};

} // namespace shiftlaw::rl
