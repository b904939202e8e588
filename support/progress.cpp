#include "support/progress.h"

#include <fmt/format.h>

#include <cmath>

namespace shiftlaw {

void RateEstimator::add(double seconds, double done) {
  if (!samples_.empty() && seconds < samples_.back().seconds) return; // clocks only go forward
  samples_.push_back({seconds, done});
  // Keep one sample at or before the window's start, so the span covers the whole window.
  while (samples_.size() > 2 && samples_[1].seconds <= seconds - window_)
    samples_.pop_front();
}

std::optional<double> RateEstimator::rate() const {
  if (samples_.size() < 2) return std::nullopt;
  double span = samples_.back().seconds - samples_.front().seconds;
  if (span < minSpan_) return std::nullopt;
  return (samples_.back().done - samples_.front().done) / span;
}

std::optional<double> RateEstimator::eta(double total) const {
  std::optional<double> r = rate();
  if (!r || *r <= 0) return std::nullopt;
  return std::max(0.0, total - samples_.back().done) / *r;
}

std::string formatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "-";
  long s = std::lround(seconds);
  if (s < 60) return fmt::format("{} s", s);
  if (s < 3600) return fmt::format("{} min {:02} s", s / 60, s % 60);
  return fmt::format("{} h {:02} min", s / 3600, (s % 3600) / 60);
}

} // namespace shiftlaw
