#include "sim/plants/delfly.h"

#include "sim/rng.h"

#include <algorithm>
#include <cmath>

namespace shiftlaw::sim {

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180;
}

void DelFly::reset(uint64_t seed) {
  Pcg64 rng(seed);
  s = {};
  s[Freq] = params.hoverFrequency();
  fCmd = s[Freq];
  gammaCmd = 0;
  steps = 0;
  zRef = 0;
  if (task == Task::A) {
    thetaRef = rng.uniform(-20 * kDeg, 20 * kDeg);
    maxSteps = static_cast<int>(3.0 / controlDt() + 0.5);
  } else {
    s[Theta] = rng.uniform(-30 * kDeg, 30 * kDeg);
    s[Q] = rng.uniform(-3, 3);
    s[U] = rng.uniform(-0.5, 0.5);
    s[W] = rng.uniform(-0.5, 0.5);
    thetaRef = 0;
    maxSteps = static_cast<int>(5.0 / controlDt() + 0.5);
  }
}

void DelFly::resetHover(double theta0, double thetaRefIn) {
  s = {};
  s[Theta] = theta0;
  s[Freq] = params.hoverFrequency();
  fCmd = s[Freq];
  gammaCmd = 0;
  thetaRef = thetaRefIn;
  zRef = 0;
  steps = 0;
}

void DelFly::observe(float* obs) const {
  obs[0] = static_cast<float>(s[Theta] - thetaRef);
  obs[1] = static_cast<float>(s[Q]);
  obs[2] = static_cast<float>(s[U]);
  obs[3] = static_cast<float>(s[W]);
  obs[4] = static_cast<float>(s[Z] - zRef);
}

DelFly::State DelFly::derivative(const State& x) const {
  const DelFlyParams& p = params;
  double f0 = p.hoverFrequency();
  double f = std::clamp(x[Freq], 0.0, p.maxFrequency);
  double bx = 2 * p.bxNominal * f / f0, bz = 2 * p.bzNominal * f / f0;
  double thrust = std::max(0.0, 2 * (p.c1 * f + p.c2));
  double u = x[U], w = x[W], th = x[Theta], q = x[Q];
  double gammaEff = x[Servo] - p.speedCorrection * u;
  double ld = p.lw * std::sin(gammaEff);
  double dld = p.lw * std::cos(gammaEff); // l_d' = dld * (servo rate - k_c u')
  // m u' = -m q w - m g sin th - B_x (u - l_z q + dld (servoRate - k_c u')): solve for u'.
  double rhs = -p.m * q * w - p.m * p.g * std::sin(th) - bx * (u - p.lz * q + dld * x[ServoRate]);
  double du = rhs / (p.m - bx * dld * p.speedCorrection);
  double ldDot = dld * (x[ServoRate] - p.speedCorrection * du);
  State d{};
  d[U] = du;
  d[W] = q * u + p.g * std::cos(th) - thrust / p.m - bz / p.m * (w - ld * q);
  d[Theta] = q;
  d[Q] = (bx * p.lz * (u - p.lz * q + ldDot) + bz * ld * (w - ld * q) + thrust * ld) / p.I;
  d[X] = u * std::cos(th) + w * std::sin(th);
  d[Z] = -u * std::sin(th) + w * std::cos(th);
  d[Servo] = x[ServoRate];
  d[ServoRate] = p.servoOmega * p.servoOmega * (gammaCmd - x[Servo]) -
                 2 * p.servoZeta * p.servoOmega * x[ServoRate];
  d[Freq] = p.motorRate * (fCmd - x[Freq]);
  return d;
}

void DelFly::integrate() {
  auto axpy = [](const State& a, double h, const State& b) {
    State r;
    for (int i = 0; i < kStates; ++i)
      r[i] = a[i] + h * b[i];
    return r;
  };
  State k1 = derivative(s);
  State k2 = derivative(axpy(s, kDt / 2, k1));
  State k3 = derivative(axpy(s, kDt / 2, k2));
  State k4 = derivative(axpy(s, kDt, k3));
  for (int i = 0; i < kStates; ++i)
    s[i] += kDt / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}

StepResult DelFly::step(const double* action) {
  const DelFlyParams& p = params;
  gammaCmd = std::clamp(action[0], -p.maxDihedral, p.maxDihedral);
  double df = task == Task::A ? 0.0 : action[1];
  fCmd = std::clamp(p.hoverFrequency() + df, 0.0, p.maxFrequency);
  for (int k = 0; k < substeps; ++k)
    integrate();
  ++steps;
  double eTheta = s[Theta] - thetaRef, eZ = s[Z] - zRef;
  double dt = controlDt();
  double cost = eTheta * eTheta + 0.05 * s[Q] * s[Q] + 2 * eZ * eZ +
                0.1 * (s[U] * s[U] + s[W] * s[W]) + 0.1 * gammaCmd * gammaCmd + 0.001 * df * df;
  bool failed = std::fabs(s[Theta]) > 90 * kDeg || (task == Task::B && std::fabs(eZ) > 1.0) ||
                !std::isfinite(s[Theta]);
  double reward = -cost * dt - (failed ? 100.0 : 0.0);
  return {reward, failed, !failed && steps >= maxSteps};
}

} // namespace shiftlaw::sim
