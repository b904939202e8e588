// Episode bookkeeping shared by the algorithms: recent returns for progress and learning
// curves, true and shaped.
#pragma once

#include "trainer/rl/config.h"

#include <chrono>
#include <deque>
#include <numeric>

namespace shiftlaw::rl {

class EpisodeStats {
public:
  explicit EpisodeStats(int envs) : ret_(envs, 0), shaped_(envs, 0) {}

  void step(int env, const EnvStep& s) {
    ret_[static_cast<size_t>(env)] += s.trueReward;
    shaped_[static_cast<size_t>(env)] += s.reward;
    if (s.terminated || s.truncated) {
      recent_.push_back(ret_[static_cast<size_t>(env)]);
      recentShaped_.push_back(shaped_[static_cast<size_t>(env)]);
      if (recent_.size() > 10) recent_.pop_front(), recentShaped_.pop_front();
      ret_[static_cast<size_t>(env)] = shaped_[static_cast<size_t>(env)] = 0;
      ++episodes_;
    }
  }

  int episodes() const { return episodes_; }
  /// Steps of random actions before learning, for progress reports.
  void setWarmup(long steps) { warmup_ = steps; }
  double recent() const { return mean(recent_); }
  double recentShaped() const { return mean(recentShaped_); }
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  /// A curve point every `every` steps, and a progress report.
  void record(long step, long total, long every, std::vector<CurvePoint>& curve,
              const ProgressFn& progress) {
    if (step % every != 0 && step != total) return;
    if (episodes_ > 0) curve.push_back({step, episodes_, recent(), recentShaped(), seconds()});
    if (progress) progress({step, total, warmup_, episodes_, recent(), seconds()});
  }

private:
  static double mean(const std::deque<double>& d) {
    return d.empty() ? 0 : std::accumulate(d.begin(), d.end(), 0.0) / static_cast<double>(d.size());
  }
  std::vector<double> ret_, shaped_;
  std::deque<double> recent_, recentShaped_;
  int episodes_ = 0;
  long warmup_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

/// Seeds for the training episodes of env `i` (never the evaluation seeds 0..999 by design:
/// they come from the run's seed through a mix).
inline uint64_t trainingResetSeed(uint64_t runSeed, int env, int episode) {
  uint64_t x = runSeed * 0x9E3779B97F4A7C15ull +
               static_cast<uint64_t>(env) * 0xBF58476D1CE4E5B9ull +
               static_cast<uint64_t>(episode) * 0x94D049BB133111EBull + 1000003;
  x ^= x >> 31;
  x *= 0xD6E8FEB86659FD93ull;
  x ^= x >> 32;
  return x;
}

} // namespace shiftlaw::rl
