// The trainer's pieces on their own: every network and loss gradient against central finite
// differences, Adam against its formula, the normaliser against a two-pass computation, the
// replay buffer, orthogonal initialisation, bit-identical replays of a seed, and the policy
// file's round trip.
#include "trainer/rl/adam.h"
#include "trainer/rl/config.h"
#include "trainer/rl/evaluate.h"
#include "trainer/rl/mlp.h"
#include "trainer/rl/normalizer.h"
#include "trainer/rl/ppo_head.h"
#include "trainer/rl/presets.h"
#include "trainer/rl/replay_buffer.h"
#include "trainer/rl/squashed_gaussian.h"

#include <gtest/gtest.h>

#include "support/diagnostics.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <set>

using namespace shiftlaw;
using namespace shiftlaw::rl;

namespace {

Matrix randomMatrix(long rows, long cols, Rng& rng, double scale = 1) {
  Matrix m(rows, cols);
  for (long j = 0; j < cols; ++j)
    for (long i = 0; i < rows; ++i)
      m(i, j) = static_cast<float>(scale * rng.normal());
  return m;
}

/// Central differences of a scalar function of `x` (in double, from float storage), compared
/// with `analytic` entry by entry.
void expectGradient(const std::function<double()>& f, float* x, long n, const float* analytic,
                    double h, double tol, const std::string& what) {
  for (long i = 0; i < n; ++i) {
    float keep = x[i];
    x[i] = keep + static_cast<float>(h);
    double up = f();
    x[i] = keep - static_cast<float>(h);
    double down = f();
    x[i] = keep;
    double fd = (up - down) / (2 * h);
    EXPECT_NEAR(analytic[i], fd, tol * (1 + std::abs(fd))) << what << " entry " << i;
  }
}

class MlpGradient : public ::testing::TestWithParam<Activation> {};

// A weighted sum of the outputs: dLoss/dout = the weights.
TEST_P(MlpGradient, ParametersAndInputsMatchFiniteDifferences) {
  Rng rng(7);
  Mlp net({3, {5, 4}, 2, GetParam()});
  net.initPyTorch(rng);
  Matrix x = randomMatrix(3, 6, rng), w = randomMatrix(2, 6, rng);
  auto loss = [&] { return static_cast<double>((net.predict(x).array() * w.array()).sum()); };
  net.zeroGrad();
  net.forward(x);
  Matrix dx = net.backward(w);
  Vector analytic = net.grads;
  // A small step keeps ReLU's kinks out of the difference quotient.
  expectGradient(loss, net.params.data(), net.params.size(), analytic.data(), 1e-3, 2e-2,
                 "dparams");
  expectGradient(loss, x.data(), x.size(), dx.data(), 1e-3, 2e-2, "dinput");

  // The partial passes give the same numbers as the full one, and only theirs.
  net.zeroGrad();
  net.forward(x);
  net.backwardParams(w);
  EXPECT_TRUE(net.grads == analytic);
  net.zeroGrad();
  EXPECT_TRUE(net.inputGradient(w) == dx);
  EXPECT_EQ(net.grads.squaredNorm(), 0.0f);
}

INSTANTIATE_TEST_SUITE_P(Activations, MlpGradient,
                         ::testing::Values(Activation::Tanh, Activation::ReLU,
                                           Activation::Identity));

// SAC's actor loss, alpha log p(a) - c . a, through the squashed Gaussian with fixed noise.
TEST(SquashedGaussian, ActorLossGradientMatchesFiniteDifferences) {
  Rng rng(3);
  const int nAct = 2;
  Matrix out = randomMatrix(2 * nAct, 5, rng, 0.7), eps = randomMatrix(nAct, 5, rng);
  Matrix c = randomMatrix(nAct, 5, rng);
  const float alpha = 0.3f;
  auto loss = [&] {
    SquashedSample s = squashedFromNoise(out, nAct, eps);
    return static_cast<double>(alpha * s.logp.sum() - (c.array() * s.a.array()).sum());
  };
  SquashedSample s = squashedFromNoise(out, nAct, eps);
  Matrix d = squashedBackward(s, -c, Vector::Constant(5, alpha));
  expectGradient(loss, out.data(), out.size(), d.data(), 1e-3, 2e-2, "d[mean; log_std]");
}

// The log-probability of a Gaussian sample is the textbook density.
TEST(SquashedGaussian, LogProbabilityIsTheChangeOfVariables) {
  Matrix out(2, 1);
  out << 0.3f, std::log(0.5f);
  Matrix eps(1, 1);
  eps << 0.8f;
  SquashedSample s = squashedFromNoise(out, 1, eps);
  double u = 0.3 + 0.5 * 0.8, a = std::tanh(u);
  double expected =
      -0.5 * 0.8 * 0.8 - std::log(0.5) - 0.5 * std::log(2 * M_PI) - std::log(1 - a * a + 1e-6);
  EXPECT_NEAR(s.a(0, 0), a, 1e-6);
  EXPECT_NEAR(s.logp(0), expected, 1e-5);
}

struct HeadCase {
  const char* name;
  bool discrete, sde;
};
class PpoHeadGradient : public ::testing::TestWithParam<HeadCase> {};

// A PPO-like loss: sum_j w_j log p(a_j) + v_j H_j, for Gaussian, gSDE and categorical heads.
TEST_P(PpoHeadGradient, LogProbAndEntropyGradientsMatchFiniteDifferences) {
  const HeadCase& hc = GetParam();
  Rng rng(11);
  ActionHead head{hc.discrete, hc.discrete ? 3 : 2, {}};
  head.sde = hc.sde;
  head.latent = 4;
  const long n = 5;
  Matrix out = randomMatrix(head.nAct, n, rng), features = randomMatrix(head.latent, n, rng, 0.8);
  Vector logStd = randomMatrix(hc.discrete ? 0
                               : hc.sde    ? head.latent * head.nAct
                                           : head.nAct,
                               1, rng, 0.3);
  Matrix actions;
  if (hc.discrete) {
    actions = Matrix(1, n);
    for (long j = 0; j < n; ++j)
      actions(0, j) = static_cast<float>(j % 3);
  } else {
    actions = out + randomMatrix(head.nAct, n, rng);
  }
  Vector w = randomMatrix(n, 1, rng), v = randomMatrix(n, 1, rng);
  auto loss = [&] {
    return static_cast<double>(w.dot(head.logProb(out, logStd, actions, &features)) +
                               v.dot(head.entropy(out, logStd, &features)));
  };
  Matrix dOut;
  Vector dLogStd;
  head.backward(out, logStd, actions, w, v, dOut, dLogStd, &features);
  expectGradient(loss, out.data(), out.size(), dOut.data(), 1e-3, 2e-2, "dout");
  if (!hc.discrete)
    expectGradient(loss, logStd.data(), logStd.size(), dLogStd.data(), 1e-3, 2e-2, "dlog_std");
}

INSTANTIATE_TEST_SUITE_P(Heads, PpoHeadGradient,
                         ::testing::Values(HeadCase{"gaussian", false, false},
                                           HeadCase{"gsde", false, true},
                                           HeadCase{"categorical", true, false}),
                         [](const auto& info) { return std::string(info.param.name); });

RunConfig smallRun(const std::string& algo, uint64_t seed);

// TD3's actor loss, -mean Q(s, tanh(actor(s))), through the critic's input gradient; and the
// critic's MSE against its targets.
TEST(Td3Losses, ActorThroughCriticAndCriticMseMatchFiniteDifferences) {
  Rng rng(13);
  const int nObs = 3, nAct = 1;
  const long n = 4;
  Mlp actor({nObs, {6}, nAct, Activation::ReLU}), critic({nObs + nAct, {7}, 1, Activation::ReLU});
  actor.initPyTorch(rng);
  critic.initPyTorch(rng);
  Matrix obs = randomMatrix(nObs, n, rng);
  auto actorLoss = [&] {
    Matrix x(nObs + nAct, n);
    x << obs, Matrix(actor.predict(obs).array().tanh());
    return -static_cast<double>(critic.predict(x).mean());
  };
  actor.zeroGrad();
  Matrix a = actor.forward(obs).array().tanh();
  Matrix x(nObs + nAct, n);
  x << obs, a;
  critic.zeroGrad();
  critic.forward(x);
  Matrix dX = critic.backward(Matrix::Constant(1, n, -1.0f / n));
  actor.backward(dX.bottomRows(nAct).array() * (1.0f - a.array().square()));
  Vector analytic = actor.grads;
  expectGradient(actorLoss, actor.params.data(), actor.params.size(), analytic.data(), 1e-3, 2e-2,
                 "dactor");

  Matrix y = randomMatrix(1, n, rng);
  auto mse = [&] { return static_cast<double>((critic.predict(x) - y).squaredNorm() / n); };
  critic.zeroGrad();
  critic.backward(2.0f * (critic.forward(x) - y) / static_cast<float>(n));
  Vector dCritic = critic.grads;
  expectGradient(mse, critic.params.data(), critic.params.size(), dCritic.data(), 1e-3, 2e-2,
                 "dcritic");
}

// An absurd learning rate makes the critics explode: the run stops and says why.
TEST(Divergence, IsDetectedAndReported) {
  RunConfig r = smallRun("td3", 0);
  r.td3.learningRate = 1e4;
  r.steps = 3000;
  TrainResult t = train(sim::EnvId::Pendulum, {}, r);
  EXPECT_TRUE(t.diverged);
  EXPECT_NE(t.divergence.find("critic loss"), std::string::npos) << t.divergence;
  EXPECT_LT(t.steps, r.steps);
}

// Adam's first two steps against the formula, computed here in double.
TEST(Adam, MatchesTheFormula) {
  Vector p(2), g(2);
  p << 1.0f, -2.0f;
  Adam adam(2, 0.1, 1e-8);
  double m[2] = {0, 0}, v[2] = {0, 0}, q[2] = {1, -2};
  for (int t = 1; t <= 2; ++t) {
    g << 0.5f * t, -0.25f;
    adam.step(p, g);
    for (int i = 0; i < 2; ++i) {
      double gi = g(i);
      m[i] = 0.9 * m[i] + 0.1 * gi;
      v[i] = 0.999 * v[i] + 0.001 * gi * gi;
      double mh = m[i] / (1 - std::pow(0.9, t)), vh = v[i] / (1 - std::pow(0.999, t));
      q[i] -= 0.1 * mh / (std::sqrt(vh) + 1e-8);
      EXPECT_NEAR(p(i), q[i], 1e-5) << "step " << t; // float storage
    }
  }
}

TEST(Adam, GradientClippingScalesToTheMaximumNorm) {
  Vector a(2), b(1);
  a << 3.0f, 0.0f;
  b << 4.0f;
  double norm = clipGradNorm({&a, &b}, 1.0);
  EXPECT_NEAR(norm, 5.0, 1e-6);
  EXPECT_NEAR(std::sqrt(a.squaredNorm() + b.squaredNorm()), 1.0, 1e-5);
  EXPECT_NEAR(a(0) / b(0), 0.75, 1e-6); // direction kept
}

// Batched updates against mean and population variance over all the data at once.
TEST(Normalizer, RunningStatisticsMatchTwoPass) {
  Rng rng(5);
  RunningMeanStd rms(3, 0.0);
  Eigen::MatrixXd all(3, 0);
  for (int batch : {1, 4, 7, 2, 16}) {
    Eigen::MatrixXd x(3, batch);
    for (long j = 0; j < batch; ++j)
      for (long i = 0; i < 3; ++i)
        x(i, j) = 10 * i + (i + 1) * rng.normal();
    rms.update(x);
    Eigen::MatrixXd grown(3, all.cols() + batch);
    grown << all, x;
    all = grown;
  }
  Eigen::VectorXd mean = all.rowwise().mean();
  Eigen::VectorXd var = (all.colwise() - mean).array().square().rowwise().mean();
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(rms.mean(i), mean(i), 1e-12 * (1 + std::abs(mean(i))));
    EXPECT_NEAR(rms.var(i), var(i), 1e-12 * (1 + var(i)));
  }
  EXPECT_EQ(rms.count, 30);
}

TEST(Normalizer, NormalisesAndClipsLikeVecNormalize) {
  Normalizer n(1, 1, NormalizerSettings{true, false, 10, 10, 1e-8, 0.99});
  n.obs.mean << 2.0;
  n.obs.var << 4.0;
  float x[1] = {5.0f};
  n.normalize(x, 1);
  EXPECT_NEAR(x[0], 1.5, 1e-6); // (5 - 2) / sqrt(4 + 1e-8)
  float far[1] = {1000.0f};
  n.normalize(far, 1);
  EXPECT_EQ(far[0], 10.0f);
}

TEST(ReplayBuffer, RingKeepsTheNewestAndSamplesStoredTransitions) {
  ReplayBuffer b(4, 1, 1);
  for (int i = 0; i < 6; ++i) {
    float o = static_cast<float>(i), nx = o + 0.5f, a = -o;
    b.add(&o, &nx, &a, 10.0f * o, i == 5);
  }
  EXPECT_EQ(b.size(), 4);
  Rng rng(1);
  Batch batch;
  b.sample(400, rng, batch);
  std::set<int> seen;
  for (long k = 0; k < 400; ++k) {
    int o = static_cast<int>(batch.obs(0, k));
    EXPECT_GE(o, 2); // 0 and 1 were overwritten
    EXPECT_EQ(batch.next(0, k), o + 0.5f);
    EXPECT_EQ(batch.actions(0, k), -o);
    EXPECT_EQ(batch.rewards(k), 10.0f * o);
    EXPECT_EQ(batch.dones(k), o == 5 ? 1.0f : 0.0f);
    seen.insert(o);
  }
  EXPECT_EQ(seen.size(), 4u);
}

// SB3's orthogonal init: W W^T = gain^2 I for a wide layer, W^T W = gain^2 I for a tall one.
TEST(Mlp, OrthogonalInitialisation) {
  Rng rng(2);
  Mlp net({6, {4}, 9, Activation::Tanh});
  net.initOrthogonal(rng, std::sqrt(2.0f), 0.01f);
  Matrix w0 = net.weight(0), w1 = net.weight(1);
  EXPECT_TRUE((w0 * w0.transpose()).isApprox(2.0f * Matrix::Identity(4, 4), 1e-5f));
  EXPECT_TRUE((w1.transpose() * w1).isApprox(1e-4f * Matrix::Identity(4, 4), 1e-4f));
  EXPECT_EQ(net.bias(0).norm(), 0.0f);
}

RunConfig smallRun(const std::string& algo, uint64_t seed) {
  RunConfig r = presetGrid("zoo", sim::EnvId::Pendulum, algo)[0];
  r.seed = seed;
  r.steps = algo == "ppo" ? 4096 : 600;
  r.sac.net = r.td3.net = {16, 16};
  r.sac.learningStarts = r.td3.learningStarts = 200;
  r.sac.batchSize = r.td3.batchSize = 32;
  r.normalize.observations = true;
  return r;
}

class Replay : public ::testing::TestWithParam<std::string> {};

// The same seed gives the same policy bit for bit; another seed does not.
TEST_P(Replay, SeedReplaysBitIdentically) {
  TrainResult a = train(sim::EnvId::Pendulum, {}, smallRun(GetParam(), 4));
  TrainResult b = train(sim::EnvId::Pendulum, {}, smallRun(GetParam(), 4));
  TrainResult c = train(sim::EnvId::Pendulum, {}, smallRun(GetParam(), 5));
  ASSERT_FALSE(a.diverged) << a.divergence;
  EXPECT_TRUE(a.policy.actor.params == b.policy.actor.params);
  EXPECT_TRUE(a.policy.normalizer.obs.mean == b.policy.normalizer.obs.mean);
  ASSERT_EQ(a.curve.size(), b.curve.size());
  for (size_t i = 0; i < a.curve.size(); ++i)
    EXPECT_EQ(a.curve[i].meanReturn, b.curve[i].meanReturn);
  EXPECT_FALSE(a.policy.actor.params == c.policy.actor.params);
}

INSTANTIATE_TEST_SUITE_P(Algorithms, Replay, ::testing::Values("ppo", "sac", "td3"));

// Saved and loaded: the same parameters, normaliser and actions, on every head.
TEST(Policy, SaveLoadRoundTrip) {
  namespace fs = std::filesystem;
  fs::path dir = fs::temp_directory_path() / ("shiftlaw-policy-" + std::to_string(::getpid()));
  for (const std::string algo : {"ppo", "sac"}) {
    TrainResult t = train(sim::EnvId::Pendulum, {}, smallRun(algo, 1));
    t.policy.save(dir.string());
    Policy p = Policy::load(dir.string());
    EXPECT_TRUE(p.actor.params == t.policy.actor.params) << algo;
    EXPECT_TRUE(p.normalizer.obs.var == t.policy.normalizer.obs.var) << algo;
    EXPECT_EQ(p.head, t.policy.head);
    Rng rng(9);
    for (int k = 0; k < 50; ++k) {
      float obs[3] = {static_cast<float>(rng.normal()), static_cast<float>(rng.normal()),
                      static_cast<float>(4 * rng.normal())};
      double a1 = 0, a2 = 0;
      p.plantAction(obs, &a1);
      t.policy.plantAction(obs, &a2);
      EXPECT_EQ(a1, a2);
      EXPECT_LE(std::abs(a1), 2.0); // inside the torque bounds
    }
  }
  fs::remove_all(dir);
}

TEST(Policy, LoadRejectsMalformedFiles) {
  namespace fs = std::filesystem;
  fs::path dir = fs::temp_directory_path() / ("shiftlaw-badpolicy-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  EXPECT_THROW(Policy::load((dir / "missing").string()), UserError);
  std::ofstream(dir / "policy.json") << "{\"format\": \"shiftlaw-policy\", \"version\": 7}";
  EXPECT_THROW(Policy::load(dir.string()), UserError);
  std::ofstream(dir / "policy.json") << "{ not json";
  EXPECT_THROW(Policy::load(dir.string()), UserError);
  fs::remove_all(dir);
}

} // namespace
