// What SAC and TD3 share around their updates: one plant stepped by the actor, a replay buffer
// of raw observations (normalised when sampled, as SB3 does under VecNormalize), the running
// statistics, episode bookkeeping, and the saved squashed policy. The twin critics are in
// twin_critics.h.
#pragma once

#include "support/diagnostics.h"
#include "trainer/rl/adam.h"
#include "trainer/rl/config.h"
#include "trainer/rl/episode_stats.h"
#include "trainer/rl/replay_buffer.h"
#include "trainer/rl/twin_critics.h"

#include <fmt/format.h>

#include <cmath>

namespace shiftlaw::rl {

/// A non-finite or exploding critic loss: the run stops, and says why.
inline bool criticDiverged(double loss, long step, TrainResult& result) {
  if (std::isfinite(loss) && loss <= 1e12) return false;
  result.diverged = true;
  result.divergence = fmt::format("critic loss {} at step {}", loss, step);
  return true;
}

class OffPolicyCollector {
public:
  OffPolicyCollector(const EnvSource& source, const RunConfig& run, double gamma, long bufferSize)
      : stats(1), id_(source.id), env_(source.make()), seed_(run.seed) {
    if (env_->discrete())
      userError(nullptr, {}, "E-usage",
                fmt::format("{} needs continuous actions; {} is discrete (use ppo)", run.algo,
                            env_->name()));
    nObs = env_->obsSize();
    nAct = env_->actSize();
    NormalizerSettings ns = run.normalize;
    ns.gamma = gamma;
    norm = Normalizer(nObs, 1, ns);
    buffer_ = ReplayBuffer(std::min(bufferSize, run.steps), nObs, nAct);
    obs_.resize(static_cast<size_t>(nObs));
    next_.resize(obs_.size());
    env_->reset(trainingResetSeed(seed_, 0, episode_), obs_.data());
    track(obs_.data());
  }

  /// The current observation as the actor sees it (one column).
  Matrix policyInput() const {
    Matrix x = Eigen::Map<const Matrix>(obs_.data(), nObs, 1);
    normalize(x);
    return x;
  }

  /// Steps the plant with u (in [-1, 1]), stores the transition (done = terminated only) and
  /// starts the next episode when this one ends.
  void step(const float* u) {
    EnvStep r = env_->step(u, next_.data());
    stats.step(0, r);
    track(next_.data());
    buffer_.add(obs_.data(), next_.data(), u, static_cast<float>(r.reward), r.terminated);
    if (r.terminated || r.truncated) {
      env_->reset(trainingResetSeed(seed_, 0, ++episode_), obs_.data());
      track(obs_.data());
    } else {
      obs_ = next_;
    }
  }

  /// A minibatch with both observation sets normalised by the current statistics.
  void sample(long n, Rng& rng, Batch& b) const {
    buffer_.sample(n, rng, b);
    normalize(b.obs);
    normalize(b.next);
  }

  /// The deterministic policy tanh(actor(s)[0..nAct)) with the frozen normaliser.
  Policy policy(const std::string& algo, const Mlp& actor) const {
    Policy p;
    p.algo = algo;
    p.env = id_;
    p.head = Head::Squashed;
    p.obsSize = nObs;
    p.actSize = nAct;
    p.actionScale.assign(static_cast<size_t>(nAct), 1.0);
    for (int i = 0; i < nAct; ++i)
      p.actionHalfRange.push_back(env_->actionHalfRange(i));
    p.actor = actor;
    p.normalizer = norm;
    return p;
  }

  int nObs = 0, nAct = 0;
  EpisodeStats stats;
  Normalizer norm;

private:
  void track(const float* o) {
    if (!norm.settings.observations) return;
    Eigen::MatrixXd m = Eigen::Map<const Eigen::VectorXf>(o, nObs).cast<double>();
    norm.obs.update(m);
  }
  void normalize(Matrix& m) const {
    if (!norm.settings.observations) return;
    Eigen::MatrixXd d = m.cast<double>();
    norm.normalize(d);
    m = d.cast<float>();
  }

  std::optional<sim::EnvId> id_;
  std::unique_ptr<Env> env_;
  uint64_t seed_;
  int episode_ = 0;
  ReplayBuffer buffer_{1, 1, 1};
  std::vector<float> obs_, next_;
};

} // namespace shiftlaw::rl
