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

#include <string>

namespace shiftlaw::rl {

enum class Head {
  Gaussian,   ///< PPO: mean in plant units, clipped to the bounds
  Squashed,   ///< SAC, TD3: tanh in [-1, 1]
  Categorical ///< PPO on discrete actions: logits
};

struct Policy {
  std::string algo;
  sim::EnvId env = sim::kDefaultEnv;
  Head head = Head::Squashed;
  int obsSize = 0, actSize = 0;    ///< actSize: action dimensions, or discrete actions
  std::vector<double> actionScale; ///< Gaussian: plant units per policy unit
  Mlp actor;
  Normalizer normalizer;
  Prior prior; ///< residual learning: the action is a correction to this law's (prior.h)

  /// The policy-space action ([-1, 1] per dimension, or the index in u[0]) for a raw
  /// observation.
  void act(const float* obs, float* u) const;
  /// The plant's action for a raw observation (sim's controller interface: eval, rollout).
  void plantAction(const float* obs, double* action) const;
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
