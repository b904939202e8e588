// Sparse regression with PySINDy 1.7.5's semantics (reference/sindy.md): STLSQ, SR3 (l0, l1),
// ConstrainedSR3 with equality constraints in closed form, and Lasso (scikit-learn's
// coordinate descent); unbiasing and column normalisation. Least squares by SVD (numpy's
// minimum-norm lstsq) or Cholesky where PySINDy uses it, never plain normal equations for the
// unregularised fits, so ill-conditioned libraries give PySINDy's answers.
//
// Shapes follow PySINDy: Theta is samples x features, Y samples x targets, and coefficients
// targets x features.
#pragma once

#include <Eigen/Dense>

#include <optional>
#include <string>
#include <vector>

namespace shiftlaw::sindy {

using Eigen::MatrixXd;
using Eigen::VectorXd;

struct FitOptions {
  std::string optimizer = "stlsq"; ///< stlsq | sr3 | csr3 | lasso
  double threshold = 0.1;          ///< STLSQ, SR3: lambda
  /// STLSQ's ridge, Lasso's alpha; unset: the optimizer's default (alphaValue()).
  std::optional<double> alpha;
  double nu = 1.0; ///< SR3 relaxation
  /// SR3's and Lasso's stopping tolerance; unset: the optimizer's default (tolValue()).
  std::optional<double> tol;
  std::string thresholder = "l0"; ///< SR3: l0 | l1
  int maxIter = -1;               ///< -1: the optimizer's default (STLSQ 20, SR3 30, Lasso 1000)
  bool normalizeColumns = false;
  bool unbias = true;
  /// Per-feature multipliers of the threshold (STLSQ's cut, SR3's prox); empty: all 1. The
  /// hardware-cost regulariser puts the compiler's cost of each term here.
  VectorXd featureWeights;
  /// ConstrainedSR3 equality constraints: lhs (constraints x targets*features, "target"
  /// order: target 0's features first) and rhs.
  MatrixXd constraintLhs;
  VectorXd constraintRhs;
  /// ConstrainedSR3 inequality constraints, inequalityLhs vec(coef) <= inequalityRhs ("target"
  /// order), and coefficient bounds (targets x features; empty: none), on the law's
  /// coefficients even under normalizeColumns. The w-step is then NLopt's SLSQP (qp_step.h).
  MatrixXd inequalityLhs;
  VectorXd inequalityRhs;
  MatrixXd lowerBounds, upperBounds;
  /// The defaults follow the optimizer, as PySINDy's and scikit-learn's do: alpha 0.05 (STLSQ)
  /// or 1 (Lasso); tol 1e-5 (SR3) or 1e-4 (Lasso).
  double alphaValue() const { return alpha ? *alpha : optimizer == "lasso" ? 1.0 : 0.05; }
  double tolValue() const { return tol ? *tol : optimizer == "lasso" ? 1e-4 : 1e-5; }
  /// Quantisation-aware fitting (see qat.h): called on the support's coefficients after each
  /// STLSQ iteration; may pin coefficients (frozen) so the next ridge solve refits the rest.
};

struct FitResult {
  MatrixXd coef; ///< targets x features
  int iterations = 0;
  bool converged = true;
};

/// numpy.linalg.lstsq(a, b, rcond=None)[0]: the minimum-norm least-squares solution by SVD,
/// singular values below eps * max(rows, cols) * s_max treated as zero.
MatrixXd lstsq(const MatrixXd& a, const MatrixXd& b);
/// The same with numpy's rcond taken for a matrix of `rows` rows (for a compressed problem).
MatrixXd lstsq(const MatrixXd& a, const MatrixXd& b, long rows);
/// sklearn ridge_regression (solver cholesky): (A^T A + alpha I) w = A^T b, falling back to
/// lstsq when the factorisation fails.
VectorXd ridge(const MatrixXd& a, const VectorXd& b, double alpha);
VectorXd ridge(const MatrixXd& a, const VectorXd& b, double alpha, long rows);

FitResult fit(const MatrixXd& theta, const MatrixXd& y, const FitOptions& options);

/// Theta = Q R, kept as (R, Q^T y): the same least-squares solutions as (Theta, y), since
/// ||Theta w - y||^2 = ||R w - Q^T y||^2 + const, at features x features size.
struct Compressed {
  MatrixXd r, qty;
};
Compressed compress(const MatrixXd& theta, const MatrixXd& y);

/// One library and data set, many fits (a grid): Theta = Q R is factored once and every
/// optimizer runs on (R, Q^T y), which has the same least-squares solutions as (Theta, y)
/// (||Theta w - y||^2 = ||R w - Q^T y||^2 + const) at features x features size.
class Regression {
public:
  Regression(const MatrixXd& theta, const MatrixXd& y);
  FitResult fit(const FitOptions& options) const;

private:
  MatrixXd r_, qty_;
  VectorXd yNorm2_, lost_;
  long rows_;
};

} // namespace shiftlaw::sindy
