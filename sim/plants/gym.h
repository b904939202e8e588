// Gymnasium 1.0.0's Pendulum-v1, MountainCarContinuous-v0 and CartPole-v1, reproduced step for
// step (reference/environments.md): the same reset(seed) states, operation order, float32
// observations, time limits, termination and rewards.
#pragma once

#include "sim/plants/plant.h"
#include "sim/rng.h"

#include <array>
#include <cmath>
#include <optional>

namespace shiftlaw::sim {

/// Observation [cos th, sin th, thdot]; action [torque] in [-2, 2].
struct Pendulum {
  static constexpr const char* kName = "pendulum";
  static constexpr int kObs = 3, kAct = 1, kMaxSteps = 200;
  static constexpr std::array<Signal, kObs> kObservations = {
      {{"cos_th", "-", -1, 1}, {"sin_th", "-", -1, 1}, {"thdot", "rad/s", -8, 8}}};
  static constexpr std::array<Signal, kAct> kActions = {{{"torque", "N m", -2, 2}}};
  static constexpr double kControlDt = 0.05; ///< dt, s
  /// th = 0 is upright (the reward's angle), counter-clockwise positive.
  static constexpr std::array<Signal, 2> kStateSignals = {{{"th", "rad"}, {"thdot", "rad/s"}}};
  double th = 0, thdot = 0;
  int steps = 0;

  void reset(uint64_t seed);
  /// reset(seed, options={"x_init": xInit, "y_init": yInit}).
  void reset(uint64_t seed, double xInit, double yInit);
  void observe(float* obs) const;
  StepResult step(const double* action);
  double actionHalfRange(int) const { return kActions[0].hi; }

  void getState(double* x) const { x[0] = th, x[1] = thdot; }
  void setState(const double* x) { th = x[0], thdot = x[1]; }
  /// The step's dynamics: the torque clipped, the semi-implicit Euler update and the speed limit.
  void advance(const double* action);
  void observeExact(double* obs) const;
  /// Upright and still, with no torque.
  std::optional<OperatingPoint> operatingPoint() const {
    return OperatingPoint{"upright", {0, 0}, {0}};
  }
  /// Holding is th within 0.2 deg peak to peak and the torque moving 0.02 N m a step at most
  /// (issue 31's acceptance: what the SAC teacher does, to the last digit).
  HoldSpec holdSpec() const { return {0, 0.2 * 3.14159265358979323846 / 180, {0.02}}; }
};

/// Observation [position, velocity]; action [force] in [-1, 1].
struct MountainCar {
  static constexpr const char* kName = "mountaincar";
  static constexpr int kObs = 2, kAct = 1, kMaxSteps = 999;
  // Gymnasium's car lives in unitless positions per step.
  static constexpr std::array<Signal, kObs> kObservations = {
      {{"position", "-", -1.2, 0.6}, {"velocity", "-", -0.07, 0.07}}};
  // Not "force": a Verilog keyword cannot name a port.
  static constexpr std::array<Signal, kAct> kActions = {{{"force_cmd", "-", -1, 1}}};
  static constexpr bool kTerminatesAtGoal = true; ///< success: the episode ended at the goal
  // float64 after reset, float32 values after every step (Gymnasium stores the array so).
  double position = 0, velocity = 0;
  int steps = 0;

  void reset(uint64_t seed);
  void observe(float* obs) const;
  StepResult step(const double* action);
  double actionHalfRange(int) const { return kActions[0].hi; }
  /// None: the task is to leave the valley, not to hold a state.
  std::optional<OperatingPoint> operatingPoint() const { return std::nullopt; }
  /// The thesis's shaping (appendix B.3), on by default: the sparse reward + 5 |v| - 1, and + 10
  /// at the goal.
  double shapedReward(const StepResult& r) const {
    double s = r.reward;
    s += 5 * std::abs(velocity) - 1;
    if (position >= 0.45) s += 10;
    return s;
  }
};

/// Observation [x, x_dot, theta, theta_dot]; action [a]: push right when a > 0, else left
/// (Gymnasium's discrete action 1 / 0).
struct CartPole {
  static constexpr const char* kName = "cartpole";
  static constexpr int kObs = 4, kAct = 1, kMaxSteps = 500;
  static constexpr int kChoices = 2; ///< discrete actions: 0 (left) and 1 (right)
  // Termination bounds x and theta; the sign of the action picks the push (a choice, no unit).
  static constexpr std::array<Signal, kObs> kObservations = {{{"x", "m", -4.8, 4.8},
                                                              {"x_dot", "m/s"},
                                                              {"theta", "rad", -0.42, 0.42},
                                                              {"theta_dot", "rad/s"}}};
  static constexpr std::array<Signal, kAct> kActions = {{{"push", "-", -1, 1}}};
  static constexpr double kControlDt = 0.02; ///< tau, s
  double x = 0, xDot = 0, theta = 0, thetaDot = 0;
  int steps = 0;

  void reset(uint64_t seed);
  void observe(float* obs) const;
  StepResult step(const double* action);
  /// The discrete step itself: action 1 pushes right, 0 left.
  StepResult stepDiscrete(int action);
  double actionHalfRange(int) const { return 1; }
};

} // namespace shiftlaw::sim
