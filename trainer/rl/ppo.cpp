// Proximal Policy Optimization (Schulman et al. 2017), as Stable-Baselines3 2.x implements
// it: n_envs environments stepped together for n_steps, GAE(lambda) advantages (a time-limit
// truncation bootstraps by adding gamma V(final observation) to the last reward), then
// n_epochs of shuffled minibatches of the clipped surrogate, the value MSE and the entropy
// bonus, with per-minibatch advantage normalisation, one Adam (eps 1e-5) and the global
// gradient norm clipped. A diagonal Gaussian with a state-independent log_std (continuous
// actions, in plant units; the plant gets them clipped to its bounds) or a categorical head
// (discrete actions). Orthogonal initialisation: gain sqrt(2) for hidden layers, 0.01 for the
// action layer, 1 for the value layer. Optional gSDE (Raffin et al. 2022): the exploration
// noise is the actor's last hidden features times a random matrix, resampled every
// sdeSampleFreq steps, so it is smooth along a trajectory.
#include "support/diagnostics.h"
#include "trainer/rl/adam.h"
#include "trainer/rl/config.h"
#include "trainer/rl/episode_stats.h"
#include "trainer/rl/ppo_head.h"

#include <fmt/format.h>

#include <cmath>
#include <numeric>

namespace shiftlaw::rl {

TrainResult trainPpo(const EnvSource& source, const RunConfig& run, const ProgressFn& progress) {
  const PpoConfig& c = run.ppo;
  std::vector<std::unique_ptr<Env>> envs;
  for (int e = 0; e < c.nEnvs; ++e)
    envs.push_back(source.make());
  const int nObs = envs[0]->obsSize(), nAct = envs[0]->actSize();
  const bool discrete = envs[0]->discrete();
  const int actRows = discrete ? 1 : nAct;
  ActionHead head{discrete, nAct, {}};
  for (int i = 0; i < (discrete ? 0 : nAct); ++i)
    head.scale.push_back(envs[0]->actionHalfRange(i));

  Rng rng(run.seed);
  Mlp actor({nObs, c.net, nAct, c.activation}), critic({nObs, c.net, 1, c.activation});
  actor.initOrthogonal(rng, std::sqrt(2.0f), 0.01f);
  critic.initOrthogonal(rng, std::sqrt(2.0f), 1.0f);
  head.sde = c.useSde && !discrete;
  head.latent = c.net.back();
  long stdSize = discrete ? 0 : head.sde ? static_cast<long>(head.latent) * nAct : nAct;
  Vector logStd = Vector::Constant(stdSize, static_cast<float>(c.logStdInit));
  std::vector<Matrix> exploration(static_cast<size_t>(c.nEnvs));
  Vector logStdGrad = Vector::Zero(logStd.size());
  Adam actorOpt(actor.params.size(), c.learningRate, 1e-5),
      criticOpt(critic.params.size(), c.learningRate, 1e-5),
      logStdOpt(logStd.size(), c.learningRate, 1e-5);

  NormalizerSettings ns = run.normalize;
  ns.gamma = c.gamma;
  Normalizer norm(nObs, c.nEnvs, ns);
  EpisodeStats stats(c.nEnvs);
  TrainResult result;

  const long rolloutSize = static_cast<long>(c.nSteps) * c.nEnvs;
  Matrix obsBuf(nObs, rolloutSize), actBuf(actRows, rolloutSize);
  Vector rewBuf(rolloutSize), valBuf(rolloutSize), logpBuf(rolloutSize), startBuf(rolloutSize),
      advBuf(rolloutSize), retBuf(rolloutSize);

  std::vector<int> episode(static_cast<size_t>(c.nEnvs), 0);
  Eigen::MatrixXd rawObs(nObs, c.nEnvs);
  std::vector<float> o(static_cast<size_t>(nObs)), next(o.size());
  for (int e = 0; e < c.nEnvs; ++e) {
    envs[static_cast<size_t>(e)]->reset(trainingResetSeed(run.seed, e, 0), o.data());
    for (int i = 0; i < nObs; ++i)
      rawObs(i, e) = o[static_cast<size_t>(i)];
  }
  Eigen::MatrixXd normObs = rawObs;
  norm.observeTraining(normObs);
  Vector episodeStart = Vector::Ones(c.nEnvs);

  long step = 0;
  long curveEvery = std::max<long>(rolloutSize, run.steps / 100 / rolloutSize * rolloutSize);
  std::vector<long> order(static_cast<size_t>(rolloutSize));
  while (step < run.steps && !result.diverged) {
    // Rollout.
    if (head.sde) head.resampleExploration(logStd, rng, exploration);
    for (int t = 0; t < c.nSteps; ++t) {
      if (head.sde && c.sdeSampleFreq > 0 && t > 0 && t % c.sdeSampleFreq == 0)
        head.resampleExploration(logStd, rng, exploration);
      Matrix x = normObs.cast<float>();
      Matrix out = actor.forward(x);
      Matrix features = actor.lastHidden();
      Vector values = critic.predict(x).row(0).transpose();
      Matrix actions;
      Vector logp = head.sample(out, logStd, rng, actions, &features, &exploration);
      Vector rewards(c.nEnvs);
      std::vector<bool> done(static_cast<size_t>(c.nEnvs));
      for (int e = 0; e < c.nEnvs; ++e) {
        long k = static_cast<long>(t) * c.nEnvs + e;
        obsBuf.col(k) = x.col(e);
        actBuf.col(k) = actions.col(e);
        valBuf(k) = values(e);
        logpBuf(k) = logp(e);
        startBuf(k) = episodeStart(e);
        float u[8];
        for (int i = 0; i < actRows; ++i)
          u[i] = discrete ? actions(i, e)
                          : static_cast<float>(std::clamp(
                                actions(i, e) / head.scale[static_cast<size_t>(i)], -1.0, 1.0));
        Env& env = *envs[static_cast<size_t>(e)];
        EnvStep r = env.step(u, next.data());
        stats.step(e, r);
        rewards(e) = r.reward;
        done[static_cast<size_t>(e)] = r.terminated || r.truncated;
        if (r.truncated && !r.terminated) {
          // Bootstrap through the time limit from the final observation.
          Matrix fx = Eigen::Map<const Matrix>(next.data(), nObs, 1);
          Eigen::MatrixXd fd = fx.cast<double>();
          norm.normalize(fd);
          rewards(e) += c.gamma * critic.predict(fd.cast<float>())(0, 0);
        }
        if (done[static_cast<size_t>(e)])
          env.reset(trainingResetSeed(run.seed, e, ++episode[static_cast<size_t>(e)]), next.data());
        for (int i = 0; i < nObs; ++i)
          rawObs(i, e) = next[static_cast<size_t>(i)];
        episodeStart(e) = done[static_cast<size_t>(e)] ? 1 : 0;
      }
      Eigen::VectorXd rd = rewards.cast<double>();
      norm.scaleRewards(rd, done);
      for (int e = 0; e < c.nEnvs; ++e)
        rewBuf(static_cast<long>(t) * c.nEnvs + e) = static_cast<float>(rd(e));
      normObs = rawObs;
      norm.observeTraining(normObs);
      step += c.nEnvs;
      if (step % curveEvery < c.nEnvs || (step >= run.steps && t == c.nSteps - 1))
        stats.record(step - step % c.nEnvs, plannedSteps(run), 1, result.curve, progress);
    }

    // GAE(lambda).
    Vector lastValues = critic.predict(normObs.cast<float>()).row(0).transpose();
    Vector gae = Vector::Zero(c.nEnvs);
    for (int t = c.nSteps - 1; t >= 0; --t)
      for (int e = 0; e < c.nEnvs; ++e) {
        long k = static_cast<long>(t) * c.nEnvs + e;
        float nextNonTerminal, nextValue;
        if (t == c.nSteps - 1) {
          nextNonTerminal = 1 - episodeStart(e);
          nextValue = lastValues(e);
        } else {
          nextNonTerminal = 1 - startBuf(k + c.nEnvs);
          nextValue = valBuf(k + c.nEnvs);
        }
        float delta =
            rewBuf(k) + static_cast<float>(c.gamma) * nextValue * nextNonTerminal - valBuf(k);
        gae(e) = delta + static_cast<float>(c.gamma * c.gaeLambda) * nextNonTerminal * gae(e);
        advBuf(k) = gae(e);
      }
    retBuf = advBuf + valBuf;

    // Optimisation epochs.
    for (int epoch = 0; epoch < c.nEpochs && !result.diverged; ++epoch) {
      std::iota(order.begin(), order.end(), 0);
      for (long i = rolloutSize - 1; i > 0; --i)
        std::swap(order[static_cast<size_t>(i)],
                  order[static_cast<size_t>(rng.below(static_cast<uint64_t>(i + 1)))]);
      for (long start = 0; start < rolloutSize; start += c.batchSize) {
        long n = std::min<long>(c.batchSize, rolloutSize - start);
        Matrix x(nObs, n), a(actRows, n);
        Vector adv(n), ret(n), oldLogp(n);
        for (long j = 0; j < n; ++j) {
          long k = order[static_cast<size_t>(start + j)];
          x.col(j) = obsBuf.col(k);
          a.col(j) = actBuf.col(k);
          adv(j) = advBuf(k);
          ret(j) = retBuf(k);
          oldLogp(j) = logpBuf(k);
        }
        if (c.normalizeAdvantage && n > 1) {
          float mean = adv.mean();
          float sd = std::sqrt((adv.array() - mean).square().sum() / static_cast<float>(n - 1));
          adv = (adv.array() - mean) / (sd + 1e-8f);
        }
        actor.zeroGrad();
        critic.zeroGrad();
        const Matrix& out = actor.forward(x);
        const Matrix& features = actor.lastHidden();
        Vector logp = head.logProb(out, logStd, a, &features);
        Vector ratio = (logp - oldLogp).array().exp();
        float invN = 1.0f / static_cast<float>(n);
        Vector dLogp(n);
        double policyLoss = 0;
        for (long j = 0; j < n; ++j) {
          float s1 = ratio(j) * adv(j);
          float clipped = std::clamp(ratio(j), static_cast<float>(1 - c.clipRange),
                                     static_cast<float>(1 + c.clipRange));
          float s2 = clipped * adv(j);
          policyLoss -= std::min(s1, s2) * invN;
          dLogp(j) = s1 <= s2 ? -adv(j) * ratio(j) * invN : 0.0f;
        }
        Vector dEntropy = Vector::Constant(n, static_cast<float>(-c.entCoef) * invN);
        Matrix dOut;
        head.backward(out, logStd, a, dLogp, dEntropy, dOut, logStdGrad, &features);
        actor.backwardParams(dOut);
        Matrix values = critic.forward(x);
        Matrix dV = (values - ret.transpose()) * static_cast<float>(2 * c.vfCoef) * invN;
        critic.backwardParams(dV);
        double valueLoss = (values - ret.transpose()).squaredNorm() * invN;
        if (!std::isfinite(policyLoss) || !std::isfinite(valueLoss)) {
          result.diverged = true;
          result.divergence = fmt::format("loss is not finite at step {} (policy {}, value {})",
                                          step, policyLoss, valueLoss);
          break;
        }
        clipGradNorm({&actor.grads, &critic.grads, &logStdGrad}, c.maxGradNorm);
        actorOpt.step(actor.params, actor.grads);
        criticOpt.step(critic.params, critic.grads);
        if (logStd.size()) logStdOpt.step(logStd, logStdGrad);
      }
    }
  }

  result.steps = step;
  result.seconds = stats.seconds();
  result.policy.algo = "ppo";
  result.policy.env = source.id;
  result.policy.head = discrete ? rl::Head::Categorical : rl::Head::Gaussian;
  result.policy.obsSize = nObs;
  result.policy.actSize = nAct;
  result.policy.actionScale = head.scale;
  result.policy.actionHalfRange = head.scale;
  result.policy.actor = actor;
  result.policy.normalizer = norm;
  return result;
}

} // namespace shiftlaw::rl
