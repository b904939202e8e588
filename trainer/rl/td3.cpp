// Twin Delayed DDPG (Fujimoto et al. 2018), as Stable-Baselines3 2.x implements it: twin
// critics, a tanh actor updated every `policyDelay` critic steps together with the Polyak
// targets, target policy smoothing (clipped Gaussian noise on the target action) and Gaussian
// exploration noise; uniformly random actions for the first `learningStarts` steps.
#include "compiler/frontend/diagnostics.h"
#include "trainer/rl/adam.h"
#include "trainer/rl/config.h"
#include "trainer/rl/episode_stats.h"
#include "trainer/rl/replay_buffer.h"

#include <fmt/format.h>

#include <cmath>

namespace shiftlaw::rl {

TrainResult trainTd3(sim::EnvId id, const EnvOptions& envOptions, const RunConfig& run,
                     const ProgressFn& progress) {
  const Td3Config& c = run.td3;
  std::unique_ptr<Env> env = makeEnv(id, envOptions);
  if (env->discrete())
    userError(
        nullptr, {}, "E-usage",
        fmt::format("td3 needs continuous actions; {} is discrete (use ppo)", sim::envName(id)));
  const int nObs = env->obsSize(), nAct = env->actSize();
  Rng rng(run.seed);
  Mlp actor({nObs, c.net, nAct, Activation::ReLU});
  Mlp q1({nObs + nAct, c.net, 1, Activation::ReLU}), q2 = q1;
  actor.initPyTorch(rng);
  q1.initPyTorch(rng);
  q2.initPyTorch(rng);
  Mlp actorTarget = actor, q1Target = q1, q2Target = q2;
  Adam actorOpt(actor.params.size(), c.learningRate), q1Opt(q1.params.size(), c.learningRate),
      q2Opt(q2.params.size(), c.learningRate);

  NormalizerSettings ns = run.normalize;
  ns.gamma = c.gamma;
  Normalizer norm(nObs, 1, ns);
  ReplayBuffer buffer(std::min(c.bufferSize, run.steps), nObs, nAct);
  EpisodeStats stats(1);
  TrainResult result;

  std::vector<float> obs(static_cast<size_t>(nObs)), next(obs.size()), u(static_cast<size_t>(nAct));
  int episode = 0;
  env->reset(trainingResetSeed(run.seed, 0, episode), obs.data());
  auto track = [&](const float* o) {
    if (!ns.observations) return;
    Eigen::MatrixXd m = Eigen::Map<const Eigen::VectorXf>(o, nObs).cast<double>();
    norm.obs.update(m);
  };
  track(obs.data());
  auto normalized = [&](Matrix& m) {
    if (!ns.observations) return;
    Eigen::MatrixXd d = m.cast<double>();
    norm.normalize(d);
    m = d.cast<float>();
  };
  auto squash = [](Matrix m) -> Matrix { return m.array().tanh(); };

  Batch b;
  long updates = 0;
  long curveEvery = std::max<long>(1, run.steps / 100);
  for (long step = 1; step <= run.steps; ++step) {
    if (step <= c.learningStarts) {
      for (int i = 0; i < nAct; ++i)
        u[static_cast<size_t>(i)] = static_cast<float>(rng.uniform(-1, 1));
    } else {
      Matrix x = Eigen::Map<const Matrix>(obs.data(), nObs, 1);
      normalized(x);
      Matrix a = squash(actor.predict(x));
      for (int i = 0; i < nAct; ++i)
        u[static_cast<size_t>(i)] =
            std::clamp(a(i, 0) + static_cast<float>(c.actionNoise * rng.normal()), -1.0f, 1.0f);
    }
    EnvStep r = env->step(u.data(), next.data());
    stats.step(0, r);
    track(next.data());
    buffer.add(obs.data(), next.data(), u.data(), static_cast<float>(r.reward), r.terminated);
    if (r.terminated || r.truncated) {
      env->reset(trainingResetSeed(run.seed, 0, ++episode), obs.data());
      track(obs.data());
    } else {
      obs = next;
    }

    if (step > c.learningStarts && step % c.trainFreq == 0) {
      for (int g = 0; g < c.gradientSteps; ++g) {
        ++updates;
        buffer.sample(c.batchSize, rng, b);
        normalized(b.obs);
        normalized(b.next);
        const long batch = c.batchSize;
        const float invB = 1.0f / static_cast<float>(batch);

        // Target policy smoothing.
        Matrix nextA = squash(actorTarget.predict(b.next));
        for (long j = 0; j < batch; ++j)
          for (int i = 0; i < nAct; ++i) {
            float noise = std::clamp(static_cast<float>(c.targetPolicyNoise * rng.normal()),
                                     static_cast<float>(-c.targetNoiseClip),
                                     static_cast<float>(c.targetNoiseClip));
            nextA(i, j) = std::clamp(nextA(i, j) + noise, -1.0f, 1.0f);
          }
        Matrix nextX(nObs + nAct, batch);
        nextX << b.next, nextA;
        Vector qNext =
            q1Target.predict(nextX).row(0).cwiseMin(q2Target.predict(nextX).row(0)).transpose();
        Vector y = b.rewards.array() +
                   (1.0f - b.dones.array()) * static_cast<float>(c.gamma) * qNext.array();

        Matrix x(nObs + nAct, batch);
        x << b.obs, b.actions;
        double criticLoss = 0;
        for (auto [q, opt] : {std::pair{&q1, &q1Opt}, std::pair{&q2, &q2Opt}}) {
          q->zeroGrad();
          Matrix err = q->forward(x) - y.transpose();
          criticLoss += err.squaredNorm() * invB;
          q->backward(2.0f * err * invB);
          opt->step(q->params, q->grads);
        }
        if (!std::isfinite(criticLoss) || criticLoss > 1e12) {
          result.diverged = true;
          result.divergence = fmt::format("critic loss {} at step {}", criticLoss, step);
          break;
        }

        if (updates % c.policyDelay == 0) {
          // Actor: -Q1(s, actor(s)).
          actor.zeroGrad();
          Matrix pre = actor.forward(b.obs);
          Matrix a = squash(pre);
          Matrix xa(nObs + nAct, batch);
          xa << b.obs, a;
          q1.zeroGrad();
          q1.forward(xa);
          Matrix dX = q1.backward(Matrix::Constant(1, batch, -invB));
          Matrix dPre = dX.bottomRows(nAct).array() * (1.0f - a.array().square());
          actor.backward(dPre);
          actorOpt.step(actor.params, actor.grads);
          q1.zeroGrad();
          polyak(q1Target.params, q1.params, c.tau);
          polyak(q2Target.params, q2.params, c.tau);
          polyak(actorTarget.params, actor.params, c.tau);
        }
      }
      if (result.diverged) break;
    }
    stats.record(step, run.steps, curveEvery, result.curve, progress);
    result.steps = step;
  }

  result.seconds = stats.seconds();
  result.policy.algo = "td3";
  result.policy.env = id;
  result.policy.head = Head::Squashed;
  result.policy.obsSize = nObs;
  result.policy.actSize = nAct;
  result.policy.actionScale.assign(static_cast<size_t>(nAct), 1.0);
  result.policy.actor = actor;
  result.policy.normalizer = norm;
  return result;
}

} // namespace shiftlaw::rl
