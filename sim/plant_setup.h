// How a plant is set up beyond its type: the DelFly's task and control rate (and, later, the
// scenarios). Every command that runs a plant (eval, cosim, rollout, train, distill) sets it
// up through here, so that one plant is never configured two ways.
#pragma once

#include "sim/plants/registry.h"

#include <string>
#include <type_traits>

namespace shiftlaw::sim {

struct PlantSetup {
  DelFly::Task delflyTask = DelFly::Task::B;
  double delflyControlHz = 200; ///< divides 1000 (the RK4 step is 1 ms)
};

/// The set-up from the flags' text (--task A|B, --control-hz). Checked only for the plant that
/// uses them (the DelFly): a task other than A or B, or a rate that does not divide 1000, is a
/// UserError (E-usage).
PlantSetup plantSetup(EnvId env, const std::string& task, double controlHz);

/// Applies `setup` to a plant (only the DelFly has anything to set).
template <typename Plant> void configurePlant(Plant& plant, const PlantSetup& setup) {
  if constexpr (std::is_same_v<Plant, DelFly>) {
    plant.task = setup.delflyTask;
    plant.setControlRate(setup.delflyControlHz);
  }
}

/// withPlant (registry.h) with the plant set up: f(P) for the named plant type.
template <typename F> decltype(auto) withPlant(EnvId id, const PlantSetup& setup, F&& f) {
  return withPlant(id, [&](auto plant) -> decltype(auto) {
    configurePlant(plant, setup);
    return f(plant);
  });
}

} // namespace shiftlaw::sim
