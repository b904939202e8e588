// Rates and ETAs that stay honest when a job changes speed (an RL run's random warm-up is
// 100x faster than its learning steps): the rate over a sliding window of recent samples, and
// nothing at all until there is a window to measure.
#pragma once

#include <deque>
#include <functional>
#include <optional>
#include <string>

namespace shiftlaw {

class RateEstimator {
public:
  /// `window`: seconds of history the rate is measured over; `minSpan`: the shortest history
  /// that gives a rate at all.
  explicit RateEstimator(double window = 10, double minSpan = 0.5)
      : window_(window), minSpan_(minSpan) {}

  /// A sample: `done` units finished at time `seconds` (both non-decreasing).
  void add(double seconds, double done);
  /// Forget the history (the work changed kind).
  void reset() { samples_.clear(); }

  /// Units per second over the window, once the samples span at least minSpan seconds.
  std::optional<double> rate() const;
  /// Seconds until `total` units are done at the current rate.
  std::optional<double> eta(double total) const;

private:
  struct Sample {
    double seconds, done;
  };
  double window_, minSpan_;
  std::deque<Sample> samples_;
};

/// Where a long library call reports how far it is: `done` of `total` units (steps, candidates,
/// episodes) and a short detail for a status line ("R -152"). It may be called from worker
/// threads at once, so it must be thread-safe; an empty one is never called.
using ProgressCallback = std::function<void(double done, double total, const std::string& detail)>;

/// "12 s", "3 min 20 s", "1 h 05 min": what a person reads in a progress line.
std::string formatDuration(double seconds);

} // namespace shiftlaw
