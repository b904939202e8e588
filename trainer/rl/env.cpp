#include "trainer/rl/env.h"
#include "trainer/rl/plant_env.h"

namespace shiftlaw::rl {

std::unique_ptr<Env> makeEnv(sim::EnvId id, const EnvOptions& options) {
  return sim::withPlant(id, options.plant, [&](auto prototype) -> std::unique_ptr<Env> {
    using Plant = decltype(prototype);
    return std::make_unique<PlantEnv<Plant>>(prototype, options);
  });
}

EnvSource envSource(sim::EnvId id, const EnvOptions& options) {
  return {[id, options] { return makeEnv(id, options); }, id};
}

} // namespace shiftlaw::rl
