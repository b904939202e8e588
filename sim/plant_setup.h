// How a plant is set up beyond its type: the DelFly's task, control rate and scenario
// (perturbed parameters, observation noise, command delay). Every command that runs a plant (eval,
// cosim, rollout, train, distill) sets it up through here, so that one plant is never configured
// two ways.
#pragma once

#include "sim/plants/registry.h"

#include <optional>
#include <string>
#include <type_traits>

namespace shiftlaw::sim {

struct PlantSetup {
  DelFly::Task delflyTask = DelFly::Task::B;
  double delflyControlHz = 200; ///< divides 1000 (the RK4 step is 1 ms)
  DelFlyScenario delflyScenario;
};

/// The scenario flags as given (unset: not given).
struct ScenarioRequest {
  std::optional<double> perturb, obsNoiseScale;
  bool obsNoise = false;
  std::optional<int> delay;
  bool any() const { return perturb || obsNoiseScale || obsNoise || delay; }
};

/// The set-up from the flags' text (--task A|B|C, --control-hz, the scenario). Checked for the
/// plant that uses them (the DelFly): a task other than A, B or C, a rate that does not divide
/// 1000, a perturbation outside [0, 0.5], a noise scale below 0, a delay outside 0..8, or a
/// scenario flag for another plant, is a UserError (E-usage). --obs-noise-scale implies
/// --obs-noise.
PlantSetup plantSetup(EnvId env, const std::string& task, double controlHz,
                      const ScenarioRequest& scenario = {});
/// "A", "B" or "C".
const char* taskName(DelFly::Task task);

/// Applies `setup` to a plant (only the DelFly has anything to set).
template <typename Plant> void configurePlant(Plant& plant, const PlantSetup& setup) {
  if constexpr (std::is_same_v<Plant, DelFly>) {
    plant.task = setup.delflyTask;
    plant.scenario = setup.delflyScenario;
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
