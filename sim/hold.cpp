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

/// Sign changes of x - m (exact zeros skipped: they neither start nor end a half period).
int crossings(const double* x, size_t n, double m) {
  int count = 0, last = 0;
  for (size_t i = 0; i < n; ++i) {
    double d = x[i] - m;
    int sign = d > 0 ? 1 : d < 0 ? -1 : 0;
    if (sign != 0 && last != 0 && sign != last) ++count;
    if (sign != 0) last = sign;
  }
  return count;
}

} // namespace

void judgeOscillation(const std::vector<double>& window, double dt, double tolerance,
                      HoldRecord& r) {
  const size_t n = window.size();
  const double* x = window.data();
  int all = crossings(x, n, mean(x, n));
  // Two crossings a period; the window lasts n steps.
  r.frequencyHz = dt > 0 && n > 0 ? all / (2.0 * static_cast<double>(n) * dt) : 0;
  // The last quarter of the episode is the window's second half.
  const size_t half = n / 2, m = n - half;
  const double* late = x + half;
  double lateP2p = peakToPeak(late, m), earlyP2p = peakToPeak(x, half);
  double lateMean = mean(late, m);
  int lateCrossings = crossings(late, m, lateMean);
  r.limitCycle = false;
  if (lateP2p <= tolerance || lateP2p < 0.5 * earlyP2p || lateCrossings < 4) return;
  // The period in samples from the crossings, and the signal's likeness to itself one period on.
  size_t period = static_cast<size_t>(std::lround(2.0 * static_cast<double>(m) / lateCrossings));
  if (period == 0 || period >= m) return;
  double num = 0, den = 0;
  for (size_t i = 0; i < m; ++i) {
    double d = late[i] - lateMean;
    den += d * d;
    if (i + period < m) num += d * (late[i + period] - lateMean);
  }
  double correlation = den > 0 ? num / den * static_cast<double>(m) / static_cast<double>(m - period) : 0;
  r.limitCycle = correlation > 0.5;
}

} // namespace detail

} // namespace shiftlaw::sim
