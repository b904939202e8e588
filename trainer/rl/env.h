// The trainer's view of a plant: observations as floats, actions in the policy's [-1, 1]
// (continuous; scaled to the plant's bounds here) or an index (discrete), Gymnasium's
// terminated/truncated, and optional reward shaping (the plant's shapedReward) with
// the true return kept alongside.
//
// Plants stay plain structs (sim/plants); one virtual call per step is noise next to the
// networks.
#pragma once

#include "sim/plant_setup.h"
#include "sim/plants/plant.h"
#include "sim/plants/registry.h"
#include "trainer/rl/prior.h"

#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace shiftlaw::rl {

struct EnvStep {
  double reward = 0;     ///< what the learner sees (shaped when shaping is on)
  double trueReward = 0; ///< the plant's own
  bool terminated = false, truncated = false;
};

class Env {
public:
  virtual ~Env() = default;
  virtual const char* name() const = 0; ///< the plant's kName
  virtual int obsSize() const = 0;
  /// Continuous: the action vector's size; discrete: the number of actions.
  virtual int actSize() const = 0;
  virtual bool discrete() const = 0;
  /// Continuous: the plant units of a policy action of 1 in dimension i.
  virtual double actionHalfRange(int i) const = 0;
  virtual void reset(uint64_t seed, float* obs) = 0;
  /// Continuous: action in [-1, 1]^actSize (clipped); discrete: action[0] is the index.
  virtual EnvStep step(const float* action, float* obs) = 0;
  virtual std::unique_ptr<Env> clone() const = 0;
};

struct EnvOptions {
  /// The plant's shapedReward (sim/plants) instead of its reward, where it has one.
  bool shapeReward = false;
  sim::PlantSetup plant; ///< the DelFly's task, control rate and scenario
  Prior prior;           ///< when set, the action is a correction to this law's (prior.h)
};

std::unique_ptr<Env> makeEnv(sim::EnvId id, const EnvOptions& options = {});

/// What a run trains on: a maker of its plant's Env, and the plant's registry id when it is one
/// of the registry's (the policy records it, so that it can be saved and evaluated by name).
/// A plant type of its own: envSource(prototype, options) in plant_env.h.
struct EnvSource {
  std::function<std::unique_ptr<Env>()> make;
  std::optional<sim::EnvId> id;
};
EnvSource envSource(sim::EnvId id, const EnvOptions& options = {});

/// Half the width of each action bound (the scale between a plant action and [-1, 1]): the
/// plant's own, sim::actionHalfRange (sim/plants/registry.h).
using sim::actionHalfRange;

} // namespace shiftlaw::rl
