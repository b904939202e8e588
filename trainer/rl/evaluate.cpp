#include "trainer/rl/evaluate.h"

#include <memory>

namespace shiftlaw::rl {

std::vector<sim::EpisodeRecord> evaluatePolicy(const Policy& policy,
                                               const std::vector<uint64_t>& seeds,
                                               const EnvOptions& envOptions, unsigned threads) {
  return sim::withPlant(policy.env, [&](auto prototype) {
    using Plant = decltype(prototype);
    if constexpr (std::is_same_v<Plant, sim::DelFly>) {
      prototype.setControlRate(envOptions.delflyControlHz);
      prototype.task = envOptions.delflyTask == "A" ? sim::DelFly::Task::A : sim::DelFly::Task::B;
    }
    return sim::evaluate(
        prototype, [&] { return std::make_unique<PolicyController>(PolicyController{&policy}); },
        seeds, threads);
  });
}

} // namespace shiftlaw::rl
