// Soft Actor-Critic (Haarnoja et al. 2018), as Stable-Baselines3 2.x implements it: twin
// critics with Polyak targets, a tanh-squashed Gaussian actor, automatic entropy tuning
// towards -dim(A), one gradient step per environment step after `learningStarts` random ones.
//
// Per gradient step, in SB3's order: sample the actor on the batch; step log(alpha) on
// -(log alpha * (log p + target)); the soft target min(Q') - alpha log p' of the next states;
// step both critics on 0.5 * sum of their MSEs; step the actor on alpha log p - min(Q) with the
// updated critics; Polyak-average the targets.
#include "compiler/frontend/diagnostics.h"
#include "trainer/rl/adam.h"
#include "trainer/rl/config.h"
#include "trainer/rl/off_policy.h"
#include "trainer/rl/squashed_gaussian.h"

#include <fmt/format.h>

#include <cmath>

namespace shiftlaw::rl {

TrainResult trainSac(sim::EnvId id, const EnvOptions& envOptions, const RunConfig& run,
                     const ProgressFn& progress) {
  const SacConfig& c = run.sac;
  OffPolicyCollector collector(id, envOptions, run, c.gamma, c.bufferSize);
  const int nObs = collector.nObs, nAct = collector.nAct;
  Rng rng(run.seed);
  Mlp actor({nObs, c.net, 2 * nAct, Activation::ReLU});
  Mlp q1({nObs + nAct, c.net, 1, Activation::ReLU}), q2 = q1;
  actor.initPyTorch(rng);
  q1.initPyTorch(rng);
  q2.initPyTorch(rng);
  Mlp q1Target = q1, q2Target = q2;
  Adam actorOpt(actor.params.size(), c.learningRate), q1Opt(q1.params.size(), c.learningRate),
      q2Opt(q2.params.size(), c.learningRate);
  Vector logAlpha = Vector::Constant(1, static_cast<float>(std::log(c.initEntCoef)));
  Vector logAlphaGrad(1);
  Adam alphaOpt(1, c.learningRate);
  const float targetEntropy = -static_cast<float>(nAct);

  TrainResult result;
  std::vector<float> u(static_cast<size_t>(nAct));
  Batch b;
  long curveEvery = std::max<long>(1, run.steps / 100);
  for (long step = 1; step <= run.steps; ++step) {
    if (step <= c.learningStarts) {
      for (int i = 0; i < nAct; ++i)
        u[static_cast<size_t>(i)] = static_cast<float>(rng.uniform(-1, 1));
    } else {
      Matrix x = collector.policyInput();
      SquashedSample s = sampleSquashed(actor.predict(x), nAct, rng);
      for (int i = 0; i < nAct; ++i)
        u[static_cast<size_t>(i)] = s.a(i, 0);
    }
    collector.step(u.data());

    if (step > c.learningStarts && step % c.trainFreq == 0) {
      for (int g = 0; g < c.gradientSteps; ++g) {
        collector.sample(c.batchSize, rng, b);
        const long batch = c.batchSize;
        const float invB = 1.0f / static_cast<float>(batch);

        actor.zeroGrad();
        SquashedSample pi = sampleSquashed(actor.forward(b.obs), nAct, rng);
        float alpha = std::exp(logAlpha(0));
        logAlphaGrad(0) = -(pi.logp.array() + targetEntropy).mean();
        alphaOpt.step(logAlpha, logAlphaGrad);

        // Soft targets from the next states.
        SquashedSample nextPi = sampleSquashed(actor.predict(b.next), nAct, rng);
        Matrix nextX(nObs + nAct, batch);
        nextX << b.next, nextPi.a;
        Vector qNext =
            q1Target.predict(nextX).row(0).cwiseMin(q2Target.predict(nextX).row(0)).transpose();
        Vector y = b.rewards.array() + (1.0f - b.dones.array()) * static_cast<float>(c.gamma) *
                                           (qNext.array() - alpha * nextPi.logp.array());

        Matrix x(nObs + nAct, batch);
        x << b.obs, b.actions;
        double criticLoss = 0;
        for (auto [q, opt] : {std::pair{&q1, &q1Opt}, std::pair{&q2, &q2Opt}}) {
          q->zeroGrad();
          Matrix err = q->forward(x) - y.transpose();
          criticLoss += 0.5 * err.squaredNorm() * invB;
          q->backward(err * invB);
          opt->step(q->params, q->grads);
        }
        if (!std::isfinite(criticLoss) || criticLoss > 1e12) {
          result.diverged = true;
          result.divergence = fmt::format("critic loss {} at step {}", criticLoss, step);
          break;
        }

        // Actor: alpha log p - min(Q1, Q2) at the sampled actions, with the updated critics.
        Matrix xa(nObs + nAct, batch);
        xa << b.obs, pi.a;
        q1.zeroGrad();
        q2.zeroGrad();
        Matrix qa1 = q1.forward(xa), qa2 = q2.forward(xa);
        Matrix pick1 = (qa1.array() <= qa2.array()).cast<float>();
        Matrix dX =
            q1.backward(-pick1 * invB) + q2.backward(-(1.0f - pick1.array()).matrix() * invB);
        Vector dLogp = Vector::Constant(batch, alpha * invB);
        actor.backward(squashedBackward(pi, dX.bottomRows(nAct), dLogp));
        actorOpt.step(actor.params, actor.grads);
        q1.zeroGrad();
        q2.zeroGrad();

        polyak(q1Target.params, q1.params, c.tau);
        polyak(q2Target.params, q2.params, c.tau);
      }
      if (result.diverged) break;
    }
    collector.stats.record(step, run.steps, curveEvery, result.curve, progress);
    result.steps = step;
  }

  result.seconds = collector.stats.seconds();
  result.policy = collector.policy("sac", actor);
  return result;
}

} // namespace shiftlaw::rl
