// Plants by name. `Plants` is the one list of every plant type: parseEnv, envName, envNames,
// the observation and action names and units, and withPlant are all generated from it and from
// the traits each plant declares where it is defined (plant.h says which). Dispatch happens
// once per evaluation (a template instantiation per plant), never per step.
#pragma once

#include "sim/plants/delfly.h"
#include "sim/plants/gym.h"

#include <iterator>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace shiftlaw::sim {

template <typename... Ps> struct PlantList { static constexpr size_t size = sizeof...(Ps); };

/// Every plant, in the order of EnvId.
using Plants = PlantList<Pendulum, MountainCar, CartPole, DelFly>;

/// A plant by position in Plants: what code that must single out one plant (its recipe,
/// its presets) keys its tables by.
enum class EnvId { Pendulum, MountainCar, CartPole, DelFly };

/// The plant a command runs when none is named (the README's main job).
constexpr EnvId kDefaultEnv = EnvId::Pendulum;

namespace detail {
template <typename... Ps> constexpr bool sameOrder(PlantList<Ps...>) {
  const char* names[] = {Ps::kName...};
  const char* expected[] = {"pendulum", "mountaincar", "cartpole", "delfly"};
  if (sizeof...(Ps) != std::size(expected)) return false;
  for (size_t i = 0; i < sizeof...(Ps); ++i)
    if (std::string_view(names[i]) != expected[i]) return false;
  return true;
}
static_assert(sameOrder(Plants{}), "EnvId must list the plants in the order of Plants");

template <typename F, typename P, typename... Rest>
decltype(auto) dispatch(size_t index, F&& f, PlantList<P, Rest...>) {
  if constexpr (sizeof...(Rest) == 0) {
    return f(P{});
  } else {
    if (index == 0) return f(P{});
    return dispatch(index - 1, std::forward<F>(f), PlantList<Rest...>{});
  }
}
} // namespace detail

/// Calls f(P{}) with a default-constructed plant of the named type.
template <typename F> decltype(auto) withPlant(EnvId id, F&& f) {
  return detail::dispatch(static_cast<size_t>(id), std::forward<F>(f), Plants{});
}

/// Parses a plant's kName (pendulum | mountaincar | cartpole | delfly); throws UserError
/// (E-usage) otherwise.
EnvId parseEnv(const std::string& name);
const char* envName(EnvId id);
/// Every name parseEnv accepts, in order (for --env choices).
const std::vector<std::string>& envNames();
/// "pendulum, mountaincar, cartpole or delfly", for messages.
std::string envNameList();
/// The observation and action components by name, as rollout CSVs and students call them.
std::vector<std::string> observationNames(EnvId id);
std::vector<std::string> actionNames(EnvId id);
/// Their units, one per name, as plot labels print them in brackets ("rad/s"; "-" when the
/// quantity has none). reference/environments.md and reference/delfly.md are the sources.
std::vector<std::string> observationUnits(EnvId id);
std::vector<std::string> actionUnits(EnvId id);
/// The range a named observation or action keeps, when the plant guarantees one.
std::optional<std::pair<double, double>> signalRange(EnvId id, const std::string& name);
/// Whether the plant's actions are discrete choices (kChoices): a policy picks one.
bool discreteActions(EnvId id);
/// Whether the plant shapes its reward for the trainer by default (it has shapedReward).
bool shapedByDefault(EnvId id);
/// What a policy's output in [-1, 1] is scaled by for action i, on the nominal plant.
double actionHalfRange(EnvId id, int i);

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

/// Whether Plant takes discrete actions (declares kChoices and stepDiscrete).
template <typename Plant> constexpr bool kDiscrete = requires {
  Plant::kChoices;
};
/// Whether Plant has a default reward shaping for the trainer.
template <typename Plant> constexpr bool kShaped = requires(const Plant& p, const StepResult& r) {
  p.shapedReward(r);
};

/// A plant type's observation names, then its action names (a trajectory table's columns): any
/// plant type, in the Plants list or not.
template <typename Plant> std::vector<std::string> signalNames() {
  std::vector<std::string> names;
  for (const Signal& s : Plant::kObservations)
    names.push_back(s.name);
  for (const Signal& s : Plant::kActions)
    names.push_back(s.name);
  return names;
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

} // namespace shiftlaw::sim
