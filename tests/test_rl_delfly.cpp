// Teaching the DelFly (docs/training.md, "The DelFly"): the shaped learning signal, residual
// learning over a fixed law (trainer/rl/prior.h) in the environment, the policy file and the
// controller, and a short run that has to learn.
#include "pipeline/prior_law.h"
#include "sim/baselines.h"
#include "sim/episode.h"
#include "support/diagnostics.h"
#include "trainer/rl/config.h"
#include "trainer/rl/env.h"
#include "trainer/rl/evaluate.h"
#include "trainer/rl/policy.h"
#include "trainer/rl/presets.h"
#include "trainer/rl/prior.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

using namespace shiftlaw;
using namespace shiftlaw::rl;

namespace {

constexpr double kPi = 3.14159265358979323846, kDeg = kPi / 180;

/// The flight PD of reference/delfly.md written out here, independently of any law file:
/// Gamma = -(29.25 e_theta + 3.75 q) deg within +-18 deg, delta_f = 4 e_z + 3 w within [-8, 5].
void referencePd(const float* obs, double* action) {
  double e = std::clamp(static_cast<double>(obs[0]), -1.6, 1.6),
         q = std::clamp(static_cast<double>(obs[1]), -12.0, 12.0),
         w = std::clamp(static_cast<double>(obs[3]), -3.0, 3.0),
         ez = std::clamp(static_cast<double>(obs[4]), -1.5, 1.5);
  action[0] = std::clamp(-(29.25 * e + 3.75 * q) * kDeg, -18 * kDeg, 18 * kDeg);
  action[1] = std::clamp(4 * ez + 3 * w, -8.0, 5.0);
}

TEST(DelFlyBaseline, BuiltInPdIsTheExampleLaw) {
  EXPECT_EQ(std::string(sim::kDelFlyFlightPd),
            readFile(std::string(SHIFTLAW_SOURCE_DIR) + "/examples/delfly_pd.law"));
}

TEST(Prior, AddsTheScaledResidualToTheLaw) {
  Prior p = pipeline::priorFromLaw("pd.law", sim::kDelFlyFlightPd, sim::EnvId::DelFly, 1.0);
  ASSERT_EQ(p.residualScale().size(), 2u);
  EXPECT_DOUBLE_EQ(p.residualScale()[0], 18 * kDeg);
  EXPECT_DOUBLE_EQ(p.residualScale()[1], 5);
  for (float e : {-0.9f, -0.1f, 0.0f, 0.03f, 0.5f})
    for (float u : {-1.0f, 0.0f, 0.25f, 2.0f}) {
      float obs[5] = {e, -2 * e, 0.1f, 0.3f * e, -0.2f};
      float residual[2] = {u, -u};
      double got[2], want[2];
      p.plantAction(obs, residual, got);
      referencePd(obs, want);
      double clipped = std::clamp(static_cast<double>(u), -1.0, 1.0);
      // The law file writes pi to 15 digits and its +-18 deg bound to 7.
      EXPECT_NEAR(got[0], want[0] + clipped * 18 * kDeg, 1e-7);
      EXPECT_NEAR(got[1], want[1] - clipped * 5, 1e-12);
    }
}

TEST(Prior, RejectsALawThatDoesNotFitThePlant) {
  const char* oneOutput = "input a in [-1, 1]\noutput y in [-1, 1]\ny = a\n";
  EXPECT_THROW(pipeline::priorFromLaw("one.law", oneOutput, sim::EnvId::DelFly), UserError);
  EXPECT_THROW(pipeline::priorFromLaw("pd.law", sim::kDelFlyFlightPd, sim::EnvId::Pendulum),
               UserError);
  EXPECT_THROW(pipeline::priorFromLaw("bad.law", "output y in [0, 1\n", sim::EnvId::DelFly),
               UserError);
  EXPECT_THROW(pipeline::priorFromLaw("pd.law", sim::kDelFlyFlightPd, sim::EnvId::DelFly, 0),
               UserError);
  EXPECT_EQ(
      pipeline::priorFromLaw("pd.law", sim::kDelFlyFlightPd, sim::EnvId::DelFly).residualScale()[1],
      Prior::kDefaultResidualFraction * 5);
}

// The environment steps the plant with law(obs) + residual: the same bits as stepping the
// plant by hand.
TEST(Prior, EnvironmentAppliesTheLawPlusTheResidual) {
  EnvOptions o;
  o.prior = pipeline::priorFromLaw("pd.law", sim::kDelFlyFlightPd, sim::EnvId::DelFly);
  std::unique_ptr<Env> env = makeEnv(sim::EnvId::DelFly, o);
  sim::DelFly plant;
  float obs[5], mine[5];
  env->reset(42, obs);
  plant.reset(42);
  for (int k = 0; k < 200; ++k) {
    plant.observe(mine);
    for (int i = 0; i < 5; ++i)
      ASSERT_EQ(obs[i], mine[i]) << "step " << k;
    float u[2] = {0.3f * std::sin(0.05f * static_cast<float>(k)), -0.2f};
    double action[2];
    o.prior.plantAction(mine, u, action);
    sim::StepResult want = plant.step(action);
    EnvStep got = env->step(u, obs);
    ASSERT_EQ(got.trueReward, want.reward);
    if (want.terminated || want.truncated) break;
  }
}

TEST(DelFlyShaping, RewardIsOneAtHoverAndFallsWithTheErrors) {
  sim::DelFly d;
  d.resetHover(0, 0);
  EXPECT_EQ(d.shapedReward({}), 1.0);
  d.resetHover(0.2, 0); // 0.2 rad of pitch error is one unit of cost
  EXPECT_NEAR(d.shapedReward({}), std::exp(-1.0), 1e-12);
  d.resetHover(0, 0);
  d.s[sim::DelFly::Z] = 0.3; // so is 0.3 m of altitude error
  EXPECT_NEAR(d.shapedReward({}), std::exp(-1.0), 1e-12);
  d.gammaCmd = d.params.maxDihedral; // a full dihedral costs a tenth of a unit
  EXPECT_NEAR(d.shapedReward({}), std::exp(-1.1), 1e-12);

  // In the environment: the learner sees the shaped reward, 0 when the vehicle falls; the plant's
  // own reward stays beside it.
  EnvOptions o;
  o.shapeReward = true;
  o.plant.delflyTask = sim::DelFly::Task::C;
  std::unique_ptr<Env> env = makeEnv(sim::EnvId::DelFly, o);
  float obs[5];
  env->reset(82, obs); // theta0 79.6 deg, q0 7.1 rad/s: no controller saves it
  bool fell = false;
  for (int k = 0; k < 1000 && !fell; ++k) {
    float u[2] = {0, 0};
    EnvStep s = env->step(u, obs);
    if (s.terminated) {
      fell = true;
      EXPECT_EQ(s.reward, 0);
      EXPECT_LT(s.trueReward, -100);
    } else {
      EXPECT_GT(s.reward, 0);
      EXPECT_LE(s.reward, 1);
      EXPECT_LT(s.trueReward, 0);
    }
  }
  EXPECT_TRUE(fell);
}

// A residual policy saved and loaded acts the same, carries its law (version 2), and a file whose
// residual scale was edited is refused.
TEST(Prior, PolicyFileRoundTrip) {
  namespace fs = std::filesystem;
  EnvOptions o;
  o.prior = pipeline::priorFromLaw("pd.law", sim::kDelFlyFlightPd, sim::EnvId::DelFly);
  RunConfig r;
  r.algo = "sac";
  r.sac.net = {16, 16};
  r.sac.learningStarts = 50;
  r.steps = 300;
  TrainResult t = train(sim::EnvId::DelFly, o, r);
  ASSERT_FALSE(t.policy.prior.empty());
  fs::path dir = fs::temp_directory_path() / ("shiftlaw-prior-" + std::to_string(::getpid()));
  t.policy.save(dir.string());
  std::string text = readFile(dir / "policy.json");
  nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_EQ(j["version"], 2);
  EXPECT_EQ(j["prior"]["law"], sim::kDelFlyFlightPd);
  Policy p = Policy::load(dir.string());
  sim::DelFly plant;
  plant.task = sim::DelFly::Task::C;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    plant.reset(seed);
    float obs[5];
    plant.observe(obs);
    double a[2], b[2];
    p.plantAction(obs, a);
    t.policy.plantAction(obs, b);
    EXPECT_EQ(a[0], b[0]);
    EXPECT_EQ(a[1], b[1]);
  }
  j["prior"]["residual_scale"][0] = 1.0; // more than the 18 deg half range
  std::ofstream(dir / "policy.json") << j.dump();
  EXPECT_THROW(Policy::load(dir.string()), UserError);
  fs::remove_all(dir);
}

// A short run has to learn: SAC at the zoo preset on task B, 15,000 steps with the shaped
// signal, against the same seed's untrained network (100 steps, all before learning starts),
// on 50 evaluation episodes scored by the plant's own return. Untrained it falls on nearly every
// start (about -100); 15,000 steps save a third of them or more.
TEST(DelFlyTraining, AShortRunImprovesItsReturn) {
  EnvOptions o;
  o.shapeReward = true;
  RunConfig r = presetGrid("zoo", sim::EnvId::DelFly, "sac").front();
  r.threadsPerRun = 2;
  std::vector<uint64_t> seeds;
  for (uint64_t s = 0; s < 50; ++s)
    seeds.push_back(s);
  auto score = [&](long steps) {
    r.steps = steps;
    TrainResult t = train(sim::EnvId::DelFly, o, r);
    EXPECT_FALSE(t.diverged) << t.divergence;
    std::vector<sim::EpisodeRecord> e = evaluatePolicy(t.policy, seeds, o, 2);
    int falls = 0;
    for (const auto& ep : e)
      falls += ep.terminated;
    return std::pair{sim::summarize(e).mean, falls};
  };
  auto [before, fallsBefore] = score(100);
  auto [after, fallsAfter] = score(15000);
  EXPECT_LT(before, -90);
  EXPECT_GT(after, before + 15);
  EXPECT_LT(fallsAfter, fallsBefore - 7);
}

} // namespace
