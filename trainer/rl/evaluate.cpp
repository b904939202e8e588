#include "trainer/rl/evaluate.h"

#include <memory>

namespace shiftlaw::rl {

std::vector<sim::EpisodeRecord> evaluatePolicy(const Policy& policy,
                                               const std::vector<uint64_t>& seeds,
                                               const EnvOptions& envOptions, unsigned threads) {
  return sim::withPlant(policy.registeredPlant(), envOptions.plant, [&](auto prototype) {
    return sim::evaluate(
        prototype, [&] { return std::make_unique<PolicyController>(PolicyController{&policy}); },
        seeds, threads);
  });
}

} // namespace shiftlaw::rl
