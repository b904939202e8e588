// Soft Actor-Critic (Haarnoja et al. 2018), as Stable-Baselines3 2.x implements it: twin
// critics with Polyak targets, a tanh-squashed Gaussian actor, automatic entropy tuning
// towards -dim(A), one gradient step per environment step after `learningStarts` random ones.
//
// Per gradient step, in SB3's order: sample the actor on the batch; step log(alpha) on
// -(log alpha * (log p + target)); the soft target min(Q') - alpha log p' of the next states;
// step both critics on 0.5 * sum of their MSEs; step the actor on alpha log p - min(Q) with the
// updated critics; Polyak-average the targets.
#include "support/diagnostics.h"
#include "trainer/rl/adam.h"
#include "trainer/rl/config.h"
#include "trainer/rl/off_policy.h"
#include "trainer/rl/squashed_gaussian.h"

#include <fmt/format.h>

#include <cmath>

namespace shiftlaw::rl {

TrainResult trainSac(const EnvSource& env, const RunConfig& run, const ProgressFn& progress) {
  const SacConfig& c = run.sac;
  OffPolicyCollector collector(env, run, c.gamma, c.bufferSize);
  collector.stats.setWarmup(c.learningStarts);
  const int nObs = collector.nObs, nAct = collector.nAct;
  Rng rng(run.seed);
  Mlp actor({nObs, c.net, 2 * nAct, Activation::ReLU});
  actor.initPyTorch(rng);
  ForkJoin fj(run.threadsPerRun);
  TwinCritics critics(nObs, nAct, c.net, c.learningRate, rng, fj);
  Mlp::Scratch nextScratch;
  Adam actorOpt(actor.params.size(), c.learningRate);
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

        // The noise in SB3's order: the batch's sample, then the next states'.
        Matrix eps = standardNormal(nAct, batch, rng), nextEps = standardNormal(nAct, batch, rng);
        actor.zeroGrad();
        fj.both([&] { actor.forward(b.obs); }, [&] { actor.predict(b.next, nextScratch); });
        SquashedSample pi = squashedFromNoise(actor.output(), nAct, eps);
        SquashedSample nextPi = squashedFromNoise(nextScratch.layer.back(), nAct, nextEps);
        float alpha = std::exp(logAlpha(0));
        logAlphaGrad(0) = -(pi.logp.array() + targetEntropy).mean();
        alphaOpt.step(logAlpha, logAlphaGrad);

        // Soft targets from the next states.
        const Vector& qNext = critics.targetMin(b.next, nextPi.a);
        Vector y = b.rewards.array() + (1.0f - b.dones.array()) * static_cast<float>(c.gamma) *
                                           (qNext.array() - alpha * nextPi.logp.array());
        // SB3: 0.5 * the sum of the two critics' MSEs.
        if (criticDiverged(critics.step(b.obs, b.actions, y, 0.5f), step, result)) break;

        // Actor: alpha log p - min(Q1, Q2) at the sampled actions, with the updated critics.
        const Matrix& dA = critics.minQActionGradient(b.obs, pi.a);
        Vector dLogp = Vector::Constant(batch, alpha * invB);
        actor.backwardParams(squashedBackward(pi, dA, dLogp), &fj);
        actorOpt.step(actor.params, actor.grads);
        critics.updateTargets(c.tau);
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
