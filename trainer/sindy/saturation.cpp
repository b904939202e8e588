#include "trainer/sindy/saturation.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace shiftlaw::sindy {

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

enum class Side { Inside, Upper, Lower };

Side side(double y, const SaturationOptions& o) {
  double slack = o.margin * (o.hi - o.lo);
  if (y >= o.hi - slack) return Side::Upper;
  if (y <= o.lo + slack) return Side::Lower;
  return Side::Inside;
}

/// The rows whose loss is quadratic at `prediction`, and their targets.
std::vector<long> activeRows(const VectorXd& prediction, const VectorXd& y,
                             const SaturationOptions& o) {
  std::vector<long> rows;
  for (long r = 0; r < y.size(); ++r) {
    Side s = side(y(r), o);
    if (s == Side::Inside || (s == Side::Upper && prediction(r) < o.hi) ||
        (s == Side::Lower && prediction(r) > o.lo))
      rows.push_back(r);
  }
  return rows;
}

} // namespace

double censoredLoss(const VectorXd& prediction, const VectorXd& y, const SaturationOptions& o) {
  double sum = 0;
  for (long r = 0; r < y.size(); ++r) {
    double e = 0;
    switch (side(y(r), o)) {
    case Side::Inside:
      e = prediction(r) - y(r);
      break;
    case Side::Upper:
      e = std::max(0.0, o.hi - prediction(r));
      break;
    case Side::Lower:
      e = std::max(0.0, prediction(r) - o.lo);
      break;
    }
    sum += e * e;
  }
  return y.size() ? sum / static_cast<double>(y.size()) : 0;
}

double saturatedMse(const VectorXd& prediction, const VectorXd& y, double lo, double hi) {
  if (y.size() == 0) return 0;
  return (prediction.cwiseMax(lo).cwiseMin(hi) - y).squaredNorm() / static_cast<double>(y.size());
}

SaturatedFit fitSaturated(const MatrixXd& theta, const VectorXd& y, const SaturationOptions& o,
                          const RowFit& fit) {
  // Start as if nothing were satisfied: every row active, censored ones at their bound.
  VectorXd prediction = VectorXd::Constant(y.size(), 0.5 * (o.lo + o.hi));
  SaturatedFit best;
  best.loss = std::numeric_limits<double>::infinity();
  std::vector<long> previous;
  for (int round = 1; round <= o.maxRounds; ++round) {
    std::vector<long> rows = activeRows(prediction, y, o);
    if (round > 1 && rows == previous) {
      best.converged = true;
      break;
    }
    MatrixXd a(static_cast<long>(rows.size()), theta.cols());
    VectorXd b(static_cast<long>(rows.size()));
    for (size_t k = 0; k < rows.size(); ++k) {
      long r = rows[k];
      a.row(static_cast<long>(k)) = theta.row(r);
      Side s = side(y(r), o);
      b(static_cast<long>(k)) = s == Side::Upper ? o.hi : s == Side::Lower ? o.lo : y(r);
    }
    VectorXd coef = rows.empty() ? VectorXd::Zero(theta.cols()) : fit(a, b);
    prediction = theta * coef;
    double loss = censoredLoss(prediction, y, o);
    if (loss < best.loss) {
      best.coef = coef;
      best.loss = loss;
      best.activeRows = static_cast<long>(rows.size());
    }
    best.rounds = round;
    previous = std::move(rows);
  }
  return best;
}

} // namespace shiftlaw::sindy
