#include "sim/hold.h"

namespace shiftlaw::sim {

namespace detail {

namespace {

double mean(const double* x, size_t n) {
  double s = 0;
  for (size_t i = 0; i < n; ++i)
    s += x[i];
  return n ? s / static_cast<double>(n) : 0;
}

double peakToPeak(const double* x, size_t n) {
  if (n == 0) return 0;
  auto [mn, mx] = std::minmax_element(x, x + n);
  return *mx - *mn;
}

/// The sign changes of x - m, and where the first and the last fall (in samples, linearly
/// interpolated between the two samples around each; exact zeros are skipped, as they neither
/// start nor end a half period).
struct Crossings {
  int count = 0;
  double first = 0, last = 0;
  /// Half periods between the first and the last crossing over the time they span: the
  /// frequency without the +-1 crossing a window's ends cost a plain count.
  double hz(double dt) const {
    return count >= 2 && last > first ? (count - 1) / (2 * (last - first) * dt) : 0;
  }
};

Crossings crossings(const double* x, size_t n, double m) {
  Crossings c;
  int lastSign = 0;
  size_t lastAt = 0;
  for (size_t i = 0; i < n; ++i) {
    double d = x[i] - m;
    int sign = d > 0 ? 1 : d < 0 ? -1 : 0;
    if (sign == 0) continue;
    if (lastSign != 0 && sign != lastSign) {
      double a = x[lastAt] - m; // the crossing between lastAt and i
      double at = static_cast<double>(lastAt) + static_cast<double>(i - lastAt) * a / (a - d);
      if (c.count++ == 0) c.first = at;
      c.last = at;
    }
    lastSign = sign, lastAt = i;
  }
  return c;
}

} // namespace

void judgeOscillation(const std::vector<double>& window, double dt, double tolerance,
                      HoldRecord& r) {
  const size_t n = window.size();
  const double* x = window.data();
  r.frequencyHz = dt > 0 ? crossings(x, n, mean(x, n)).hz(dt) : 0;
  // The last quarter of the episode is the window's second half.
  const size_t half = n / 2, m = n - half;
  const double* late = x + half;
  double lateP2p = peakToPeak(late, m), earlyP2p = peakToPeak(x, half);
  double lateMean = mean(late, m);
  Crossings lateCrossings = crossings(late, m, lateMean);
  r.limitCycle = false;
  if (lateP2p <= tolerance || lateP2p < 0.5 * earlyP2p || lateCrossings.count < 4) return;
  // The period in samples from the crossings, and the signal's likeness to itself one period on.
  size_t period = static_cast<size_t>(
      std::lround(2 * (lateCrossings.last - lateCrossings.first) / (lateCrossings.count - 1)));
  if (period == 0 || period >= m) return;
  double num = 0, den = 0;
  for (size_t i = 0; i < m; ++i) {
    double d = late[i] - lateMean;
    den += d * d;
    if (i + period < m) num += d * (late[i + period] - lateMean);
  }
  double correlation =
      den > 0 ? num / den * static_cast<double>(m) / static_cast<double>(m - period) : 0;
  r.limitCycle = correlation > 0.5;
}

} // namespace detail

} // namespace shiftlaw::sim
