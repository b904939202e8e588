// Linear stability over a population of vehicles (sim/analysis/population_stability.h) against
// answers that do not come from it: the pendulum PD's radius in closed form (every "vehicle"
// of an unperturbed plant is the same one), a law built to be exactly marginal (each vehicle
// then counts half through the ramp), and each perturbed DelFly's verdict against two twin
// simulations of its nonlinear loop: an unstable vehicle pulls them apart, a stable one brings
// them together.
#include "sim/analysis/population_stability.h"

#include "compiler/driver/compile.h"
#include "sim/analysis/closed_loop.h"
#include "sim/analysis/linearize.h"
#include "sim/baselines.h"
#include "sim/plants/delfly.h"
#include "sim/plants/gym.h"
#include "tests/support/pendulum_by_hand.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <deque>

using namespace shiftlaw::sim;
using shiftlaw::testing::pendulumPd;
using shiftlaw::testing::pendulumRoots;

namespace {

/// The larger of the hand loop's root moduli.
double pendulumRadius(double a, double b) {
  auto [z1, z2] = pendulumRoots(a, b);
  return std::max(std::abs(z1), std::abs(z2));
}

StabilityPopulation seeds(PlantSetup setup, uint64_t n) {
  StabilityPopulation p{setup, {}, 100};
  for (uint64_t s = 0; s < n; ++s)
    p.seeds.push_back(s);
  return p;
}

TEST(PopulationStability, AnUnperturbedPlantIsOneVehicleWithTheHandRadius) {
  PopulationStability s = populationStability(EnvId::Pendulum, seeds({}, 20), pendulumPd(-20, -4));
  ASSERT_EQ(s.vehicles, 20);
  EXPECT_EQ(s.unstable, 0);
  EXPECT_EQ(s.softUnstable, 0);
  EXPECT_EQ(s.penalty(100), 0);
  for (double r : s.radii)
    EXPECT_NEAR(r, pendulumRadius(-20, -4), 1e-9);
}

TEST(PopulationStability, AnExactlyMarginalLawCountsHalfAVehicleEach) {
  // b = 0: D = 1 and the roots are a complex pair on the unit circle (-20: T^2/4 < 1).
  ASSERT_NEAR(pendulumRadius(-20, 0), 1.0, 1e-15);
  PopulationStability s = populationStability(EnvId::Pendulum, seeds({}, 10), pendulumPd(-20, 0));
  EXPECT_EQ(s.unstable, 10); // marginal is not stable (sim::isStable)
  EXPECT_NEAR(s.softUnstable, 5, 1e-4);
  EXPECT_NEAR(s.penalty(100), 50, 1e-2);
}

/// Twin copies of one vehicle's nonlinear loop (the law in double on the exact observation,
/// the vehicle's own command delay) from its operating point, 1e-8 rad apart in pitch: how
/// much further apart they are after `steps` (the horizontal position, a drift, left out).
double twinSpread(const DelFly& vehicle, const FloatLaw& law, int steps) {
  OperatingPoint op = *vehicle.operatingPoint();
  std::array<DelFly, 2> twins{vehicle, vehicle};
  std::array<std::deque<std::array<double, DelFly::kAct>>, 2> inFlight;
  for (size_t i = 0; i < 2; ++i) {
    std::vector<double> x = op.state;
    if (i == 1) x[DelFly::Theta] += 1e-8;
    twins[i].setState(x.data());
    inFlight[i].assign(static_cast<size_t>(vehicle.commandDelay()), {op.action[0], op.action[1]});
  }
  auto distance = [&] {
    double d = 0;
    for (int k = 0; k < DelFly::kStates; ++k)
      if (k != DelFly::X) d += std::pow(twins[1].s[k] - twins[0].s[k], 2);
    return std::sqrt(d);
  };
  const double start = distance();
  for (int step = 0; step < steps; ++step)
    for (size_t i = 0; i < 2; ++i) {
      std::array<double, DelFly::kObs> obs{};
      twins[i].observeExact(obs.data());
      std::array<double, DelFly::kAct> u{};
      law.evaluate(static_cast<const double*>(obs.data()), u.data());
      inFlight[i].push_back(u);
      twins[i].advance(inFlight[i].front().data());
      inFlight[i].pop_front();
    }
  return distance() / start;
}

TEST(PopulationStability, EachPerturbedVehicleIsJudgedAsItsOwnSimulatedLoopBehaves) {
  // The flight PD on task B's vehicles perturbed by 0.4 and 15 ms late: some it holds, some
  // not. Over 40 s of twin simulation a radius 5e-4 from 1 grows or shrinks the gap by e^4.
  PlantSetup setup;
  setup.delflyScenario.perturb = 0.4;
  setup.delflyScenario.delay = 3;
  StabilityPopulation population = seeds(setup, 120);
  FloatLaw pd = FloatLaw::fromLawImpl(
      shiftlaw::exactLaw("delfly_pd.law", kDelFlyFlightPd, shiftlaw::CompileOptions{}), false);
  PopulationStability s = populationStability(EnvId::DelFly, population, pd);
  ASSERT_EQ(s.vehicles, 120);
  int judged = 0, unstable = 0;
  for (size_t k = 0; k < population.seeds.size(); ++k) {
    double r = s.radii[k];
    if (std::abs(r - 1) < 5e-4) continue; // too slow to tell apart in 40 s
    DelFly vehicle;
    vehicle.task = setup.delflyTask;
    vehicle.scenario = setup.delflyScenario;
    vehicle.reset(population.seeds[k]);
    double spread = twinSpread(vehicle, pd, 8000);
    EXPECT_EQ(spread > 1, r > 1) << "seed " << population.seeds[k] << ": radius " << r
                                 << ", the twins " << spread << " x further apart";
    ++judged;
    unstable += r > 1;
  }
  // Both verdicts occur, and the counts agree.
  EXPECT_GT(unstable, 0);
  EXPECT_LT(unstable, judged);
  EXPECT_GE(s.unstable, unstable);
  EXPECT_GT(judged, 100);
  int above = 0;
  for (double r : s.radii)
    above += r >= 1 - 1e-7;
  EXPECT_EQ(s.unstable, above);
  EXPECT_DOUBLE_EQ(s.worstRadius, *std::max_element(s.radii.begin(), s.radii.end()));
}

// The model keeps each vehicle's A and B and fills in a law's gain: the same radii as
// linearising each vehicle whole, on any number of threads.
TEST(PopulationStability, TheModelLinearisesEachVehicleOnceAndAgreesWithTheWholeLoop) {
  PlantSetup setup;
  setup.delflyScenario.perturb = 0.3;
  setup.delflyScenario.delay = 2;
  StabilityPopulation population = seeds(setup, 40);
  FloatLaw pd = FloatLaw::fromLawImpl(
      shiftlaw::exactLaw("delfly_pd.law", kDelFlyFlightPd, shiftlaw::CompileOptions{}), false);
  PopulationModel model(EnvId::DelFly, population);
  ASSERT_EQ(model.vehicles(), 40u);
  PopulationStability one = model.judge(pd, 1), three = model.judge(pd, 3);
  EXPECT_EQ(one.radii, three.radii);
  EXPECT_EQ(one.softUnstable, three.softUnstable);
  for (size_t k = 0; k < population.seeds.size(); ++k) {
    DelFly vehicle;
    vehicle.scenario = setup.delflyScenario;
    vehicle.reset(population.seeds[k]);
    LinearLoop whole = linearize(vehicle, *vehicle.operatingPoint(), pd);
    EXPECT_EQ(one.radii[k], spectralRadius(closedLoopMatrix(whole, whole.delay)))
        << "seed " << population.seeds[k];
  }
}

} // namespace
