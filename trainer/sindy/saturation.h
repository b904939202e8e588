// Saturation-aware fitting. A student's output saturates to the action range (the compiled
// law clamps it, and the plant clips it anyway), so a teacher action at a bound says only
// "at least this much": any prediction beyond the bound is exactly right. Fitting such rows
// as plain targets forces the polynomial to flatten out where it should be steep, which is
// why a least-squares student of a bang-bang swing-up teacher swings badly.
//
// The loss is the censored (squared-hinge) one: rows inside the range keep their target;
// a row at the upper bound costs max(0, hi - prediction)^2, at the lower bound
// max(0, prediction - lo)^2. It is convex for a fixed support and is minimised by an active
// set: fit on the rows whose loss is quadratic at the current prediction (censored rows take
// the bound as target and leave while they are satisfied), predict, repeat until the set
// repeats. For plain least squares this is a semismooth Newton method and ends in a few
// rounds; around a sparse optimizer (STLSQ's thresholding moves the support) the rounds are
// capped and the best surrogate loss wins.
#pragma once

#include <Eigen/Dense>

#include <functional>
#include <utility>
#include <vector>

namespace shiftlaw::sindy {

struct SaturationOptions {
  double lo = -1, hi = 1; ///< the action range
  /// A teacher action within margin x (hi - lo) of a bound counts as saturated (a tanh policy
  /// gets close to its bound, never onto it).
  double margin = 0.005;
  int maxRounds = 30;
};

/// One target's fit: given the active rows of Theta and their targets, the coefficients
/// (features, zeros off the support).
using RowFit =
    std::function<Eigen::VectorXd(const Eigen::MatrixXd& theta, const Eigen::VectorXd& y)>;

struct SaturatedFit {
  Eigen::VectorXd coef;
  int rounds = 0;
  bool converged = false; ///< the active set repeated
  long activeRows = 0;    ///< rows in the last fit
  double loss = 0;        ///< the censored loss, mean over all rows
};

/// The censored loss of `prediction` against the teacher's `y`, mean over rows.
double censoredLoss(const Eigen::VectorXd& prediction, const Eigen::VectorXd& y,
                    const SaturationOptions& o);

/// Mean squared error of the saturated prediction clamp(prediction, lo, hi): what the
/// hardware's output actually misses the teacher by.
double saturatedMse(const Eigen::VectorXd& prediction, const Eigen::VectorXd& y, double lo,
                    double hi);

SaturatedFit fitSaturated(const Eigen::MatrixXd& theta, const Eigen::VectorXd& y,
                          const SaturationOptions& o, const RowFit& fit);

} // namespace shiftlaw::sindy
