// Plants by name: the one place that maps "pendulum" to a type. Dispatch happens once per
// evaluation (a template instantiation per plant), never per step.
#pragma once

#include "sim/plants/delfly.h"
#include "sim/plants/gym.h"

#include <string>
#include <utility>
#include <vector>

namespace shiftlaw::sim {

enum class EnvId { Pendulum, MountainCar, CartPole, DelFly };

/// Parses pendulum | mountaincar | cartpole | delfly; throws UserError otherwise.
EnvId parseEnv(const std::string& name);
const char* envName(EnvId id);
/// Every name parseEnv accepts, in order (for --env choices).
const std::vector<std::string>& envNames();
/// The observation and action components by name, as rollout CSVs and students call them.
std::vector<std::string> observationNames(EnvId id);
std::vector<std::string> actionNames(EnvId id);
/// Their units, one per name, as plot labels print them in brackets ("rad/s"; "-" when the
/// quantity has none). reference/environments.md and reference/delfly.md are the sources.
std::vector<std::string> observationUnits(EnvId id);
std::vector<std::string> actionUnits(EnvId id);

/// Seconds between two control steps; 0 when the plant has no time scale (MountainCar's
/// dynamics are per step).
template <typename Plant> double controlPeriod(const Plant& p) {
  if constexpr (requires { p.controlDt(); })
    return p.controlDt();
  else if constexpr (requires { Plant::kControlDt; })
    return Plant::kControlDt;
  else
    return 0;
}

/// How a law's inputs take a plant's observation vector (always by position; the names say
/// whether that is what the law meant).
enum class InputBinding {
  ByName,     ///< the inputs are the plant's observation names, in the plant's order
  ByPosition, ///< no input is an observation name (a law with names of its own: x, y, z)
};
/// Checks a law's input names against the plant's observations: an error (E-usage) when the
/// count differs, or when some inputs are observation names but not in the plant's order (a
/// permutation, a mix, or normalised norm_* names that the plant does not produce); else how
/// they bind, so that the caller can warn about ByPosition.
InputBinding bindLawInputs(EnvId env, const std::vector<std::string>& lawInputs);

/// Calls f(P{}) with a default-constructed plant of the named type.
template <typename F> decltype(auto) withPlant(EnvId id, F&& f) {
  switch (id) {
  case EnvId::Pendulum:
    return f(Pendulum{});
  case EnvId::MountainCar:
    return f(MountainCar{});
  case EnvId::CartPole:
    return f(CartPole{});
  case EnvId::DelFly:
    return f(DelFly{});
  }
  return f(Pendulum{});
}

} // namespace shiftlaw::sim
