// The DelFly's scenarios (sim/plants/delfly.h, docs/simulation.md): task C's starts, perturbed
// vehicles, observation noise and command delay, each as documented, drawn the same way for
// every controller.
#include "sim/episode.h"
#include "sim/plant_setup.h"
#include "support/diagnostics.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

using namespace shiftlaw::sim;

namespace {

constexpr double kPi = 3.14159265358979323846, kDeg = kPi / 180;

DelFly plantWith(DelFly::Task task, DelFlyScenario scenario) {
  DelFly d;
  d.task = task;
  d.scenario = scenario;
  return d;
}

/// What a run of `steps` control steps saw: each observation and each episode parameter.
struct Trace {
  std::vector<float> obs;
  std::vector<double> noise;
  DelFlyParams params;
  DelFly::State start;
};

/// Drives `d` from `seed` with a constant command (a stand-in for "some controller").
Trace trace(DelFly d, uint64_t seed, double gamma, double df, int steps) {
  Trace t;
  d.reset(seed);
  t.params = d.params;
  t.start = d.s;
  for (int k = 0; k < steps; ++k) {
    float obs[DelFly::kObs];
    d.observe(obs);
    t.obs.insert(t.obs.end(), obs, obs + DelFly::kObs);
    for (double n : d.observationNoise())
      t.noise.push_back(n);
    double action[2] = {gamma, df};
    if (d.step(action).terminated) break;
  }
  return t;
}

bool sameParams(const DelFlyParams& a, const DelFlyParams& b) {
  return a.m == b.m && a.I == b.I && a.c1 == b.c1 && a.c2 == b.c2 && a.bxNominal == b.bxNominal &&
         a.bzNominal == b.bzNominal && a.lz == b.lz && a.lw == b.lw &&
         a.servoOmega == b.servoOmega && a.servoZeta == b.servoZeta && a.motorRate == b.motorRate &&
         a.speedCorrection == b.speedCorrection;
}

TEST(DelFlyScenario, TaskCStartsSpanTheDocumentedBox) {
  double maxTheta = 0, maxQ = 0, maxU = 0, maxW = 0;
  for (uint64_t seed = 0; seed < 2000; ++seed) {
    DelFly d = plantWith(DelFly::Task::C, {});
    d.reset(seed);
    maxTheta = std::max(maxTheta, std::fabs(d.s[DelFly::Theta]));
    maxQ = std::max(maxQ, std::fabs(d.s[DelFly::Q]));
    maxU = std::max(maxU, std::fabs(d.s[DelFly::U]));
    maxW = std::max(maxW, std::fabs(d.s[DelFly::W]));
    EXPECT_EQ(d.thetaRef, 0);
    EXPECT_EQ(d.maxSteps, 1000); // 5 s at 200 Hz
  }
  // Uniform draws over 2000 seeds come within 0.5 % of each bound, and never pass it.
  EXPECT_LE(maxTheta, 80 * kDeg);
  EXPECT_GT(maxTheta, 79.6 * kDeg);
  EXPECT_LE(maxQ, 10);
  EXPECT_GT(maxQ, 9.95);
  EXPECT_LE(maxU, 1.5);
  EXPECT_GT(maxU, 1.49);
  EXPECT_LE(maxW, 1.5);
  EXPECT_GT(maxW, 1.49);
}

TEST(DelFlyScenario, TaskCIsTaskBScaledUp) {
  // The same draws in the same order: a C start is the B start of that seed, scaled by the
  // ratio of the boxes (80/30 deg, 10/3 rad/s, 1.5/0.5 m/s), up to rounding.
  for (uint64_t seed : {0u, 7u, 123u}) {
    DelFly b = plantWith(DelFly::Task::B, {}), c = plantWith(DelFly::Task::C, {});
    b.reset(seed);
    c.reset(seed);
    EXPECT_NEAR(c.s[DelFly::Theta], b.s[DelFly::Theta] * 80 / 30, 1e-12);
    EXPECT_NEAR(c.s[DelFly::Q], b.s[DelFly::Q] * 10 / 3, 1e-12);
    EXPECT_NEAR(c.s[DelFly::U], b.s[DelFly::U] * 3, 1e-12);
    EXPECT_NEAR(c.s[DelFly::W], b.s[DelFly::W] * 3, 1e-12);
  }
}

TEST(DelFlyScenario, DrawsAreTheSameForEveryController) {
  DelFlyScenario all{0.3, 1.0, 1};
  for (uint64_t seed : {0u, 5u, 999u}) {
    // Two different "controllers": the parameters and the noise do not depend on the actions.
    Trace a = trace(plantWith(DelFly::Task::B, all), seed, 0.05, 1.0, 300);
    Trace b = trace(plantWith(DelFly::Task::B, all), seed, -0.05, -1.0, 300);
    EXPECT_TRUE(sameParams(a.params, b.params));
    EXPECT_EQ(a.start, b.start);
    size_t n = std::min(a.noise.size(), b.noise.size());
    ASSERT_GT(n, 50u);
    for (size_t i = 0; i < n; ++i)
      ASSERT_EQ(a.noise[i], b.noise[i]) << "seed " << seed << " draw " << i;
    // And a rerun is the same bits.
    Trace again = trace(plantWith(DelFly::Task::B, all), seed, 0.05, 1.0, 300);
    EXPECT_EQ(a.obs, again.obs);
    // The start does not move with the scenario (but the motor starts at the vehicle's own
    // hover frequency).
    Trace plain = trace(plantWith(DelFly::Task::B, {}), seed, 0.05, 1.0, 1);
    for (int i : {DelFly::U, DelFly::W, DelFly::Theta, DelFly::Q})
      EXPECT_EQ(a.start[static_cast<size_t>(i)], plain.start[static_cast<size_t>(i)]);
    EXPECT_EQ(a.start[DelFly::Freq], a.params.hoverFrequency());
    EXPECT_TRUE(sameParams(plain.params, DelFlyParams{}));
  }
}

TEST(DelFlyScenario, PerturbedVehiclesStayInTheirBoxAndHover) {
  const double P = 0.3;
  int redrawn = 0;
  std::vector<double> masses;
  for (uint64_t seed = 0; seed < 1000; ++seed) {
    DelFly d = plantWith(DelFly::Task::B, {P, 0, 0});
    d.reset(seed);
    const DelFlyParams &p = d.params, n{};
    redrawn += d.perturbDraws > 1;
    masses.push_back(p.m);
    for (auto [v, nominal] : {std::pair{p.m, n.m},
                              {p.I, n.I},
                              {p.c1, n.c1},
                              {p.c2, n.c2},
                              {p.bxNominal, n.bxNominal},
                              {p.bzNominal, n.bzNominal},
                              {p.lz, n.lz},
                              {p.lw, n.lw},
                              {p.servoOmega, n.servoOmega},
                              {p.servoZeta, n.servoZeta},
                              {p.motorRate, n.motorRate},
                              {p.speedCorrection, n.speedCorrection}}) {
      EXPECT_GE(v / nominal, 1 - P - 1e-12);
      EXPECT_LE(v / nominal, 1 + P + 1e-12);
    }
    // The redraw rule, and the damping keeps the frequency it was identified at.
    EXPECT_LE(p.hoverFrequency(), 0.9 * p.maxFrequency);
    EXPECT_EQ(p.dampingFrequency, n.hoverFrequency());
    // Hover at the vehicle's own hover frequency is an equilibrium.
    DelFly h = d;
    h.resetHover(0, 0);
    h.s[DelFly::Freq] = h.fCmd = p.hoverFrequency();
    for (double v : h.derivative(h.s))
      EXPECT_NEAR(v, 0, 1e-9);
  }
  // At P = 0.3 a heavy, weak-motored draw needs over 19.8 Hz often enough to be seen.
  EXPECT_GT(redrawn, 10);
  // The draws vary: the masses spread over most of the box.
  auto [lo, hi] = std::minmax_element(masses.begin(), masses.end());
  EXPECT_LT(*lo, 0.75 * DelFlyParams{}.m);
  EXPECT_GT(*hi, 1.2 * DelFlyParams{}.m);
}

TEST(DelFlyScenario, ObservationNoiseHasTheDocumentedDeviations) {
  for (double scale : {1.0, 2.5}) {
    std::vector<double> sum(DelFly::kObs), sumSq(DelFly::kObs);
    long n = 0;
    for (uint64_t seed = 0; seed < 40; ++seed) {
      DelFly d = plantWith(DelFly::Task::B, {0, scale, 0});
      d.reset(seed);
      for (int k = 0; k < 250; ++k) {
        // The observation is the true state plus exactly the reported noise.
        float obs[DelFly::kObs];
        d.observe(obs);
        const auto& noise = d.observationNoise();
        double truth[DelFly::kObs] = {d.s[DelFly::Theta] - d.thetaRef, d.s[DelFly::Q],
                                      d.s[DelFly::U], d.s[DelFly::W], d.s[DelFly::Z] - d.zRef};
        for (int i = 0; i < DelFly::kObs; ++i) {
          ASSERT_EQ(obs[i], static_cast<float>(truth[i] + noise[static_cast<size_t>(i)]));
          sum[static_cast<size_t>(i)] += noise[static_cast<size_t>(i)];
          sumSq[static_cast<size_t>(i)] +=
              noise[static_cast<size_t>(i)] * noise[static_cast<size_t>(i)];
        }
        ++n;
        double action[2] = {-0.5 * obs[0] - 0.06 * obs[1], 4 * obs[4] + 3 * obs[3]};
        d.step(action);
      }
    }
    // 10,000 draws per channel: the sample deviation is within 3 % (about 4 standard errors)
    // and the mean within 4 standard errors of 0.
    for (int i = 0; i < DelFly::kObs; ++i) {
      double expected = scale * DelFlyScenario::kNoiseStd[i];
      double mean = sum[static_cast<size_t>(i)] / static_cast<double>(n);
      double sd = std::sqrt(sumSq[static_cast<size_t>(i)] / static_cast<double>(n) - mean * mean);
      EXPECT_NEAR(sd / expected, 1, 0.03) << "channel " << i << " scale " << scale;
      EXPECT_NEAR(mean / expected, 0, 4 / std::sqrt(static_cast<double>(n))) << "channel " << i;
    }
  }
  // Off by default: the observation is the state.
  DelFly quiet = plantWith(DelFly::Task::B, {});
  quiet.reset(3);
  for (double v : quiet.observationNoise())
    EXPECT_EQ(v, 0);
}

TEST(DelFlyScenario, DelayAppliesEachCommandKStepsLate) {
  for (int k : {1, 2, 5}) {
    DelFly late = plantWith(DelFly::Task::B, {0, 0, k}), now = plantWith(DelFly::Task::B, {});
    late.reset(11);
    now.reset(11);
    std::vector<std::array<double, 2>> given;
    for (int n = 0; n < 200; ++n) {
      std::array<double, 2> a = {0.2 * std::sin(0.1 * n), 2 * std::cos(0.07 * n)};
      given.push_back(a);
      // The undelayed plant gets what the delayed one should apply: the hover command first.
      std::array<double, 2> shifted =
          n >= k ? given[static_cast<size_t>(n - k)] : std::array{0.0, 0.0};
      StepResult r1 = late.step(a.data()), r2 = now.step(shifted.data());
      ASSERT_EQ(late.gammaCmd, now.gammaCmd) << "k " << k << " step " << n;
      ASSERT_EQ(late.fCmd, now.fCmd);
      ASSERT_EQ(late.s, now.s);
      ASSERT_EQ(r1.reward, r2.reward);
    }
  }
}

TEST(DelFlyScenario, PlantSetupChecksAndAppliesTheFlags) {
  ScenarioRequest all;
  all.perturb = 0.3;
  all.obsNoise = true;
  all.delay = 1;
  PlantSetup s = plantSetup(EnvId::DelFly, "C", 500, all);
  EXPECT_EQ(s.delflyTask, DelFly::Task::C);
  EXPECT_EQ(s.delflyScenario.perturb, 0.3);
  EXPECT_EQ(s.delflyScenario.obsNoiseScale, 1);
  EXPECT_EQ(s.delflyScenario.delay, 1);
  DelFly d;
  configurePlant(d, s);
  EXPECT_EQ(d.scenario.delay, 1);
  EXPECT_EQ(d.substeps, 2);
  ScenarioRequest scaled;
  scaled.obsNoiseScale = 0.5; // implies --obs-noise
  EXPECT_EQ(plantSetup(EnvId::DelFly, "B", 200, scaled).delflyScenario.obsNoiseScale, 0.5);
  EXPECT_TRUE(plantSetup(EnvId::DelFly, "B", 200).delflyScenario.nominal());
  ScenarioRequest bad;
  bad.perturb = 0.6;
  EXPECT_THROW(plantSetup(EnvId::DelFly, "B", 200, bad), shiftlaw::UserError);
  bad = {};
  bad.delay = 9;
  EXPECT_THROW(plantSetup(EnvId::DelFly, "B", 200, bad), shiftlaw::UserError);
  // A scenario for a plant that has none is an error, not silently ignored.
  EXPECT_THROW(plantSetup(EnvId::Pendulum, "B", 200, all), shiftlaw::UserError);
  EXPECT_NO_THROW(plantSetup(EnvId::Pendulum, "B", 200));
}

// The search score counts a DelFly episode that stays up but never settles as a fall; it is the
// plain return everywhere else.
TEST(SearchScore, AnUnsettledDelFlyEpisodeScoresAsAFall) {
  EpisodeRecord settled, unsettled, fell;
  settled.ret = unsettled.ret = -0.05;
  settled.metrics["success"] = 1;
  unsettled.metrics["success"] = 0;
  fell.ret = -100.2;
  fell.terminated = true;
  fell.metrics["success"] = 0;
  EXPECT_EQ(searchScore(EnvId::DelFly, settled), -0.05);
  EXPECT_EQ(searchScore(EnvId::DelFly, unsettled), -100.05);
  EXPECT_EQ(searchScore(EnvId::DelFly, fell), -100.2);
  // MountainCar's "success" (reaching the goal) is not a settling test: its score is its return.
  EXPECT_EQ(searchScore(EnvId::MountainCar, unsettled), -0.05);
  EXPECT_EQ(searchScore(EnvId::Pendulum, unsettled), -0.05);
  // And from real episodes: a law that holds a 5 deg pitch offset stays up but scores as a fall.
  struct Offset {
    void act(const float* obs, double* action) {
      action[0] = -0.5105 * (obs[0] - 5 * kDeg) - 0.0654 * obs[1];
      action[1] = 4 * obs[4] + 3 * obs[3];
    }
  };
  DelFly d;
  Offset law;
  EpisodeRecord e = runEpisode(d, law, 3);
  EXPECT_FALSE(e.terminated);
  EXPECT_EQ(e.metrics["success"], 0);
  EXPECT_EQ(searchScore(EnvId::DelFly, e), e.ret - 100);
}

// The success rate is the share of episodes whose "success" metric is set, and absent (NaN) for
// episodes that have none.
TEST(SearchScore, TheSummaryCountsSuccessfulEpisodes) {
  std::vector<EpisodeRecord> episodes(4);
  for (size_t i = 0; i < episodes.size(); ++i)
    episodes[i].metrics["success"] = i == 1 ? 0 : 1;
  EXPECT_DOUBLE_EQ(summarize(episodes).successRate, 0.75);
  std::vector<EpisodeRecord> plain(3);
  EXPECT_TRUE(std::isnan(summarize(plain).successRate));
}

// Settling is a figure of the episodes that settle (issue 32): a fallen episode's last time
// outside the band is the time it fell, so it has none, and the summary counts the settled.
TEST(SearchScore, OnlySettledEpisodesHaveASettlingTime) {
  struct Pd {
    void act(const float* obs, double* action) {
      action[0] = -0.5105 * obs[0] - 0.0654 * obs[1];
      action[1] = 4 * obs[4] + 3 * obs[3];
    }
  };
  struct Zero {
    void act(const float*, double* action) { action[0] = action[1] = 0; }
  };
  DelFly d;
  d.task = DelFly::Task::C;
  Pd pd;
  Zero zero;
  std::vector<EpisodeRecord> episodes;
  for (uint64_t seed = 0; seed < 4; ++seed)
    episodes.push_back(runEpisode(d, pd, seed));
  EpisodeRecord fell = runEpisode(d, zero, 7);
  ASSERT_TRUE(fell.terminated);
  EXPECT_EQ(fell.metrics.count("settling_time"), 0u);
  std::vector<double> times;
  for (const auto& e : episodes) {
    ASSERT_EQ(e.metrics.at("success"), 1) << "the PD settles task C from these seeds";
    times.push_back(e.metrics.at("settling_time"));
  }
  std::sort(times.begin(), times.end());
  episodes.push_back(fell);
  auto j = nlohmann::json::parse(summaryJson("delfly", "law", episodes));
  EXPECT_EQ(j["settled_episodes"], 4);
  EXPECT_DOUBLE_EQ(j["settling_time_median"].get<double>(), (times[1] + times[2]) / 2);
  auto none = nlohmann::json::parse(summaryJson("delfly", "law", {fell}));
  EXPECT_EQ(none["settled_episodes"], 0);
  EXPECT_TRUE(none["settling_time_median"].is_null());
}

// A score over several set-ups weighs each alike: the mean of the single set-ups' scores, each
// on the same seeds (so a margin scenario counts as much as the learning one).
TEST(SearchScore, SeveralSetUpsAverageTheirScores) {
  struct Pd {
    void act(const float* obs, double* action) {
      action[0] = -0.5105 * obs[0] - 0.0654 * obs[1];
      action[1] = 4 * obs[4] + 3 * obs[3];
    }
  };
  auto make = [] { return std::make_unique<Pd>(); };
  std::vector<uint64_t> seeds;
  for (uint64_t s = 0; s < 40; ++s)
    seeds.push_back(s);
  PlantSetup b, c;
  c.delflyTask = DelFly::Task::C;
  c.delflyScenario = {0.3, 1.0, 2};
  double onB = meanScore(EnvId::DelFly, b, make, seeds, 2);
  double onC = meanScore(EnvId::DelFly, c, make, seeds, 2);
  EXPECT_LT(onC, onB - 1); // C loses episodes that B does not: the two differ
  EXPECT_DOUBLE_EQ(meanScore(EnvId::DelFly, std::vector<PlantSetup>{b, c}, make, seeds, 2),
                   (onB + onC) / 2);
  EXPECT_DOUBLE_EQ(meanScore(EnvId::DelFly, std::vector<PlantSetup>{c}, make, seeds, 1), onC);
}

} // namespace
