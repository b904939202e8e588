// ConstrainedSR3's w-step under inequality and bound constraints: the convex quadratic
//   min over W  sum_t 1/2 w_t^T H w_t - g_t^T w_t
//   subject to  C_eq vec(W) = d_eq,  C_in vec(W) <= d_in,  lo <= W <= hi,
// solved by NLopt's SLSQP. (Equality constraints alone have a closed form, which sr3 uses, so
// PySINDy's golden values are untouched; PySINDy itself needs cvxpy for inequalities.)
// W is features x targets; constraint rows use PySINDy's "target" order (target 0's
// features first), the bounds are targets x features.
#pragma once

#include <Eigen/Dense>

namespace shiftlaw::sindy {

struct QpConstraints {
  Eigen::MatrixXd eqLhs, inLhs; ///< rows x (targets * features), "target" order
  Eigen::VectorXd eqRhs, inRhs;
  Eigen::MatrixXd lower, upper; ///< targets x features; empty: unbounded
  bool empty() const { return eqLhs.rows() == 0 && inLhs.rows() == 0 && lower.size() == 0; }
};

/// The minimiser, started from `start` (features x targets). Throws UserError when the
/// constraints are infeasible.
Eigen::MatrixXd solveQpStep(const Eigen::MatrixXd& h, const Eigen::MatrixXd& g,
                            const QpConstraints& c, const Eigen::MatrixXd& start);

} // namespace shiftlaw::sindy
