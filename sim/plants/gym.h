// Gymnasium 1.0.0's Pendulum-v1, MountainCarContinuous-v0 and CartPole-v1, reproduced step for
// step (reference/environments.md): the same reset(seed) states, operation order, float32
// observations, time limits, termination and rewards.
#pragma once

#include "sim/plants/plant.h"
#include "sim/rng.h"

namespace shiftlaw::sim {

/// Observation [cos th, sin th, thdot]; action [torque] in [-2, 2].
struct Pendulum {
  static constexpr const char* kName = "pendulum";
  static constexpr int kObs = 3, kAct = 1, kMaxSteps = 200;
  static constexpr double kActLo = -2, kActHi = 2;
  static constexpr double kControlDt = 0.05; ///< dt, s
  double th = 0, thdot = 0;
  int steps = 0;

  void reset(uint64_t seed);
  /// reset(seed, options={"x_init": xInit, "y_init": yInit}).
  void reset(uint64_t seed, double xInit, double yInit);
  void observe(float* obs) const;
  StepResult step(const double* action);
};

/// Observation [position, velocity]; action [force] in [-1, 1].
struct MountainCar {
  static constexpr const char* kName = "mountaincar";
  static constexpr int kObs = 2, kAct = 1, kMaxSteps = 999;
  static constexpr double kActLo = -1, kActHi = 1;
  // float64 after reset, float32 values after every step (Gymnasium stores the array so).
  double position = 0, velocity = 0;
  int steps = 0;

  void reset(uint64_t seed);
  void observe(float* obs) const;
  StepResult step(const double* action);
};

/// Observation [x, x_dot, theta, theta_dot]; action [a]: push right when a > 0, else left
/// (Gymnasium's discrete action 1 / 0).
struct CartPole {
  static constexpr const char* kName = "cartpole";
  static constexpr int kObs = 4, kAct = 1, kMaxSteps = 500;
  static constexpr double kActLo = -1, kActHi = 1;
  static constexpr double kControlDt = 0.02; ///< tau, s
  double x = 0, xDot = 0, theta = 0, thetaDot = 0;
  int steps = 0;

  void reset(uint64_t seed);
  void observe(float* obs) const;
  StepResult step(const double* action);
  /// The discrete step itself: action 1 pushes right, 0 left.
  StepResult stepDiscrete(int action);
};

} // namespace shiftlaw::sim
