// Progress that tells the truth: the rate estimator ignores a fast start it has moved past,
// gives no ETA before it can measure one, and the trainer's progress counters never pass the
// total they announce (PPO rounds its steps up to whole rollouts and says so).
#include "support/progress.h"
#include "trainer/rl/config.h"
#include "trainer/rl/presets.h"

#include <gtest/gtest.h>

namespace {

using shiftlaw::RateEstimator;

TEST(Progress, NoRateBeforeThereIsAWindow) {
  RateEstimator r(10, 0.5);
  EXPECT_FALSE(r.rate());
  r.add(0, 0);
  EXPECT_FALSE(r.rate());
  r.add(0.1, 1000); // 0.1 s is too short a span to trust
  EXPECT_FALSE(r.rate());
  EXPECT_FALSE(r.eta(2000));
  r.add(1.0, 1100);
  ASSERT_TRUE(r.rate());
  EXPECT_DOUBLE_EQ(*r.rate(), 1100.0);
}

TEST(Progress, AFastWarmUpDoesNotFoolTheEta) {
  // 10,000 warm-up steps in 0.1 s, then 100 steps/s for 20,000 more: the truth at t = 30 s is
  // 100 s left. A whole-run average (the old estimate) would say about 3 s.
  RateEstimator r(10, 0.5);
  r.add(0, 0);
  r.add(0.1, 10000);
  for (double t = 1; t <= 30; t += 1)
    r.add(t, 10000 + 100 * (t - 0.1));
  ASSERT_TRUE(r.eta(30000));
  double truth = (30000 - (10000 + 100 * 29.9)) / 100;
  EXPECT_NEAR(*r.eta(30000), truth, truth * 0.02);
  EXPECT_NEAR(*r.rate(), 100, 1);
}

TEST(Progress, TheRateFollowsAChangeOfSpeed) {
  RateEstimator r(5, 0.5);
  double done = 0;
  for (int t = 0; t <= 20; ++t)
    r.add(t, done += (t < 10 ? 1000 : 10));
  EXPECT_NEAR(*r.rate(), 10, 0.5) << "the window should have left the fast phase";
}

TEST(Progress, DurationsReadLikeAPersonWritesThem) {
  EXPECT_EQ(shiftlaw::formatDuration(12.4), "12 s");
  EXPECT_EQ(shiftlaw::formatDuration(200), "3 min 20 s");
  EXPECT_EQ(shiftlaw::formatDuration(3900), "1 h 05 min");
  EXPECT_EQ(shiftlaw::formatDuration(-1), "-");
}

/// Every progress report of a short real run of `algo`.
std::vector<shiftlaw::rl::Progress> reports(const std::string& algo, long steps) {
  using namespace shiftlaw::rl;
  RunConfig run = presetGrid("fast", shiftlaw::sim::EnvId::Pendulum, algo).front();
  run.steps = steps;
  run.seed = 3;
  std::vector<Progress> seen;
  TrainResult r =
      train(shiftlaw::sim::EnvId::Pendulum, {}, run, [&](const Progress& p) { seen.push_back(p); });
  EXPECT_EQ(r.steps, plannedSteps(run)) << algo << ": the announced total is what ran";
  return seen;
}

TEST(Progress, CountersNeverPassTheirTotal) {
  for (const char* algo : {"ppo", "sac", "td3"}) {
    long steps = std::string(algo) == "ppo" ? 5000 : 1500;
    std::vector<shiftlaw::rl::Progress> seen = reports(algo, steps);
    ASSERT_FALSE(seen.empty()) << algo;
    long last = 0;
    for (const auto& p : seen) {
      EXPECT_LE(p.step, p.total) << algo;
      EXPECT_GE(p.step, last) << algo << ": steps go forward";
      EXPECT_GE(p.total, steps) << algo;
      EXPECT_GE(p.warmup, 0) << algo;
      last = p.step;
    }
    EXPECT_EQ(seen.back().step, seen.back().total) << algo << ": the last report is the end";
  }
}

TEST(Progress, PpoAnnouncesItsRoundedTotal) {
  shiftlaw::rl::RunConfig run;
  run.algo = "ppo";
  run.ppo.nSteps = 2048;
  run.ppo.nEnvs = 1;
  run.steps = 100000;
  EXPECT_EQ(shiftlaw::rl::plannedSteps(run), 100352); // 49 rollouts of 2048 (48.8 rounded up)
  run.steps = 100352;
  EXPECT_EQ(shiftlaw::rl::plannedSteps(run), 100352);
  run.ppo.nEnvs = 4; // rollouts of 8192
  EXPECT_EQ(shiftlaw::rl::plannedSteps(run), 106496);
  run.algo = "sac";
  run.steps = 100000;
  EXPECT_EQ(shiftlaw::rl::plannedSteps(run), 100000);
}

} // namespace
