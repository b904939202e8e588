// Hold quality (sim/hold.h) against signals whose answer is known: a sustained sinusoid (its
// frequency), a decaying one, sensor-like noise and a still signal; and in closed loop, a
// Pendulum-v1 law built to be exactly marginal, whose oscillation frequency is the angle of its
// hand-derived eigenvalues, beside a damped law that holds.
#include "sim/controllers.h"
#include "sim/episode.h"
#include "sim/hold.h"
#include "sim/plants/gym.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

using namespace shiftlaw::sim;

namespace {

constexpr double kDt = 0.05, kTolerance = 0.2 * std::numbers::pi / 180;

std::vector<double> wave(double amplitude, double hz, double decayPerStep, int n) {
  std::vector<double> x;
  for (int k = 0; k < n; ++k)
    x.push_back(amplitude * std::pow(decayPerStep, k) *
                std::sin(2 * std::numbers::pi * hz * k * kDt + 0.3));
  return x;
}

TEST(Hold, ASustainedSinusoidIsALimitCycleAtItsFrequency) {
  HoldRecord r;
  detail::judgeOscillation(wave(0.02, 1.5, 1, 100), kDt, kTolerance, r);
  EXPECT_TRUE(r.limitCycle);
  EXPECT_NEAR(r.frequencyHz, 1.5, 0.01);
}

TEST(Hold, ADecayingOscillationIsNot) {
  HoldRecord r;
  // Halves every 10 steps: the last quarter is a quarter of the one before.
  detail::judgeOscillation(wave(0.05, 1.5, std::pow(0.5, 0.1), 100), kDt, kTolerance, r);
  EXPECT_FALSE(r.limitCycle);
}

TEST(Hold, NoiseAndStillnessAreNot) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.01);
  std::vector<double> jitter;
  for (int k = 0; k < 100; ++k)
    jitter.push_back(noise(rng));
  HoldRecord r;
  detail::judgeOscillation(jitter, kDt, kTolerance, r);
  EXPECT_FALSE(r.limitCycle); // above the tolerance, crossing often, but not repeating
  detail::judgeOscillation(std::vector<double>(100, 0.1), kDt, kTolerance, r);
  EXPECT_FALSE(r.limitCycle);
  EXPECT_EQ(r.frequencyHz, 0);
}

/// torque = a sin_th + b thdot, run from th in [-0.02, 0.02] with the tracker watching.
HoldRecord pendulumHold(double a, double b, uint64_t seed) {
  FloatLaw law({{{{a, {0, 1, 0}}, {b, {0, 0, 1}}}, -2, 2}}, {{-1, 1}, {-1, 1}, {-8, 8}});
  Pendulum p;
  p.reset(seed, 0.02, 0.0);
  Metrics<Pendulum> metrics;
  metrics.begin(p);
  EpisodeRecord r;
  for (int k = 0; k < Pendulum::kMaxSteps; ++k) {
    float obs[3];
    double u[1] = {0};
    p.observe(obs);
    law.act(obs, u);
    StepResult s = p.step(u);
    metrics.step(p, u);
    r.terminated = s.terminated;
  }
  metrics.end(p, r);
  EXPECT_TRUE(r.hold.has_value());
  return r.hold.value_or(HoldRecord{});
}

TEST(Hold, AMarginalPendulumLawOscillatesAtItsEigenvaluesAngle) {
  // With b = 0 the hand loop (test_loop_analysis.cpp) has determinant 1 and trace
  // T = 2 + dt^2 (15 + 3a): eigenvalues on the unit circle at angle acos(T / 2).
  const double a = -40;
  const double hz = std::acos((2 + kDt * kDt * (15 + 3 * a)) / 2) / (2 * std::numbers::pi * kDt);
  HoldRecord h = pendulumHold(a, 0, 3);
  EXPECT_TRUE(h.complete);
  EXPECT_TRUE(h.limitCycle);
  EXPECT_FALSE(h.holds);
  EXPECT_NEAR(h.frequencyHz, hz, 0.02); // sin th ~ th: a 2e-4 relative shift at 0.02 rad
  EXPECT_GT(h.peakToPeak, kTolerance);
  ASSERT_EQ(h.obsPeakToPeak.size(), 3u);
  EXPECT_NEAR(h.obsPeakToPeak[1], h.peakToPeak, 1e-3 * h.peakToPeak + 1e-7); // sin th ~ th
}

TEST(Hold, ADampedPendulumLawHolds) {
  HoldRecord h = pendulumHold(-20, -4, 3);
  EXPECT_TRUE(h.holds);
  EXPECT_FALSE(h.limitCycle);
  EXPECT_LT(h.peakToPeak, 1e-6);
  ASSERT_EQ(h.actionStep.size(), 1u);
  EXPECT_LT(h.actionStep[0], 1e-6);
}

} // namespace
