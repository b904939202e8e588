// A ring buffer of transitions for SAC and TD3 (SB3's ReplayBuffer with
// handle_timeout_termination: `done` is true only on termination, never on a time limit, so
// truncated episodes still bootstrap).
#pragma once

#include "trainer/rl/mlp.h"

namespace shiftlaw::rl {

struct Batch {
  Matrix obs, next, actions; ///< columns are samples
  Vector rewards, dones;
};

class ReplayBuffer {
public:
  ReplayBuffer(long capacity, int obsSize, int actSize)
      : obs_(obsSize, capacity), next_(obsSize, capacity), actions_(actSize, capacity),
        rewards_(capacity), dones_(capacity) {}

  void add(const float* obs, const float* next, const float* action, float reward, bool done) {
    for (long i = 0; i < obs_.rows(); ++i) {
      obs_(i, pos_) = obs[i];
      next_(i, pos_) = next[i];
    }
    for (long i = 0; i < actions_.rows(); ++i)
      actions_(i, pos_) = action[i];
    rewards_(pos_) = reward;
    dones_(pos_) = done ? 1.0f : 0.0f;
    pos_ = (pos_ + 1) % capacity();
    size_ = std::min(size_ + 1, capacity());
  }

  /// `n` transitions drawn uniformly with replacement.
  void sample(long n, Rng& rng, Batch& b) const {
    b.obs.resize(obs_.rows(), n);
    b.next.resize(next_.rows(), n);
    b.actions.resize(actions_.rows(), n);
    b.rewards.resize(n);
    b.dones.resize(n);
    for (long k = 0; k < n; ++k) {
      long j = static_cast<long>(rng.below(static_cast<uint64_t>(size_)));
      b.obs.col(k) = obs_.col(j);
      b.next.col(k) = next_.col(j);
      b.actions.col(k) = actions_.col(j);
      b.rewards(k) = rewards_(j);
      b.dones(k) = dones_(j);
    }
  }

  long size() const { return size_; }
  long capacity() const { return obs_.cols(); }

private:
  Matrix obs_, next_, actions_;
  Vector rewards_, dones_;
  long pos_ = 0, size_ = 0;
};

} // namespace shiftlaw::rl
