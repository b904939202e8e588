// The plants against reference/environments.md (Gymnasium 1.0.0, numpy seeding) and
// reference/delfly.md (the corrected DelFly model), and the episode runner.
#include "sim/episode.h"
#include "sim/plant_setup.h"
#include "sim/rng.h"
#include "sim/rtl/cosim.h"
#include "support/diagnostics.h"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

using namespace shiftlaw::sim;

namespace {

constexpr double kPi = 3.14159265358979323846, kDeg = kPi / 180;

TEST(Rng, SeedSequencePool) {
  SeedSequence s(0);
  EXPECT_EQ(s.pool()[0], 0xfe40eb07u);
  EXPECT_EQ(s.pool()[1], 0x4f363a36u);
  EXPECT_EQ(s.pool()[2], 0x4eb2009du);
  EXPECT_EQ(s.pool()[3], 0xc89a7aa7u);
}

TEST(Rng, Pcg64Vectors) {
  Pcg64 a(0);
  EXPECT_EQ(a.nextDouble(), 0.6369616873214543);
  EXPECT_EQ(a.nextDouble(), 0.2697867137638703);
  Pcg64 b(42);
  EXPECT_EQ(b.next64(), 0xc621fbcd16d92688ULL);
  EXPECT_EQ(b.next64(), 0x705a5661a791ffc1ULL);
  EXPECT_EQ(b.next64(), 0xdbcd12c26eda1624ULL);
  Pcg64 c(42);
  EXPECT_EQ(c.nextDouble(), 0.7739560485559633);
  EXPECT_EQ(c.nextDouble(), 0.4388784397520523);
}

TEST(Pendulum, ResetStatesAndObservation) {
  Pendulum p;
  p.reset(0);
  EXPECT_EQ(p.th, 0.8605556614246863);
  EXPECT_EQ(p.thdot, -0.4604265724722594);
  float obs[3];
  p.observe(obs);
  EXPECT_EQ(obs[0], 0.6520163f);
  EXPECT_EQ(obs[1], 0.758205f);
  EXPECT_EQ(obs[2], -0.46042657f);
  p.reset(1);
  EXPECT_EQ(p.th, 0.07427745862364432);
  EXPECT_EQ(p.thdot, 0.9009273926518706);
  p.reset(2);
  EXPECT_EQ(p.th, -1.497835135494595);
  EXPECT_EQ(p.thdot, -0.4030177131717534);
  p.reset(123, kPi / 2, 0.5);
  EXPECT_EQ(p.th, 0.5728752739487781);
  EXPECT_EQ(p.thdot, -0.4461789811977773);
}

struct Constant {
  double value;
  void act(const float*, double* action) { action[0] = value; }
};

TEST(Pendulum, ZeroTorqueReturnFromSeedZero) {
  Constant zero{0};
  EpisodeRecord r = runEpisode(Pendulum{}, zero, 0);
  EXPECT_NEAR(r.ret, -978.8000472468749, 1e-9);
  EXPECT_EQ(r.steps, 200);
  EXPECT_FALSE(r.terminated);
}

TEST(Pendulum, AnchorsOverAThousandSeeds) {
  std::vector<uint64_t> seeds;
  for (uint64_t s = 0; s < 1000; ++s)
    seeds.push_back(s);
  auto mean = [&](double u) {
    auto rs = evaluate(
        Pendulum{}, [&] { return std::make_unique<Constant>(Constant{u}); }, seeds, 2);
    return summarize(rs).mean;
  };
  EXPECT_NEAR(mean(0), -1210.1, 0.05);
  EXPECT_NEAR(mean(2), -1442.3, 0.05);
  EXPECT_NEAR(mean(7), -1442.3, 0.05); // clipped to the torque limit
}

TEST(MountainCar, ResetAndTruncation) {
  MountainCar m;
  m.reset(0);
  EXPECT_EQ(m.position, -0.6 + (-0.4 - -0.6) * 0.6369616873214543); // float64 until the first step
  EXPECT_EQ(m.velocity, 0);
  Constant zero{0};
  EpisodeRecord r = runEpisode(MountainCar{}, zero, 0);
  EXPECT_EQ(r.steps, 999);
  EXPECT_EQ(r.ret, 0);
  EXPECT_EQ(r.metrics.at("success"), 0);
  // Full throttle alone cannot climb out of the valley (power 0.0015 < gravity 0.0025);
  // the unclipped action is what costs: 999 * 0.1 * 1.5^2.
  Constant push{1.5};
  EpisodeRecord p = runEpisode(MountainCar{}, push, 0);
  EXPECT_EQ(p.steps, 999);
  EXPECT_NEAR(p.ret, -999 * 0.1 * 2.25, 1e-9);
}

struct PumpEnergy {
  void act(const float* obs, double* action) { action[0] = obs[1] >= 0 ? 1.0 : -1.0; }
};

TEST(MountainCar, EnergyPumpingReachesTheGoal) {
  // Push along the velocity: energy grows every step, so the car reaches x >= 0.45.
  PumpEnergy pump;
  for (uint64_t seed = 0; seed < 100; ++seed) {
    EpisodeRecord r = runEpisode(MountainCar{}, pump, seed);
    EXPECT_TRUE(r.terminated) << seed;
    EXPECT_GT(r.ret, 100 - 0.1 * r.steps - 1e-9);
    EXPECT_LT(r.steps, 300);
  }
}

TEST(CartPole, ResetTerminationAndReward) {
  CartPole c;
  c.reset(0);
  Pcg64 rng(0);
  EXPECT_EQ(c.x, -0.05 + 0.1 * rng.nextDouble());
  EXPECT_EQ(c.xDot, -0.05 + 0.1 * rng.nextDouble());
  // Always pushing right tips the pole left: it falls past 12 degrees in well under 500 steps,
  // and the terminating step still earns its reward.
  Constant right{1};
  EpisodeRecord r = runEpisode(CartPole{}, right, 0);
  EXPECT_TRUE(r.terminated);
  EXPECT_EQ(r.ret, r.steps);
  EXPECT_LT(r.steps, 40);
}

TEST(CartPole, OneStepByHand) {
  // From a known state, action 1: the reference formulas evaluated here by hand.
  CartPole c;
  c.x = 0.01, c.xDot = -0.02, c.theta = 0.03, c.thetaDot = 0.04;
  c.stepDiscrete(1);
  double temp = (10.0 + 0.05 * 0.04 * 0.04 * std::sin(0.03)) / 1.1;
  double thetaAcc = (9.8 * std::sin(0.03) - std::cos(0.03) * temp) /
                    (0.5 * (4.0 / 3.0 - 0.1 * std::cos(0.03) * std::cos(0.03) / 1.1));
  double xAcc = temp - 0.05 * thetaAcc * std::cos(0.03) / 1.1;
  EXPECT_DOUBLE_EQ(c.x, 0.01 + 0.02 * -0.02);
  EXPECT_DOUBLE_EQ(c.xDot, -0.02 + 0.02 * xAcc);
  EXPECT_DOUBLE_EQ(c.theta, 0.03 + 0.02 * 0.04);
  EXPECT_DOUBLE_EQ(c.thetaDot, 0.04 + 0.02 * thetaAcc);
}

TEST(DelFly, HoverIsAnEquilibrium) {
  DelFly d;
  EXPECT_NEAR(d.params.hoverFrequency(), 16.584, 0.001);
  d.resetHover(0, 0);
  DelFly::State dx = d.derivative(d.s);
  for (double v : dx)
    EXPECT_NEAR(v, 0, 1e-12);
}

/// Jacobian of the (u, theta, q) subsystem at hover by central differences.
Eigen::Matrix3d pitchJacobian(DelFly d) {
  const int idx[3] = {DelFly::U, DelFly::Theta, DelFly::Q};
  Eigen::Matrix3d J;
  for (int c = 0; c < 3; ++c) {
    DelFly::State a = d.s, b = d.s;
    double h = 1e-6;
    a[idx[c]] += h;
    b[idx[c]] -= h;
    DelFly::State da = d.derivative(a), db = d.derivative(b);
    for (int r = 0; r < 3; ++r)
      J(r, c) = (da[idx[r]] - db[idx[r]]) / (2 * h);
  }
  return J;
}

TEST(DelFly, LinearisedPitchDynamics) {
  // reference/delfly.md: no servo, no speed correction, B_x = 2 * 0.0722:
  // eigenvalues 1.766 +- 5.448j and -9.286.
  DelFly d;
  d.params.speedCorrection = 0;
  d.resetHover(0, 0);
  Eigen::EigenSolver<Eigen::Matrix3d> es(pitchJacobian(d));
  std::vector<std::complex<double>> ev(es.eigenvalues().begin(), es.eigenvalues().end());
  std::sort(ev.begin(), ev.end(), [](auto a, auto b) {
    return a.real() < b.real() || (a.real() == b.real() && a.imag() < b.imag());
  });
  EXPECT_NEAR(ev[0].real(), -9.286, 0.01);
  EXPECT_NEAR(ev[1].real(), 1.766, 0.01);
  EXPECT_NEAR(std::fabs(ev[1].imag()), 5.448, 0.01);
  // Heave: -2 b_z f0 / m at hover.
  DelFly::State a = d.s, b = d.s;
  a[DelFly::W] += 1e-6;
  b[DelFly::W] -= 1e-6;
  EXPECT_NEAR((d.derivative(a)[DelFly::W] - d.derivative(b)[DelFly::W]) / 2e-6, -1.068, 0.005);
}

/// The Paparazzi PD of delfly.md, acting at every RK4 step.
struct PitchPd {
  double act(const DelFly& d) const {
    double e = d.thetaRef - d.s[DelFly::Theta], eq = -d.s[DelFly::Q];
    double deg = 2 * (7800 * e + 1000 * eq) * 18.0 / 9600;
    return std::clamp(deg, -18.0, 18.0) * kDeg;
  }
};

TEST(DelFly, PdStepResponseMatchesTheReference) {
  DelFly d;
  d.setControlRate(1000);
  d.resetHover(0, 15 * kDeg);
  PitchPd pd;
  double rise = -1, settle = 0, peak = 0;
  for (int k = 1; k <= 3000; ++k) {
    double action[2] = {pd.act(d), 0};
    d.step(action);
    double t = k * 0.001, th = d.s[DelFly::Theta] / kDeg;
    if (rise < 0 && th >= 0.9 * 15) rise = t;
    if (std::fabs(th - 15) > 0.05 * 15) settle = t;
    peak = std::max(peak, th);
  }
  EXPECT_NEAR(rise, 0.236, 0.0236);
  EXPECT_NEAR(settle, 0.569, 0.0569);
  EXPECT_NEAR(peak, 16.49, 1.649);
  EXPECT_NEAR(d.s[DelFly::U], -0.52, 0.052);
  EXPECT_NEAR(d.s[DelFly::W], -0.30, 0.030);
}

TEST(DelFly, PdRecoveryMatchesTheReference) {
  DelFly d;
  d.setControlRate(1000);
  d.resetHover(20 * kDeg, 0);
  PitchPd pd;
  double recovered = 0, peakGamma = 0;
  for (int k = 1; k <= 2000; ++k) {
    double action[2] = {pd.act(d), 0};
    d.step(action);
    peakGamma = std::max(peakGamma, std::fabs(d.s[DelFly::Servo]) / kDeg);
    // Recovered: within 1 deg from then on (the first crossing, mid-overshoot, is earlier).
    if (std::fabs(d.s[DelFly::Theta]) >= 1 * kDeg) recovered = k * 0.001;
  }
  EXPECT_NEAR(recovered, 0.481, 0.0481);
  EXPECT_NEAR(peakGamma, 8.1, 0.81);
}

TEST(DelFly, OpenLoopDivergence) {
  // Constant f0, wings neutral, theta0 = 5 deg: |theta| > 45 deg in about 1.6 s without the
  // speed correction and about 4.1 s with it.
  for (double kc : {0.0, 10 * kDeg}) {
    DelFly d;
    d.params.speedCorrection = kc;
    d.setControlRate(1000);
    d.resetHover(5 * kDeg, 0);
    double t = -1;
    for (int k = 1; k <= 8000 && t < 0; ++k) {
      double action[2] = {0, 0};
      d.step(action);
      if (std::fabs(d.s[DelFly::Theta]) > 45 * kDeg) t = k * 0.001;
    }
    EXPECT_NEAR(t, kc == 0 ? 1.6 : 4.1, kc == 0 ? 0.16 : 0.41);
  }
}

} // namespace

// The registry's lookups are generated from the plants' own declarations; these are the facts
// they must come out as, from reference/environments.md (Gymnasium's spaces and limits) and
// reference/delfly.md, and the column names rollout CSVs and the example laws use.
TEST(PlantRegistry, NamesParseBothWaysAndUnknownNamesListTheKnownOnes) {
  std::vector<std::string> expected = {"pendulum", "mountaincar", "cartpole", "delfly"};
  EXPECT_EQ(envNames(), expected);
  for (const auto& name : expected)
    EXPECT_EQ(envName(parseEnv(name)), name);
  EXPECT_EQ(parseEnv("delfly"), EnvId::DelFly);
  EXPECT_EQ(envNameList(), "pendulum, mountaincar, cartpole or delfly");
  try {
    parseEnv("acrobot");
    FAIL() << "an unknown plant parsed";
  } catch (const shiftlaw::UserError& e) {
    EXPECT_NE(std::string(e.what()).find("'acrobot' (expected pendulum, mountaincar, cartpole "
                                         "or delfly)"),
              std::string::npos)
        << e.what();
  }
}

TEST(PlantRegistry, SignalsAreTheDocumentedOnes) {
  using V = std::vector<std::string>;
  EXPECT_EQ(observationNames(EnvId::Pendulum), (V{"cos_th", "sin_th", "thdot"}));
  EXPECT_EQ(observationUnits(EnvId::Pendulum), (V{"-", "-", "rad/s"}));
  EXPECT_EQ(actionNames(EnvId::Pendulum), (V{"torque"}));
  EXPECT_EQ(actionUnits(EnvId::Pendulum), (V{"N m"}));
  EXPECT_EQ(observationNames(EnvId::MountainCar), (V{"position", "velocity"}));
  EXPECT_EQ(actionNames(EnvId::MountainCar), (V{"force_cmd"})); // "force" is a Verilog keyword
  EXPECT_EQ(observationNames(EnvId::CartPole), (V{"x", "x_dot", "theta", "theta_dot"}));
  EXPECT_EQ(observationUnits(EnvId::CartPole), (V{"m", "m/s", "rad", "rad/s"}));
  EXPECT_EQ(observationNames(EnvId::DelFly), (V{"e_theta", "q", "u", "w", "e_z"}));
  EXPECT_EQ(observationUnits(EnvId::DelFly), (V{"rad", "rad/s", "m/s", "m/s", "m"}));
  EXPECT_EQ(actionNames(EnvId::DelFly), (V{"gamma_cmd", "delta_f"}));
  EXPECT_EQ(actionUnits(EnvId::DelFly), (V{"rad", "Hz"}));
}

TEST(PlantRegistry, RangesActionsAndShapingAreEachPlantsOwn) {
  using R = std::optional<std::pair<double, double>>;
  // Pendulum-v1: max_speed 8, max_torque 2; the observation's cos and sin.
  EXPECT_EQ(signalRange(EnvId::Pendulum, "thdot"), (R{{-8, 8}}));
  EXPECT_EQ(signalRange(EnvId::Pendulum, "cos_th"), (R{{-1, 1}}));
  EXPECT_EQ(signalRange(EnvId::Pendulum, "torque"), (R{{-2, 2}}));
  // MountainCarContinuous-v0: min/max position and max_speed.
  EXPECT_EQ(signalRange(EnvId::MountainCar, "position"), (R{{-1.2, 0.6}}));
  EXPECT_EQ(signalRange(EnvId::MountainCar, "velocity"), (R{{-0.07, 0.07}}));
  // CartPole-v1 bounds position and angle (twice the termination limits), not the rates.
  EXPECT_EQ(signalRange(EnvId::CartPole, "x"), (R{{-4.8, 4.8}}));
  EXPECT_EQ(signalRange(EnvId::CartPole, "x_dot"), R{});
  // The DelFly guarantees none: a student's ports take the data's.
  for (const char* name : {"e_theta", "q", "gamma_cmd", "delta_f"})
    EXPECT_EQ(signalRange(EnvId::DelFly, name), R{}) << name;
  EXPECT_EQ(signalRange(EnvId::Pendulum, "velocity"), R{}); // another plant's name

  EXPECT_TRUE(discreteActions(EnvId::CartPole));
  for (EnvId id : {EnvId::Pendulum, EnvId::MountainCar, EnvId::DelFly})
    EXPECT_FALSE(discreteActions(id)) << envName(id);
  EXPECT_TRUE(shapedByDefault(EnvId::MountainCar));
  EXPECT_TRUE(shapedByDefault(EnvId::DelFly));
  EXPECT_FALSE(shapedByDefault(EnvId::Pendulum));
  EXPECT_FALSE(shapedByDefault(EnvId::CartPole));

  EXPECT_EQ(actionHalfRange(EnvId::Pendulum, 0), 2.0);
  EXPECT_EQ(actionHalfRange(EnvId::MountainCar, 0), 1.0);
  EXPECT_DOUBLE_EQ(actionHalfRange(EnvId::DelFly, 0), 18 * kDeg); // the servo's limit
  EXPECT_EQ(actionHalfRange(EnvId::DelFly, 1), 5.0);              // +-5 Hz around hover
}

TEST(PlantRegistry, MountainCarShapingIsTheThesisFormula) {
  MountainCar car;
  car.reset(0);
  car.velocity = 0.02;
  StepResult r{-0.1, false, false};
  // Appendix B.3: + 5 |v| - 1 every step, + 10 at the goal.
  EXPECT_DOUBLE_EQ(car.shapedReward(r), -0.1 + 5 * 0.02 - 1);
  car.position = 0.45;
  EXPECT_DOUBLE_EQ(car.shapedReward(r), -0.1 + 5 * 0.02 - 1 + 10);
}

// The one plant set-up (sim/plant_setup.h): the DelFly takes --task and --control-hz, checked;
// other plants ignore them (test_delfly_scenarios checks the scenario flags).
TEST(PlantSetup, ConfiguresTheDelFlyOnly) {
  PlantSetup a = plantSetup(EnvId::DelFly, "A", 500);
  DelFly d;
  configurePlant(d, a);
  EXPECT_EQ(d.task, DelFly::Task::A);
  EXPECT_EQ(d.substeps, 2);
  EXPECT_DOUBLE_EQ(controlPeriod(d), 0.002);
  DelFly byDefault, configured;
  configurePlant(configured, plantSetup(EnvId::DelFly, "B", 200));
  EXPECT_EQ(configured.substeps, byDefault.substeps);
  EXPECT_EQ(configured.task, byDefault.task);
  EXPECT_THROW(plantSetup(EnvId::DelFly, "D", 200), shiftlaw::UserError);
  EXPECT_THROW(plantSetup(EnvId::DelFly, "A", 300), shiftlaw::UserError);
  EXPECT_NO_THROW(plantSetup(EnvId::Pendulum, "C", 300));
  int substeps = withPlant(EnvId::DelFly, a, [](auto plant) {
    if constexpr (std::is_same_v<decltype(plant), DelFly>) return plant.substeps;
    return 0;
  });
  EXPECT_EQ(substeps, 2);
}

// cosim's RTL == fixed-point check names the first seed that differs.
TEST(Cosim, RtlFixedMismatchNamesTheFirstSeed) {
  std::vector<EpisodeRecord> rtl(3), fixed(3);
  for (int i = 0; i < 3; ++i) {
    rtl[i].ret = fixed[i].ret = -10.0 * i;
    rtl[i].steps = fixed[i].steps = 200;
  }
  EXPECT_EQ(rtlFixedMismatch({7, 8, 9}, rtl, fixed), "");
  fixed[1].steps = 199;
  fixed[2].ret = 1;
  EXPECT_EQ(rtlFixedMismatch({7, 8, 9}, rtl, fixed),
            "seed 8: RTL return -10 (200 steps) differs from fixed-point -10 (199 steps)");
}
