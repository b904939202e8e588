#include "sim/plants/gym.h"

#include <algorithm>
#include <cmath>

namespace shiftlaw::sim {

double angleNormalize(double x) {
  constexpr double kPi = 3.14159265358979323846, kTwoPi = 2 * kPi;
  double r = std::fmod(x + kPi, kTwoPi); // truncating; Python's % floors
  if (r < 0) r += kTwoPi;
  return r - kPi;
}

// ---- Pendulum-v1 ----

void Pendulum::reset(uint64_t seed) {
  reset(seed, 3.14159265358979323846, 1.0);
}

void Pendulum::reset(uint64_t seed, double xInit, double yInit) {
  Pcg64 rng(seed);
  th = rng.uniform(-xInit, xInit);
  thdot = rng.uniform(-yInit, yInit);
  steps = 0;
}

void Pendulum::observe(float* obs) const {
  obs[0] = static_cast<float>(std::cos(th));
  obs[1] = static_cast<float>(std::sin(th));
  obs[2] = static_cast<float>(thdot);
}

namespace {
constexpr double kMaxTorque = 2.0;
}

StepResult Pendulum::step(const double* action) {
  // The action arrives as a float32 array.
  double u =
      std::clamp(static_cast<double>(static_cast<float>(action[0])), -kMaxTorque, kMaxTorque);
  double an = angleNormalize(th);
  double cost = an * an + 0.1 * thdot * thdot + 0.001 * (u * u);
  advance(&u);
  ++steps;
  return {-cost, false, steps >= kMaxSteps};
}

void Pendulum::advance(const double* action) {
  constexpr double g = 10.0, m = 1.0, l = 1.0, dt = kControlDt, maxSpeed = 8;
  double u = std::clamp(action[0], -kMaxTorque, kMaxTorque); // step() clipped it already
  double newThdot = thdot + (3 * g / (2 * l) * std::sin(th) + 3.0 / (m * l * l) * u) * dt;
  newThdot = std::clamp(newThdot, -maxSpeed, maxSpeed);
  th = th + newThdot * dt; // with the clipped velocity
  thdot = newThdot;
}

void Pendulum::observeExact(double* obs) const {
  obs[0] = std::cos(th);
  obs[1] = std::sin(th);
  obs[2] = thdot;
}

// ---- MountainCarContinuous-v0 ----

void MountainCar::reset(uint64_t seed) {
  Pcg64 rng(seed);
  position = rng.uniform(-0.6, -0.4);
  velocity = 0;
  steps = 0;
}

void MountainCar::observe(float* obs) const {
  obs[0] = static_cast<float>(position);
  obs[1] = static_cast<float>(velocity);
}

StepResult MountainCar::step(const double* action) {
  constexpr double minPosition = -1.2, maxPosition = 0.6, maxSpeed = 0.07, goalPosition = 0.45,
                   goalVelocity = 0, power = 0.0015;
  double a = static_cast<float>(action[0]);
  double force = std::min(std::max(a, -1.0), 1.0);
  // numpy scalars promote to float64 here; the state is stored back as float32.
  double pos = position, vel = velocity;
  vel += force * power - 0.0025 * std::cos(3 * pos);
  if (vel > maxSpeed) vel = maxSpeed;
  if (vel < -maxSpeed) vel = -maxSpeed;
  pos += vel;
  if (pos > maxPosition) pos = maxPosition;
  if (pos < minPosition) pos = minPosition;
  if (pos == minPosition && vel < 0) vel = 0;
  bool terminated = pos >= goalPosition && vel >= goalVelocity;
  double reward = (terminated ? 100.0 : 0.0) - std::pow(a, 2) * 0.1; // the unclipped action
  position = static_cast<float>(pos);
  velocity = static_cast<float>(vel);
  // (both now hold float32 values)
  ++steps;
  return {reward, terminated, !terminated && steps >= kMaxSteps};
}

// ---- CartPole-v1 ----

void CartPole::reset(uint64_t seed) {
  Pcg64 rng(seed);
  x = rng.uniform(-0.05, 0.05);
  xDot = rng.uniform(-0.05, 0.05);
  theta = rng.uniform(-0.05, 0.05);
  thetaDot = rng.uniform(-0.05, 0.05);
  steps = 0;
}

void CartPole::observe(float* obs) const {
  obs[0] = static_cast<float>(x);
  obs[1] = static_cast<float>(xDot);
  obs[2] = static_cast<float>(theta);
  obs[3] = static_cast<float>(thetaDot);
}

StepResult CartPole::step(const double* action) {
  return stepDiscrete(action[0] > 0 ? 1 : 0);
}

StepResult CartPole::stepDiscrete(int action) {
  constexpr double gravity = 9.8, massCart = 1.0, massPole = 0.1, totalMass = massPole + massCart,
                   length = 0.5, poleMassLength = massPole * length, forceMag = 10.0,
                   tau = kControlDt;
  constexpr double thetaThreshold = 12 * 2 * 3.14159265358979323846 / 360, xThreshold = 2.4;
  double force = action == 1 ? forceMag : -forceMag;
  double costheta = std::cos(theta), sintheta = std::sin(theta);
  double temp = (force + poleMassLength * (thetaDot * thetaDot) * sintheta) / totalMass;
  double thetaAcc = (gravity * sintheta - costheta * temp) /
                    (length * (4.0 / 3.0 - massPole * (costheta * costheta) / totalMass));
  double xAcc = temp - poleMassLength * thetaAcc * costheta / totalMass;
  // Euler, every update from the pre-step values.
  x = x + tau * xDot;
  xDot = xDot + tau * xAcc;
  theta = theta + tau * thetaDot;
  thetaDot = thetaDot + tau * thetaAcc;
  bool terminated =
      x < -xThreshold || x > xThreshold || theta < -thetaThreshold || theta > thetaThreshold;
  ++steps;
  return {1.0, terminated, !terminated && steps >= kMaxSteps};
}

} // namespace shiftlaw::sim
