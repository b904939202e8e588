// Twin Delayed DDPG (Fujimoto et al. 2018), as Stable-Baselines3 2.x implements it: twin
// critics, a tanh actor updated every `policyDelay` critic steps together with the Polyak
// targets, target policy smoothing (clipped Gaussian noise on the target action) and Gaussian
// exploration noise; uniformly random actions for the first `learningStarts` steps.
#include "support/diagnostics.h"
#include "trainer/rl/adam.h"
#include "trainer/rl/config.h"
#include "trainer/rl/off_policy.h"

#include <fmt/format.h>

#include <cmath>

namespace shiftlaw::rl {

TrainResult trainTd3(const EnvSource& env, const RunConfig& run, const ProgressFn& progress) {
  const Td3Config& c = run.td3;
  OffPolicyCollector collector(env, run, c.gamma, c.bufferSize);
  collector.stats.setWarmup(c.learningStarts);
  const int nObs = collector.nObs, nAct = collector.nAct;
  Rng rng(run.seed);
  Mlp actor({nObs, c.net, nAct, Activation::ReLU});
  actor.initPyTorch(rng);
  ForkJoin fj(run.threadsPerRun);
  TwinCritics critics(nObs, nAct, c.net, c.learningRate, rng, fj);
  Mlp actorTarget = actor;
  Mlp::Scratch targetScratch;
  Adam actorOpt(actor.params.size(), c.learningRate);

  TrainResult result;
  std::vector<float> u(static_cast<size_t>(nAct));

  Batch b;
  long updates = 0;
  long curveEvery = std::max<long>(1, run.steps / 100);
  for (long step = 1; step <= run.steps; ++step) {
    if (step <= c.learningStarts) {
      for (int i = 0; i < nAct; ++i)
        u[static_cast<size_t>(i)] = static_cast<float>(rng.uniform(-1, 1));
    } else {
      Matrix x = collector.policyInput();
      Matrix a = actor.predict(x).array().tanh();
      for (int i = 0; i < nAct; ++i)
        u[static_cast<size_t>(i)] =
            std::clamp(a(i, 0) + static_cast<float>(c.actionNoise * rng.normal()), -1.0f, 1.0f);
    }
    collector.step(u.data());

    if (step > c.learningStarts && step % c.trainFreq == 0) {
      for (int g = 0; g < c.gradientSteps; ++g) {
        ++updates;
        collector.sample(c.batchSize, rng, b);
        const long batch = c.batchSize;

        // Target policy smoothing.
        Matrix nextA = actorTarget.predict(b.next, targetScratch).array().tanh();
        for (long j = 0; j < batch; ++j)
          for (int i = 0; i < nAct; ++i) {
            float noise = std::clamp(static_cast<float>(c.targetPolicyNoise * rng.normal()),
                                     static_cast<float>(-c.targetNoiseClip),
                                     static_cast<float>(c.targetNoiseClip));
            nextA(i, j) = std::clamp(nextA(i, j) + noise, -1.0f, 1.0f);
          }
        const Vector& qNext = critics.targetMin(b.next, nextA);
        Vector y = b.rewards.array() +
                   (1.0f - b.dones.array()) * static_cast<float>(c.gamma) * qNext.array();
        // SB3: the sum of the two critics' MSEs.
        if (criticDiverged(critics.step(b.obs, b.actions, y, 1.0f), step, result)) break;

        if (updates % c.policyDelay == 0) {
          // Actor: -Q1(s, actor(s)).
          actor.zeroGrad();
          Matrix a = actor.forward(b.obs).array().tanh();
          const Matrix& dA = critics.q1ActionGradient(b.obs, a);
          Matrix dPre = dA.array() * (1.0f - a.array().square());
          actor.backwardParams(dPre, &fj);
          actorOpt.step(actor.params, actor.grads);
          critics.updateTargets(c.tau);
          polyak(actorTarget.params, actor.params, c.tau);
        }
      }
      if (result.diverged) break;
    }
    collector.stats.record(step, run.steps, curveEvery, result.curve, progress);
    result.steps = step;
  }

  result.seconds = collector.stats.seconds();
  result.policy = collector.policy("td3", actor);
  return result;
}

} // namespace shiftlaw::rl
