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
// Failure (terminated): |theta| > 90 deg, or |z - z_ref| > 1 m (task B).
// Reward per control step: -(e_theta^2 + 0.05 q^2 + 2 e_z^2 + 0.1 (u^2 + w^2)
//   + 0.1 Gamma_cmd^2 + 0.001 delta_f^2) * dt, and -100 on failure.
#pragma once

#include "sim/plants/plant.h"

#include <array>

namespace shiftlaw::sim {

struct DelFlyParams {
  double m = 0.0294, I = 1.26e-4, c1 = 0.0114, c2 = -0.0449, bxNominal = 0.0722, bzNominal = 0.0157,
         lz = 0.0271, lw = 0.081, g = 9.80665;
  double servoOmega = 40, servoZeta = 0.634, motorRate = 12.56;
  double maxDihedral = 18 * 3.14159265358979323846 / 180, maxFrequency = 22;
  double speedCorrection = 10 * 3.14159265358979323846 / 180; ///< k_c, rad per m/s; 0 = off
  /// Hover frequency: T(f0) = m g.
  double hoverFrequency() const { return (m * g / 2 - c2) / c1; }
};

struct DelFly {
  static constexpr const char* kName = "delfly";
  static constexpr int kObs = 5, kAct = 2;
  static constexpr double kDt = 0.001; ///< RK4 step

  enum class Task { A, B };
  enum : int { U, W, Theta, Q, X, Z, Servo, ServoRate, Freq, kStates };
  using State = std::array<double, kStates>;

  DelFlyParams params;
  Task task = Task::B;
  int substeps = 5; ///< RK4 steps per control step (200 Hz by default)
  State s{};
  double thetaRef = 0, zRef = 0;
  double gammaCmd = 0, fCmd = 0;
  int steps = 0, maxSteps = 1000;

  /// Control at `hz` (must divide 1000).
  void setControlRate(double hz) { substeps = static_cast<int>(1000 / hz + 0.5); }
  double controlDt() const { return substeps * kDt; }
  void reset(uint64_t seed);
  /// Hover at f0 with the given pitch attitude error, for tests and demos.
  void resetHover(double theta0, double thetaRefIn);
  void observe(float* obs) const;
  StepResult step(const double* action);

  /// The right-hand side, exposed for the linearisation tests.
  State derivative(const State& x) const;
  /// One RK4 step of kDt with the current commands.
  void integrate();
};

} // namespace shiftlaw::sim
