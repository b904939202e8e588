// The closed-loop analysis (sim/analysis) against answers derived by hand: Pendulum-v1's map
// about upright with a PD law in closed form, a law built to be exactly marginal, a
// discrete integrator's delay and gain margins in closed form, and the rounding disturbance
// bound against the worst of many simulated error sequences on the real (nonlinear) plant.
#include "compiler/driver/compile.h"
#include "sim/analysis/closed_loop.h"
#include "sim/analysis/linearize.h"
#include "sim/analysis/loop_analysis.h"
#include "sim/analysis/stability_gate.h"
#include "sim/baselines.h"
#include "sim/plants/delfly.h"
#include "sim/plants/gym.h"
#include "tests/support/pendulum_by_hand.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <random>

using namespace shiftlaw::sim;
using shiftlaw::testing::pendulumPd;
using shiftlaw::testing::pendulumRoots;

namespace {

constexpr double kDt = Pendulum::kControlDt;

/// Pendulum-v1 about upright (th, thdot), by hand: thdot+ = thdot + (15 sin th + 3 u) dt and
/// th+ = th + thdot+ dt (semi-implicit Euler), so A = [[1 + 15 dt^2, dt], [15 dt, 1]] and
/// B = [3 dt^2, 3 dt]'; the law's gain through sin th ~ th is [a, b].
LinearLoop pendulumByHand(double a, double b) {
  LinearLoop l;
  l.A.resize(2, 2);
  l.A << 1 + 15 * kDt * kDt, kDt, 15 * kDt, 1;
  l.B.resize(2, 1);
  l.B << 3 * kDt * kDt, 3 * kDt;
  l.L.resize(1, 2);
  l.L << a, b;
  return l;
}

TEST(LoopAnalysis, PendulumAboutUprightMatchesTheHandLinearisation) {
  const double a = -20, b = -4;
  Pendulum p;
  OperatingPoint op = *Pendulum{}.operatingPoint();
  LinearLoop loop = linearize(p, op, pendulumPd(a, b));
  LinearLoop hand = pendulumByHand(a, b);
  EXPECT_LT((loop.A - hand.A).cwiseAbs().maxCoeff(), 1e-9) << loop.A;
  EXPECT_LT((loop.B - hand.B).cwiseAbs().maxCoeff(), 1e-9) << loop.B;
  EXPECT_LT((loop.L - hand.L).cwiseAbs().maxCoeff(), 1e-9) << loop.L;
  auto [r1, r2] = pendulumRoots(a, b);
  std::vector<std::complex<double>> eig = eigenvalues(closedLoopMatrix(loop));
  ASSERT_EQ(eig.size(), 2u);
  EXPECT_LT(std::abs(eig[0] - r1), 1e-9) << eig[0] << " vs " << r1;
  EXPECT_LT(std::abs(eig[1] - r2), 1e-9) << eig[1] << " vs " << r2;
  EXPECT_NEAR(spectralRadius(closedLoopMatrix(loop)), std::abs(r1), 1e-9);
}

// With no rate feedback (b = 0) the determinant is exactly 1 and, for -4/dt^2 < P < 0, the
// roots are a complex pair on the unit circle: the default student's upright, zero damping.
TEST(LoopAnalysis, ALawWithoutDampingIsExactlyMarginal) {
  Pendulum p;
  LinearLoop loop = linearize(p, *Pendulum{}.operatingPoint(), pendulumPd(-10, 0));
  std::vector<std::complex<double>> eig = eigenvalues(closedLoopMatrix(loop));
  EXPECT_NEAR(std::abs(eig[0]), 1, 1e-9);
  EXPECT_NEAR(std::abs(eig[1]), 1, 1e-9);
  EXPECT_GT(std::abs(eig[0].imag()), 0.1); // an oscillation, not a drift
  Margins m = margins(loop);
  EXPECT_FALSE(m.gainUp || m.gainDown);
  EXPECT_EQ(m.delaySteps, -1);
}

/// A discrete integrator x+ = x + dt u, observed as it is: the simplest loop with a delay
/// margin in closed form.
struct Integrator {
  static constexpr int kObs = 1, kAct = 1;
  static constexpr std::array<Signal, 1> kStateSignals = {{{"x", "m"}}};
  static constexpr double kStep = 0.1;
  double x = 0;
  void getState(double* s) const { s[0] = x; }
  void setState(const double* s) { x = s[0]; }
  void advance(const double* u) { x += kStep * u[0]; }
  void observeExact(double* obs) const { obs[0] = x; }
  std::optional<OperatingPoint> operatingPoint() const { return OperatingPoint{"rest", {0}, {0}}; }
};

// u = -k x with loop gain g = dt k: with d steps of delay the characteristic polynomial is
// z^d (z - 1) + g, whose roots cross the unit circle at z = e^{i w} with |e^{i w} - 1| = g and
// d w + (pi / 2 + w / 2) = pi: w = pi / (2 d + 1), so the loop is stable iff
// g < 2 sin(pi / (2 (2 d + 1))). For g = 0.3: 2, 1, 0.618, 0.445, 0.347 for d = 0..4 and
// 0.285 at d = 5: a delay margin of 4 steps. Without delay the root is 1 - g' (g' the scaled
// gain): the gain margin up is 2 / g, and down the loop is stable to any gain above 0.
TEST(LoopAnalysis, AnIntegratorsMarginsMatchTheClosedForm) {
  const double k = 3, g = Integrator::kStep * k;
  FloatLaw law({FloatPolynomial{{{-k, {1}}}, -100, 100}}, {{-10, 10}});
  LinearLoop loop = linearize(Integrator{}, *Integrator{}.operatingPoint(), law);
  Margins m = margins(loop);
  EXPECT_EQ(m.delaySteps, 4);
  for (int d = 0; d <= 6; ++d) {
    bool stable = g < 2 * std::sin(M_PI / (2 * (2 * d + 1)));
    EXPECT_EQ(spectralRadius(closedLoopMatrix(loop, d)) < 1, stable) << "delay " << d;
  }
  ASSERT_TRUE(m.gainUp.has_value());
  EXPECT_NEAR(*m.gainUp, 2 / g, 1e-6); // the crossing of 1 - kMarginalTolerance
  ASSERT_TRUE(m.gainDown.has_value());
  EXPECT_LT(*m.gainDown, 1e-6); // marginal (a pure integrator) only at zero gain
}

// The margins found are where the loop really changes: the spectral radius is 1 there, and the
// real plant with the law's output scaled just past the up margin swings away from upright,
// while just inside it settles.
TEST(LoopAnalysis, ThePendulumsGainMarginIsWhereTheRealPlantStopsSettling) {
  const double a = -20, b = -4;
  Pendulum p;
  LinearLoop loop = linearize(p, *Pendulum{}.operatingPoint(), pendulumPd(a, b));
  Margins m = margins(loop);
  ASSERT_TRUE(m.gainUp && m.gainDown);
  EXPECT_NEAR(spectralRadius(closedLoopMatrix(loop, 0, *m.gainUp)), 1, 1e-6);
  EXPECT_NEAR(spectralRadius(closedLoopMatrix(loop, 0, *m.gainDown)), 1, 1e-6);
  // Jury's conditions on z^2 - T z + D with both gains scaled by k: 1 - T + D = -dt^2 P > 0
  // (the law holds against gravity: k > -15 / 3a) and 1 + T + D = 4 + 15 dt^2 + k (3 a dt^2 +
  // 6 b dt) > 0 (no root at -1); |D| < 1 holds further out.
  EXPECT_NEAR(*m.gainDown, -15 / (3 * a), 1e-6);
  EXPECT_NEAR(*m.gainUp, (4 + 15 * kDt * kDt) / -(3 * a * kDt * kDt + 6 * b * kDt), 1e-6);
  auto finalDeviation = [&](double gain) {
    FloatLaw law = pendulumPd(gain * a, gain * b);
    Pendulum q;
    q.th = 1e-3, q.thdot = 0;
    double worstLate = 0;
    for (int k = 0; k < 400; ++k) {
      float obs[3];
      q.observe(obs);
      double u = 0;
      law.evaluate(obs, &u);
      q.step(&u);
      if (k >= 300) worstLate = std::max(worstLate, std::abs(angleNormalize(q.th)));
    }
    return worstLate;
  };
  EXPECT_LT(finalDeviation(0.99 * *m.gainUp), 1e-3);
  EXPECT_GT(finalDeviation(1.01 * *m.gainUp), 1e-3);
  EXPECT_LT(finalDeviation(1.01 * *m.gainDown), 1e-3);
  EXPECT_GT(finalDeviation(0.99 * *m.gainDown), 1e-3);
}

// An error of at most e on the torque, every step: the bound on th is never exceeded by the
// real plant under random +-e sequences, and the worst of them comes within 2x of it.
TEST(LoopAnalysis, TheRoundingBoundHoldsOnTheRealPlantAndIsNearlyAttained) {
  const double a = -20, b = -4, e = 0.01;
  FloatLaw law = pendulumPd(a, b);
  LinearLoop loop = linearize(Pendulum{}, *Pendulum{}.operatingPoint(), law);
  std::vector<double> bound = disturbanceBound(loop, {e});
  ASSERT_EQ(bound.size(), 2u);
  ASSERT_TRUE(std::isfinite(bound[0]) && bound[0] > 0);
  std::mt19937_64 rng(7);
  double worst = 0;
  for (int sequence = 0; sequence < 300; ++sequence) {
    Pendulum q;
    for (int k = 0; k < 200; ++k) {
      double obs[3];
      q.observeExact(obs);
      double u = 0;
      law.evaluate(obs, &u);
      u += (rng() & 1) ? e : -e;
      q.advance(&u);
      worst = std::max(worst, std::abs(q.th));
    }
  }
  EXPECT_LE(worst, bound[0] * (1 + 1e-6)) << "bound " << bound[0];
  EXPECT_GE(worst, 0.5 * bound[0]) << "bound " << bound[0];
  // Unstable: no bound.
  LinearLoop open = loop;
  open.L.setZero();
  EXPECT_TRUE(std::isinf(disturbanceBound(open, {e})[0]));
}

TEST(LoopAnalysis, ThePendulumsAdvanceIsItsStepsDynamics) {
  Pendulum a, b;
  a.reset(3), b.reset(3);
  for (double u : {0.7, -2.5, 1.9, 0.0}) {
    a.step(&u);
    double clipped = std::clamp(static_cast<double>(static_cast<float>(u)), -2.0, 2.0);
    b.advance(&clipped);
    EXPECT_EQ(a.th, b.th);
    EXPECT_EQ(a.thdot, b.thdot);
  }
}

/// How a small pitch offset at hover evolves on the real DelFly (RK4 at 1 kHz, task B, its own
/// delay ring) under `law` with its output scaled by `gain`: the largest |theta - theta_ref|
/// over the last of 10 s divided by that over the second second (above 1: growing; below 1:
/// settling; infinite: the episode failed).
double delflyGrowth(const FloatLaw& law, double gain, int delay) {
  DelFly d;
  d.scenario.delay = delay;
  d.resetHover(0.02, 0);
  const int perSecond = static_cast<int>(1 / d.controlDt() + 0.5), steps = 10 * perSecond;
  double early = 0, late = 0;
  for (int k = 0; k < steps; ++k) {
    float obs[DelFly::kObs];
    d.observe(obs);
    double action[DelFly::kAct] = {0, 0};
    law.evaluate(obs, action);
    for (double& a : action)
      a *= gain;
    if (d.step(action).terminated) return std::numeric_limits<double>::infinity();
    double e = std::abs(d.s[DelFly::Theta] - d.thetaRef);
    if (k >= perSecond && k < 2 * perSecond) early = std::max(early, e);
    if (k >= steps - perSecond) late = std::max(late, e);
  }
  return late / early;
}

// The DelFly's hover is a fixed point of its step; the flight PD holds it with margins, the
// horizontal position is set apart, and each margin is where the real plant (RK4 at 1 kHz,
// its own delay ring) changes from settling to growing.
TEST(LoopAnalysis, TheFlightPdAtHoverHasMarginsTheRealDelFlyConfirms) {
  DelFly d;
  OperatingPoint hover = *d.operatingPoint();
  DelFly at = d;
  at.setState(hover.state.data());
  at.advance(hover.action.data());
  for (int i = 0; i < DelFly::kStates; ++i)
    EXPECT_NEAR(at.s[static_cast<size_t>(i)], hover.state[static_cast<size_t>(i)], 1e-12) << i;

  shiftlaw::runtime::ExpandedLaw pd =
      shiftlaw::exactLaw("delfly_pd.law", kDelFlyFlightPd, shiftlaw::CompileOptions{});
  LoopAnalysis a = analyzeLoop(d, pd, {1e-3, 1e-3});
  ASSERT_EQ(a.none, "");
  EXPECT_EQ(a.neutral, std::vector<std::string>{"x"});
  EXPECT_EQ(a.states.size(), 8u);
  EXPECT_TRUE(a.written.stable()) << a.written.spectralRadius;
  const Margins& m = a.written.margins;
  ASSERT_TRUE(m.gainUp.has_value());
  ASSERT_GE(m.delaySteps, 1);
  EXPECT_FALSE(m.delayUnbounded());
  FloatLaw law = FloatLaw::fromLawImpl(pd, false);
  LinearLoop loop = linearize(d, hover, law);
  EXPECT_NEAR(spectralRadius(closedLoopMatrix(loop, 0, *m.gainUp)), 1, 1e-6);
  EXPECT_LT(delflyGrowth(law, 0.97 * *m.gainUp, 0), 1);
  EXPECT_GT(delflyGrowth(law, 1.03 * *m.gainUp, 0), 1);
  // The delay ring holds at most 8 steps: check the delay margin of the PD at a gain whose
  // margin is shorter than that.
  LinearLoop stiff = loop;
  const double gain = 3;
  stiff.L *= gain;
  Margins sm = margins(stiff);
  ASSERT_GE(sm.delaySteps, 1);
  ASSERT_LT(sm.delaySteps, DelFlyScenario::kMaxDelay);
  EXPECT_LT(delflyGrowth(law, gain, sm.delaySteps), 1) << sm.delaySteps;
  EXPECT_GT(delflyGrowth(law, gain, sm.delaySteps + 1), 1) << sm.delaySteps;
  // Rounding: a finite bound on every analysed state.
  ASSERT_EQ(a.implemented.roundingBound.size(), 8u);
  for (double b : a.implemented.roundingBound)
    EXPECT_TRUE(std::isfinite(b));
}

TEST(LoopAnalysis, PlantsWithoutALinearAnalysisSayWhy) {
  shiftlaw::runtime::ExpandedLaw law = shiftlaw::exactLaw(
      "one.law", "input a in [-1, 1]\ninput b in [-1, 1]\noutput u in [-1, 1]\nu = a\n",
      shiftlaw::CompileOptions{});
  LoopAnalysis car = analyzeLoop(EnvId::MountainCar, {}, law, {});
  EXPECT_NE(car.none.find("no operating point"), std::string::npos) << car.none;
  EXPECT_EQ(loopAnalysisJson(car)["analysis"], nullptr);
  shiftlaw::runtime::ExpandedLaw four = shiftlaw::exactLaw(
      "four.law",
      "input a in [-1, 1]\ninput b in [-1, 1]\ninput c in [-1, 1]\ninput d in [-1, 1]\n"
      "output u in [-1, 1]\nu = c\n",
      shiftlaw::CompileOptions{});
  LoopAnalysis pole = analyzeLoop(EnvId::CartPole, {}, four, {});
  EXPECT_NE(pole.none.find("discrete"), std::string::npos) << pole.none;
}

/// torque = c + a sin_th + b thdot: a PD law with an offset.
FloatLaw offsetPd(double c, double a, double b) {
  FloatPolynomial torque{{{c, {0, 0, 0}}, {a, {0, 1, 0}}, {b, {0, 0, 1}}}, -2, 2};
  return FloatLaw({torque}, {{-1, 1}, {-1, 1}, {-8, 8}});
}

TEST(LoopAnalysis, AnOffsetLawRestsWhereGravityAndItsTorqueBalance) {
  // At rest thdot = 0 and 15 sin th + 3 (c + a sin th) = 0: sin th = -3 c / (15 + 3 a).
  const double c = 0.3, a = -20, b = -4;
  const double th = std::asin(-3 * c / (15 + 3 * a));
  Pendulum p;
  OperatingPoint op = *p.operatingPoint();
  FloatLaw law = offsetPd(c, a, b);
  std::optional<OperatingPoint> rest = loopEquilibrium(p, op, detail::lawController(law));
  ASSERT_TRUE(rest.has_value());
  EXPECT_NEAR(rest->state[0], th, 1e-9);
  EXPECT_NEAR(rest->state[1], 0, 1e-9);
  EXPECT_NEAR(rest->action[0], c + a * std::sin(th), 1e-9);
  // The figures are about the rest: the law's gain there is a cos th through sin th.
  std::optional<LoopFigures> f = controllerFigures(p, detail::lawController(law));
  ASSERT_TRUE(f.has_value());
  EXPECT_FALSE(f->restsAtPoint);
  EXPECT_NEAR(f->gain(0, 0), a * std::cos(th), 1e-6);
  EXPECT_NEAR(f->gain(0, 1), b, 1e-6);
  EXPECT_NEAR(f->output[0], c, 1e-12); // at upright itself
}

TEST(LoopAnalysis, ALawThatPushesAwayRestsNowhereNearThePoint) {
  // a = +5 adds to gravity: from upright the offset tips the pendulum over.
  Pendulum p;
  FloatLaw law = offsetPd(0.3, 5, 0);
  EXPECT_FALSE(loopEquilibrium(p, *p.operatingPoint(), detail::lawController(law)).has_value());
  std::optional<LoopFigures> f = controllerFigures(p, detail::lawController(law));
  ASSERT_TRUE(f.has_value());
  EXPECT_TRUE(f->rest.empty()); // linearised at the point itself, and says so
}

TEST(StabilityGate, JudgesThePendulumPdByItsHandRoots) {
  const double a = -20, b = -4;
  auto [z1, z2] = pendulumRoots(a, b);
  const double radius = std::max(std::abs(z1), std::abs(z2));
  StabilityVerdict pass = checkStability(EnvId::Pendulum, {}, pendulumPd(a, b), {radius + 1e-6, 0});
  EXPECT_TRUE(pass.pass) << pass.reason;
  EXPECT_NEAR(pass.spectralRadius, radius, 1e-9);
  StabilityVerdict fail = checkStability(EnvId::Pendulum, {}, pendulumPd(a, b), {radius - 1e-3, 0});
  EXPECT_FALSE(fail.pass);
  EXPECT_NEAR(fail.excess, 1e-3, 1e-8);
  EXPECT_NE(fail.reason.find("spectral radius"), std::string::npos) << fail.reason;
  // No operating point: nothing to judge, so it passes.
  FloatLaw car({{{{1, {1, 0}}}, -1, 1}}, {{-1.2, 0.6}, {-0.07, 0.07}});
  EXPECT_TRUE(checkStability(EnvId::MountainCar, {}, car, {0.5, 3}).pass);
}

TEST(StabilityGate, AskedForADelayItCannotTakeTheLoopFails) {
  // The flight PD is stable with 11 steps of delay at 200 Hz and not with 12 (its margin).
  shiftlaw::runtime::ExpandedLaw exact =
      shiftlaw::exactLaw("pd.law", kDelFlyFlightPd, shiftlaw::CompileOptions{});
  FloatLaw pd = FloatLaw::fromLawImpl(exact, false);
  Margins m = analyzeLoop(EnvId::DelFly, {}, exact, {}).written.margins;
  ASSERT_GT(m.delaySteps, 0);
  EXPECT_TRUE(checkStability(EnvId::DelFly, {}, pd, {0, m.delaySteps}).pass);
  StabilityVerdict late = checkStability(EnvId::DelFly, {}, pd, {0, m.delaySteps + 1});
  EXPECT_FALSE(late.pass);
  EXPECT_NE(late.reason.find("delay"), std::string::npos) << late.reason;
}

} // namespace
