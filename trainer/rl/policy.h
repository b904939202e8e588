// A trained policy as it is saved and used: the actor network, its head, and the frozen
// observation normaliser. `act` is deterministic (the Gaussian's mean, tanh of the squashed
// mean, or the most likely discrete action).
//
// On disk: DIR/policy.json, {"format": "shiftlaw-policy", "version": 1, "algo", "env",
// "head", "obs_size", "act_size", "action_scale", "actor": {"inputs", "hidden", "outputs",
// "activation", "params"}, "normalizer": {"observations", "mean", "var", "count", "clip",
// "epsilon"}} (docs/training.md), and in version 2 "prior": {"law", "residual_scale"} for a
// residual policy. Floats are written with round-trip precision.
#pragma once

#include "sim/plants/registry.h"
#include "support/diagnostics.h"
#include "trainer/rl/mlp.h"
#include "trainer/rl/normalizer.h"
#include "trainer/rl/prior.h"

#include <optional>
#include <string>

namespace shiftlaw::rl {

enum class Head {
  Gaussian,   ///< PPO: mean in plant units, clipped to the bounds
  Squashed,   ///< SAC, TD3: tanh in [-1, 1]
  Categorical ///< PPO on discrete actions: logits
};

struct Policy {
  std::string algo;
  /// The registry plant it was trained on (saved by name; eval and rollout run it); none for a
  /// policy trained on a plant type of its own (rl::envSource(prototype)), which is used through
  /// plantAction and is not saved.
  std::optional<sim::EnvId> env;
  Head head = Head::Squashed;
  int obsSize = 0, actSize = 0;    ///< actSize: action dimensions, or discrete actions
  std::vector<double> actionScale; ///< Gaussian: plant units per policy unit
  /// Continuous: the plant's action for a policy action of 1, per dimension (the plant's
  /// actionHalfRange, recorded when trained or loaded, so acting needs no plant).
  std::vector<double> actionHalfRange;
  Mlp actor;
  Normalizer normalizer;
  Prior prior; ///< residual learning: the action is a correction to this law's (prior.h)

  /// The policy-space action ([-1, 1] per dimension, or the index in u[0]) for a raw
  /// observation.
  void act(const float* obs, float* u) const;
  /// The plant's action for a raw observation (sim's controller interface: eval, rollout).
  void plantAction(const float* obs, double* action) const;
  /// The registry plant it was trained on; a UserError for a policy of a plant type of its own.
  sim::EnvId registeredPlant() const;
  /// The observation as the network sees it.
  void normalizedObservation(const float* obs, float* out) const;

  /// Writes DIR/policy.json (policy_json.cpp, like the two readers below).
  void save(const std::string& dir) const;
  /// The policy in DIR/policy.json; UserError E-io when there is none, else as parse().
  static Policy load(const std::string& dir);
  /// A policy.json text; UserError E-format naming the file (line:col for JSON syntax) for
  /// anything malformed or inconsistent with its env, so the result acts within bounds.
  static Policy parse(const SourceFile& file);
};

} // namespace shiftlaw::rl
