#include "sim/plants/delfly.h"

#include "sim/rng.h"

#include <algorithm>
#include <cmath>

namespace shiftlaw::sim {

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180;
}

void DelFly::reset(uint64_t seed) {
  rng_ = Pcg64(seed);
  s = {};
  steps = 0;
  zRef = 0;
  if (task == Task::A) {
    thetaRef = rng_.uniform(-20 * kDeg, 20 * kDeg);
    maxSteps = static_cast<int>(3.0 / controlDt() + 0.5);
  } else {
    bool aggressive = task == Task::C;
    double theta = aggressive ? 80 * kDeg : 30 * kDeg, q = aggressive ? 10 : 3,
           v = aggressive ? 1.5 : 0.5;
    s[Theta] = rng_.uniform(-theta, theta);
    s[Q] = rng_.uniform(-q, q);
    s[U] = rng_.uniform(-v, v);
    s[W] = rng_.uniform(-v, v);
    thetaRef = 0;
    maxSteps = static_cast<int>(5.0 / controlDt() + 0.5);
  }
  drawParams();
  s[Freq] = params.hoverFrequency();
  fCmd = s[Freq];
  gammaCmd = 0;
  pending_ = {};
  pendingHead_ = 0;
  drawNoise();
}

void DelFly::drawParams() {
  params = nominal;
  perturbDraws = 0;
  const double P = scenario.perturb;
  if (P == 0) return;
  // A vehicle that needs more than 90 % of the motor to hover has no altitude authority left:
  // it is not a variant of the DelFly but a different (failing) design, so draw again.
  do {
    ++perturbDraws;
    params = nominal;
    for (double* v : {&params.m, &params.I, &params.c1, &params.c2, &params.bxNominal,
                      &params.bzNominal, &params.lz, &params.lw, &params.servoOmega,
                      &params.servoZeta, &params.motorRate, &params.speedCorrection})
      *v *= rng_.uniform(1 - P, 1 + P);
  } while (params.hoverFrequency() > DelFlyScenario::kMaxHoverFraction * params.maxFrequency);
}

void DelFly::drawNoise() {
  if (scenario.obsNoiseScale == 0) return;
  // Box-Muller on the episode's stream: one pair of uniforms per channel (the cosine branch).
  for (int i = 0; i < kObs; ++i) {
    double u1 = 1 - rng_.nextDouble(), u2 = rng_.nextDouble();
    double z = std::sqrt(-2 * std::log(u1)) * std::cos(2 * 3.14159265358979323846 * u2);
    noise_[static_cast<size_t>(i)] = scenario.obsNoiseScale * DelFlyScenario::kNoiseStd[i] * z;
  }
}

void DelFly::resetHover(double theta0, double thetaRefIn) {
  pending_ = {};
  pendingHead_ = 0;
  noise_ = {};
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
  obs[0] = static_cast<float>(s[Theta] - thetaRef + noise_[0]);
  obs[1] = static_cast<float>(s[Q] + noise_[1]);
  obs[2] = static_cast<float>(s[U] + noise_[2]);
  obs[3] = static_cast<float>(s[W] + noise_[3]);
  obs[4] = static_cast<float>(s[Z] - zRef + noise_[4]);
}

DelFly::State DelFly::derivative(const State& x) const {
  const DelFlyParams& p = params;
  double f = std::clamp(x[Freq], 0.0, p.maxFrequency);
  double bx = 2 * p.bxNominal * f / p.dampingFrequency,
         bz = 2 * p.bzNominal * f / p.dampingFrequency;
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

void DelFly::advance(const double* action) {
  const DelFlyParams& p = params;
  gammaCmd = std::clamp(action[0], -p.maxDihedral, p.maxDihedral);
  double df = task == Task::A ? 0.0 : action[1];
  fCmd = std::clamp(p.hoverFrequency() + df, 0.0, p.maxFrequency);
  for (int k = 0; k < substeps; ++k)
    integrate();
}

void DelFly::observeExact(double* obs) const {
  obs[0] = s[Theta] - thetaRef;
  obs[1] = s[Q];
  obs[2] = s[U];
  obs[3] = s[W];
  obs[4] = s[Z] - zRef;
}

std::optional<OperatingPoint> DelFly::operatingPoint() const {
  std::vector<double> hover(kStates, 0.0);
  hover[Theta] = thetaRef;
  hover[Z] = zRef;
  hover[Freq] = params.hoverFrequency();
  return OperatingPoint{"hover", hover, {0, 0}};
}

std::vector<int> DelFly::neutralStates() const {
  return {X};
}

StepResult DelFly::step(const double* action) {
  double applied[kAct] = {action[0], action[1]};
  if (int k = scenario.delay; k > 0) {
    auto& slot = pending_[static_cast<size_t>(pendingHead_)];
    std::swap(applied[0], slot[0]);
    std::swap(applied[1], slot[1]);
    pendingHead_ = (pendingHead_ + 1) % k;
  }
  advance(applied);
  double df = task == Task::A ? 0.0 : applied[1];
  ++steps;
  double eTheta = s[Theta] - thetaRef, eZ = s[Z] - zRef;
  double dt = controlDt();
  double cost = eTheta * eTheta + 0.05 * s[Q] * s[Q] + 2 * eZ * eZ +
                0.1 * (s[U] * s[U] + s[W] * s[W]) + 0.1 * gammaCmd * gammaCmd + 0.001 * df * df;
  bool failed = std::fabs(s[Theta]) > 90 * kDeg || (task != Task::A && std::fabs(eZ) > 1.0) ||
                !std::isfinite(s[Theta]);
  drawNoise();
  double reward = -cost * dt - (failed ? 100.0 : 0.0);
  return {reward, failed, !failed && steps >= maxSteps};
}

double DelFly::shapedReward(const StepResult& r) const {
  if (r.terminated) return 0.0;
  double eTheta = s[Theta] - thetaRef, eZ = s[Z] - zRef;
  double df = fCmd - params.hoverFrequency();
  double cost =
      std::abs(eTheta) / 0.2 + std::abs(s[Q]) / 5 + std::abs(eZ) / 0.3 +
      (std::abs(s[U]) + std::abs(s[W])) / 2 +
      0.1 * (std::abs(gammaCmd) / params.maxDihedral + std::abs(df) / kFrequencyOffsetRange);
  return std::exp(-cost);
}

} // namespace shiftlaw::sim
