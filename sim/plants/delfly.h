// The DelFly Nimble longitudinal model (reference/delfly.md: Kajak et al. 2019, with the seed
// thesis's sign errors and parameter slips corrected), integrated with RK4 at 1 kHz.
//
// State: u, w (body velocities, m/s; x forward, z down), theta, q (pitch, rad, rad/s; nose-up
// positive), x, z (inertial position, m; z down), the dihedral servo angle and rate, and the
// flapping frequency f (Hz). Actuators: a second-order servo (omega_n 40, zeta 0.634) tracking
// Gamma_cmd (saturated to +-18 deg), and a first-order motor (f' = 12.56 (f_cmd - f), f in
// [0, 22] Hz). Speed correction Gamma_eff = Gamma_servo - k_c u (k_c = 10 deg per m/s); the
// wing offset l_d = l_w sin(Gamma_eff), and l_d' comes from the servo rate and k_c u' (solved
// jointly with u', never integrated inside the right-hand side). Damping scales with f:
// B_x = 2 * 0.0722 f / f0, B_z = 2 * 0.0157 f / f0 (the nominal-frequency form).
//
// Observation (5): [theta - theta_ref (rad), q (rad/s), u (m/s), w (m/s), z - z_ref (m, > 0:
//   below the target)].
// Action (2): [Gamma_cmd (rad), delta_f (Hz)], f_cmd = f0 + delta_f. A law with one output
//   drives the dihedral only (delta_f = 0).
// Tasks (seeded starts, Pcg64(seed), draws in the order listed):
//   A, pitch tracking at hover: theta_ref ~ U(-20, 20) deg, start at hover; f held at f0; 3 s.
//   B, recovery: theta0 ~ U(-30, 30) deg, q0 ~ U(-3, 3), u0 ~ U(-0.5, 0.5), w0 ~ U(-0.5, 0.5);
//      theta_ref = 0, hold the start altitude; both actuators; 5 s.
//   C, aggressive recovery: as B with theta0 ~ U(-80, 80) deg, q0 ~ U(-10, 10) rad/s,
//      u0, w0 ~ U(-1.5, 1.5) m/s.
// Failure (terminated): |theta| > 90 deg, or |z - z_ref| > 1 m (tasks B and C).
// Reward per control step: -(e_theta^2 + 0.05 q^2 + 2 e_z^2 + 0.1 (u^2 + w^2)
//   + 0.1 Gamma_cmd^2 + 0.001 delta_f^2) * dt, and -100 on failure.
//
// Scenarios (DelFlyScenario; docs/simulation.md), drawn from the same Pcg64(seed) after the
// start, so a seed gives the same start with or without them and the same draws for every
// controller:
//   perturb P: each physical parameter (m, I, c1, c2, b_x, b_z, l_z, l_w, servo omega_n and
//     zeta, motor rate, k_c) times its own U(1 - P, 1 + P), in that order; a draw whose hover
//     frequency exceeds 90 % of the motor's maximum is drawn again (whole).
//   obs noise S: additive Gaussian noise on each observation, S times (pitch 1 deg, rate
//     0.1 rad/s, u and w 0.05 m/s, altitude 0.02 m), drawn afresh every control step.
//   delay K: the command takes effect K control steps after it is given (the hover command
//     before that).
#pragma once

#include "sim/plants/plant.h"
#include "sim/rng.h"

#include <algorithm>
#include <array>
#include <optional>
#include <vector>

namespace shiftlaw::sim {

struct DelFlyParams {
  double m = 0.0294, I = 1.26e-4, c1 = 0.0114, c2 = -0.0449, bxNominal = 0.0722, bzNominal = 0.0157,
         lz = 0.0271, lw = 0.081, g = 9.80665;
  double servoOmega = 40, servoZeta = 0.634, motorRate = 12.56;
  double maxDihedral = 18 * 3.14159265358979323846 / 180, maxFrequency = 22;
  double speedCorrection = 10 * 3.14159265358979323846 / 180; ///< k_c, rad per m/s; 0 = off
  /// The frequency the damping coefficients were identified at (the nominal vehicle's hover):
  /// B_x = 2 b_x f / fDamping. A perturbed vehicle keeps it, so its damping per Hz is the
  /// perturbed b_x's, not renormalised to its own hover.
  double dampingFrequency = (m * g / 2 - c2) / c1;
  /// Hover frequency: T(f0) = m g.
  double hoverFrequency() const { return (m * g / 2 - c2) / c1; }
};

/// Per-episode variation of the plant and its sensing (the header comment gives the draws).
struct DelFlyScenario {
  double perturb = 0;       ///< P: parameters scaled by U(1 - P, 1 + P); 0 = the nominal vehicle
  double obsNoiseScale = 0; ///< S: observation noise in units of the IMU-like deviations; 0 = off
  int delay = 0;            ///< K control steps of command latency, 0..kMaxDelay
  static constexpr int kMaxDelay = 8;
  /// The noise standard deviations at S = 1, per observation (rad, rad/s, m/s, m/s, m).
  static constexpr double kNoiseStd[5] = {3.14159265358979323846 / 180, 0.1, 0.05, 0.05, 0.02};
  /// Redraw a perturbed vehicle whose hover frequency exceeds this fraction of the maximum.
  static constexpr double kMaxHoverFraction = 0.9;
  bool nominal() const { return perturb == 0 && obsNoiseScale == 0 && delay == 0; }
};

struct DelFly {
  static constexpr const char* kName = "delfly";
  static constexpr int kObs = 5, kAct = 2;
  // No range is guaranteed: a student's ports take the data's.
  static constexpr std::array<Signal, kObs> kObservations = {
      {{"e_theta", "rad"}, {"q", "rad/s"}, {"u", "m/s"}, {"w", "m/s"}, {"e_z", "m"}}};
  static constexpr std::array<Signal, kAct> kActions = {{{"gamma_cmd", "rad"}, {"delta_f", "Hz"}}};
  static constexpr double kDt = 0.001; ///< RK4 step
  /// The flapping-frequency offset (Hz) around hover that a policy commands at most.
  static constexpr double kFrequencyOffsetRange = 5;

  enum class Task { A, B, C };
  enum : int { U, W, Theta, Q, X, Z, Servo, ServoRate, Freq, kStates };
  using State = std::array<double, kStates>;

  DelFlyParams nominal; ///< the vehicle; reset() draws each episode's params from it
  DelFlyParams params;  ///< this episode's (nominal unless the scenario perturbs it)
  Task task = Task::B;
  DelFlyScenario scenario;
  int substeps = 5; ///< RK4 steps per control step (200 Hz by default)
  State s{};
  double thetaRef = 0, zRef = 0;
  double gammaCmd = 0, fCmd = 0; ///< the commands the actuators follow now
  int steps = 0, maxSteps = 1000;
  int perturbDraws = 0; ///< how many parameter sets reset() drew (1 unless some were redrawn)

  /// Control at `hz` (must divide 1000).
  void setControlRate(double hz) { substeps = static_cast<int>(1000 / hz + 0.5); }
  double controlDt() const { return substeps * kDt; }
  void reset(uint64_t seed);
  /// Hover at f0 with the given pitch attitude error, for tests and demos.
  void resetHover(double theta0, double thetaRefIn);
  void observe(float* obs) const;
  StepResult step(const double* action);
  /// A policy's dihedral spans this vehicle's servo limits, its frequency offset +-5 Hz.
  double actionHalfRange(int i) const {
    return i == 0 ? params.maxDihedral : kFrequencyOffsetRange;
  }
  /// The trainer's default shaping: exp(-cost) in (0, 1] of the normalised errors and efforts
  /// each step, 0 on failure (the plain reward is reported).
  double shapedReward(const StepResult& r) const;
  /// This step's observation noise (zero when the scenario has none).
  const std::array<double, kObs>& observationNoise() const { return noise_; }

  // The closed-loop analysis (sim/analysis): the state s, step()'s dynamics without the
  // scenario's delay and noise, and hover.
  static constexpr std::array<Signal, kStates> kStateSignals = {{{"u", "m/s"},
                                                                 {"w", "m/s"},
                                                                 {"theta", "rad"},
                                                                 {"q", "rad/s"},
                                                                 {"x", "m"},
                                                                 {"z", "m"},
                                                                 {"servo", "rad"},
                                                                 {"servo_rate", "rad/s"},
                                                                 {"f", "Hz"}}};
  void getState(double* x) const { std::copy(s.begin(), s.end(), x); }
  void setState(const double* x) { std::copy(x, x + kStates, s.begin()); }
  /// The commands clipped as step() clips them, then one control period of RK4.
  void advance(const double* action);
  /// The observation without noise, in double.
  void observeExact(double* obs) const;
  /// Hover at the references: level, still, the servo centred and f at the hover frequency
  /// (thrust = weight), commanding no dihedral and no frequency offset.
  std::optional<OperatingPoint> operatingPoint() const;
  /// The horizontal position x, which nothing observes and nothing depends on (a drift, not
  /// an instability). On task A the altitude stays a state: its thrust is held, so a law that
  /// does not read e_z leaves it an integrator the analysis shows.
  std::vector<int> neutralStates() const;
  int commandDelay() const { return scenario.delay; }
  /// Holding is the pitch within 2 deg peak to peak over the last half (the success test's
  /// band, both ways). The commands are not judged: with sensor noise a law moves them every
  /// step by design. What a hover must not do, a sustained pitch oscillation, is the record's
  /// limit-cycle flag.
  HoldSpec holdSpec() const { return {Theta, 2 * 3.14159265358979323846 / 180, {}}; }

  /// The right-hand side, exposed for the linearisation tests.
  State derivative(const State& x) const;
  /// One RK4 step of kDt with the current commands.
  void integrate();

private:
  void drawParams();
  void drawNoise();
  /// The commands given but not yet applied (a ring of scenario.delay entries).
  std::array<std::array<double, kAct>, DelFlyScenario::kMaxDelay> pending_{};
  int pendingHead_ = 0;
  std::array<double, kObs> noise_{};
  Pcg64 rng_{0}; ///< the episode's stream: start, then parameters, then noise
};

} // namespace shiftlaw::sim
