// Pendulum-v1 about upright with a PD law, derived by hand: the answers the closed-loop
// analysis tests hold the code against (tests/test_loop_analysis.cpp,
// tests/test_population_stability.cpp).
#pragma once

#include "sim/controllers.h"
#include "sim/plants/gym.h"

#include <complex>
#include <utility>

namespace shiftlaw::testing {

inline constexpr double kPendulumDt = sim::Pendulum::kControlDt;

/// torque = a sin_th + b thdot over Pendulum-v1's observation [cos th, sin th, thdot].
inline sim::FloatLaw pendulumPd(double a, double b) {
  sim::FloatPolynomial torque{{{a, {0, 1, 0}}, {b, {0, 0, 1}}}, -2, 2};
  return sim::FloatLaw({torque}, {{-1, 1}, {-1, 1}, {-8, 8}});
}

/// The roots of z^2 - T z + D for the loop by hand: thdot+ = thdot + (15 sin th + 3 u) dt and
/// th+ = th + thdot+ dt give A = [[1 + 15 dt^2, dt], [15 dt, 1]], B = [3 dt^2, 3 dt]' and, with
/// the law's gain [a, b], T = 2 + dt^2 P + dt Q and D = 1 + dt Q for P = 15 + 3a, Q = 3b (the
/// trace and determinant of A + B L, expanded).
inline std::pair<std::complex<double>, std::complex<double>> pendulumRoots(double a, double b) {
  const double dt = kPendulumDt;
  double P = 15 + 3 * a, Q = 3 * b, T = 2 + dt * dt * P + dt * Q, D = 1 + dt * Q;
  std::complex<double> s = std::sqrt(std::complex<double>(T * T / 4 - D));
  return {T / 2 + s, T / 2 - s};
}

} // namespace shiftlaw::testing
