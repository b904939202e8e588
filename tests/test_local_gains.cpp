// The fit moved to a target's behaviour at the operating point (trainer/sindy/local_gains.h),
// on Pendulum-v1 upright, where the chain rule is done by hand: the observation is
// (cos th, sin th, thdot) = (1, 0, 0), so d/dth reaches sin_th-linear terms times cos_th^k
// (each contributing its coefficient) and d/dthdot the thdot-linear ones; cos_th^k alone has
// value 1 there and no derivative.
#include "sim/analysis/loop_analysis.h"
#include "trainer/sindy/local_gains.h"

#include <gtest/gtest.h>

#include <map>

using namespace shiftlaw;
using namespace shiftlaw::sindy;
using Eigen::MatrixXd;

namespace {

struct Fixture {
  Library library = Library::parse({"cos_th", "sin_th", "thdot"}, "poly:2");
  std::map<std::string, long> column;
  Fixture() {
    std::vector<std::string> names = library.names();
    for (size_t i = 0; i < names.size(); ++i)
      column[names[i]] = static_cast<long>(i);
  }
  MatrixXd law(const std::map<std::string, double>& terms) const {
    MatrixXd c = MatrixXd::Zero(1, static_cast<long>(column.size()));
    for (const auto& [name, v] : terms)
      c(0, column.at(name)) = v;
    return c;
  }
  LocalTarget target(double output, double kTh, double kThdot) const {
    std::optional<sim::ObservationMap> map = sim::observationMapAt(sim::EnvId::Pendulum, {});
    EXPECT_TRUE(map.has_value());
    MatrixXd gain(1, 2);
    gain << kTh, kThdot;
    return {*map, {output}, gain};
  }
};

TEST(LocalGains, TheBehaviourAtUprightIsTheHandChainRule) {
  Fixture f;
  MatrixXd c = f.law({{"1", 0.5},
                      {"cos_th", -0.25},
                      {"sin_th", -3},
                      {"cos_th sin_th", -7},
                      {"thdot", -2},
                      {"cos_th thdot", 0.5},
                      {"sin_th^2", 9},
                      {"thdot^2", 4}});
  std::optional<sim::ObservationMap> map = sim::observationMapAt(sim::EnvId::Pendulum, {});
  ASSERT_TRUE(map.has_value());
  EXPECT_EQ(map->states, (std::vector<std::string>{"th", "thdot"}));
  MatrixXd b = localBehaviour(f.library, c, *map);
  EXPECT_NEAR(b(0, 0), 0.5 - 0.25, 1e-9); // 1 and cos_th; the squares vanish at 0
  EXPECT_NEAR(b(0, 1), -3 - 7, 1e-9);     // sin_th (cos = 1) and cos_th sin_th
  EXPECT_NEAR(b(0, 2), -2 + 0.5, 1e-9);   // thdot and cos_th thdot
}

TEST(LocalGains, TheMatchReachesTheTargetOnTheLawsOwnTerms) {
  Fixture f;
  MatrixXd c = f.law(
      {{"cos_th", 0.1}, {"sin_th", -3}, {"cos_th sin_th", -1}, {"thdot", -0.5}, {"sin_th^2", 9}});
  LocalTarget t = f.target(0, -34, -4.8);
  MatrixXd m = matchLocalBehaviour(f.library, c, t, {});
  MatrixXd b = localBehaviour(f.library, m, t.map);
  EXPECT_NEAR(b(0, 0), 0, 1e-9);
  EXPECT_NEAR(b(0, 1), -34, 1e-9);
  EXPECT_NEAR(b(0, 2), -4.8, 1e-9);
  for (long k = 0; k < c.cols(); ++k)
    if (c(0, k) == 0) EXPECT_EQ(m(0, k), 0) << f.library.names()[static_cast<size_t>(k)];
  // Unscaled, the least change spreads the gain's change evenly over the two sin_th-linear
  // terms (-34 - (-4) = -30: -15 each), leaves the square alone, and the value moves cos_th.
  EXPECT_NEAR(m(0, f.column.at("sin_th")), -3 - 15, 1e-9);
  EXPECT_NEAR(m(0, f.column.at("cos_th sin_th")), -1 - 15, 1e-9);
  EXPECT_NEAR(m(0, f.column.at("thdot")), -4.8, 1e-9);
  EXPECT_NEAR(m(0, f.column.at("sin_th^2")), 9, 1e-12);
  EXPECT_NEAR(m(0, f.column.at("cos_th")), 0, 1e-9);
}

TEST(LocalGains, WithoutARateTermTheRateGainIsOutOfReach) {
  Fixture f;
  MatrixXd c = f.law({{"sin_th", -3}});
  LocalTarget t = f.target(0, -34, -4.8);
  MatrixXd b = localBehaviour(f.library, matchLocalBehaviour(f.library, c, t, {}), t.map);
  EXPECT_NEAR(b(0, 1), -34, 1e-9); // what its terms can reach, exactly
  EXPECT_NEAR(b(0, 2), 0, 1e-12);  // and no term to carry the rest: it adds none
}

} // namespace
