#include "sim/analysis/closed_loop.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace shiftlaw::sim {

Eigen::MatrixXd closedLoopMatrix(const LinearLoop& loop, int delay, double gain) {
  const long n = loop.A.rows(), m = loop.B.cols(), size = n + delay * m;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(size, size);
  M.topLeftCorner(n, n) = loop.A;
  Eigen::MatrixXd command = gain * loop.L; // what the law commands now, from the state
  if (delay == 0) {
    M.topLeftCorner(n, n) += loop.B * command;
    return M;
  }
  // The plant takes the oldest command in flight; the newest is computed from the state and
  // each one in flight moves one step along.
  M.block(0, n + (delay - 1) * m, n, m) = loop.B;
  M.block(n, 0, m, n) = command;
  for (int k = 1; k < delay; ++k)
    M.block(n + k * m, n + (k - 1) * m, m, m) = Eigen::MatrixXd::Identity(m, m);
  return M;
}

Eigen::MatrixXd outputErrorMatrix(const LinearLoop& loop, int delay) {
  const long n = loop.A.rows(), m = loop.B.cols();
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n + delay * m, m);
  if (delay == 0)
    E.topRows(n) = loop.B;
  else
    E.block(n, 0, m, m) = Eigen::MatrixXd::Identity(m, m); // enters with the newest command
  return E;
}

std::vector<std::complex<double>> eigenvalues(const Eigen::MatrixXd& m) {
  Eigen::EigenSolver<Eigen::MatrixXd> solver(m, false);
  std::vector<std::complex<double>> values(solver.eigenvalues().begin(),
                                           solver.eigenvalues().end());
  std::sort(values.begin(), values.end(), [](auto a, auto b) {
    if (std::abs(a) != std::abs(b)) return std::abs(a) > std::abs(b);
    return std::arg(a) > std::arg(b);
  });
  return values;
}

double spectralRadius(const Eigen::MatrixXd& m) {
  if (m.size() == 0) return 0;
  return std::abs(eigenvalues(m).front());
}

namespace {

/// The x in [lo, hi] where stable(x) changes, to double precision: stable(lo) != stable(hi).
template <typename Stable> double boundary(double lo, double hi, Stable&& stable) {
  bool atLo = stable(lo);
  for (int i = 0; i < 200 && hi - lo > 1e-15 * std::max(1.0, std::abs(hi)); ++i) {
    double mid = 0.5 * (lo + hi);
    (stable(mid) == atLo ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

} // namespace

Margins margins(const LinearLoop& loop) {
  Margins out;
  auto stableAt = [&](double gain) {
    return isStable(spectralRadius(closedLoopMatrix(loop, loop.delay, gain)));
  };
  if (!stableAt(1)) return out;
  // Up: geometric steps until the loop loses stability, then the crossing between the last
  // two. Down: the same in steps of 1/64 towards 0.
  for (double g = 1; g < kMaxGainFactor;) {
    double next = std::min(g * 1.05, kMaxGainFactor);
    if (!stableAt(next)) {
      out.gainUp = boundary(g, next, stableAt);
      break;
    }
    g = next;
  }
  for (int k = 63; k >= 0; --k) {
    double g = k / 64.0;
    if (!stableAt(g)) {
      out.gainDown = boundary(g, (k + 1) / 64.0, stableAt);
      break;
    }
  }
  out.delaySteps = -1;
  while (out.delaySteps < kMaxDelaySteps &&
         isStable(spectralRadius(closedLoopMatrix(loop, out.delaySteps + 1))))
    ++out.delaySteps;
  return out;
}

std::vector<double> disturbanceBound(const LinearLoop& loop, const std::vector<double>& bound) {
  const long n = loop.A.rows();
  const int delay = loop.delay;
  Eigen::MatrixXd M = closedLoopMatrix(loop, delay);
  if (!isStable(spectralRadius(M)))
    return std::vector<double>(static_cast<size_t>(n), std::numeric_limits<double>::infinity());
  Eigen::VectorXd b =
      Eigen::Map<const Eigen::VectorXd>(bound.data(), static_cast<long>(bound.size()));
  // x_k = sum_j M^j E e_{k-1-j}: each state's worst is the sum of |(M^j E)| b over j.
  Eigen::MatrixXd response = outputErrorMatrix(loop, delay);
  Eigen::VectorXd total = Eigen::VectorXd::Zero(M.rows());
  for (long j = 0; j < 10'000'000; ++j) {
    Eigen::VectorXd term = response.cwiseAbs() * b;
    total += term;
    // Stop once the remaining tail is negligible: the terms fall geometrically, and a run of
    // tiny ones after the transient means the rest sums to less than 1e-13 of the total.
    if (j > 8 * M.rows() && term.maxCoeff() <= 1e-15 * total.maxCoeff()) break;
    response = M * response;
  }
  return std::vector<double>(total.data(), total.data() + n);
}

} // namespace shiftlaw::sim
