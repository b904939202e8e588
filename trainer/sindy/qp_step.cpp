#include "trainer/sindy/qp_step.h"

#include "support/diagnostics.h"

#include <fmt/format.h>
#include <nlopt.hpp>

#include <algorithm>
#include <limits>

namespace shiftlaw::sindy {

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

struct Problem {
  const MatrixXd& h;
  const MatrixXd& g;
  long nf, nt;
};

/// vec in "target" order: index t * nf + f (the constraint rows' layout).
Eigen::Map<const MatrixXd> asMatrix(const double* x, long nf, long nt) {
  return Eigen::Map<const MatrixXd>(x, nf, nt); // column t holds target t's features
}

double objective(unsigned, const double* x, double* grad, void* data) {
  const auto& p = *static_cast<const Problem*>(data);
  auto w = asMatrix(x, p.nf, p.nt);
  MatrixXd hw = p.h * w;
  if (grad) Eigen::Map<MatrixXd>(grad, p.nf, p.nt) = hw - p.g;
  return 0.5 * (w.array() * hw.array()).sum() - (w.array() * p.g.array()).sum();
}

struct Linear {
  const MatrixXd& lhs;
  const VectorXd& rhs;
};

/// result = lhs x - rhs (<= 0 or == 0), gradient rows = lhs.
void linear(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  const auto& c = *static_cast<const Linear*>(data);
  Eigen::Map<VectorXd>(result, m) = c.lhs * Eigen::Map<const VectorXd>(x, n) - c.rhs;
  if (grad) // NLopt wants grad[i * n + j] = d result_i / d x_j: row-major
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(grad, m, n) =
        c.lhs;
}

} // namespace

MatrixXd solveQpStep(const MatrixXd& h, const MatrixXd& g, const QpConstraints& c,
                     const MatrixXd& start) {
  const long nf = g.rows(), nt = g.cols(), n = nf * nt;
  Problem p{h, g, nf, nt};
  nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(n));
  opt.set_min_objective(objective, &p);
  std::vector<double> x(start.data(), start.data() + n);
  if (c.lower.size()) {
    std::vector<double> lo(static_cast<size_t>(n)), hi(static_cast<size_t>(n));
    for (long t = 0; t < nt; ++t)
      for (long f = 0; f < nf; ++f) {
        auto k = static_cast<size_t>(t * nf + f);
        lo[k] = c.lower(t, f), hi[k] = c.upper(t, f);
        if (lo[k] > hi[k])
          userError(nullptr, {}, "E-usage",
                    fmt::format("coefficient bound [{}, {}] is empty", lo[k], hi[k]));
        x[k] = std::clamp(x[k], lo[k], hi[k]);
      }
    opt.set_lower_bounds(lo);
    opt.set_upper_bounds(hi);
  }
  Linear eq{c.eqLhs, c.eqRhs}, in{c.inLhs, c.inRhs};
  if (c.eqLhs.rows() > 0)
    opt.add_equality_mconstraint(linear, &eq,
                                 std::vector<double>(static_cast<size_t>(c.eqLhs.rows()), 1e-10));
  if (c.inLhs.rows() > 0)
    opt.add_inequality_mconstraint(linear, &in,
                                   std::vector<double>(static_cast<size_t>(c.inLhs.rows()), 1e-10));
  opt.set_xtol_rel(1e-12);
  opt.set_ftol_rel(1e-15);
  opt.set_maxeval(2000);
  double value = 0;
  try {
    opt.optimize(x, value);
  } catch (const nlopt::roundoff_limited&) {
    // At the precision limit: x is as good as doubles allow.
  } catch (const std::exception& e) {
    userError(nullptr, {}, "E-fit", fmt::format("constrained SR3 step (SLSQP): {}", e.what()));
  }
  MatrixXd w = Eigen::Map<const MatrixXd>(x.data(), nf, nt);
  // Infeasible constraints: SLSQP ends without meeting them; say so rather than return it.
  auto violation = [&](const MatrixXd& lhs, const VectorXd& rhs, bool equality) {
    if (lhs.rows() == 0) return 0.0;
    VectorXd r = lhs * Eigen::Map<const VectorXd>(x.data(), n) - rhs;
    return equality ? r.cwiseAbs().maxCoeff() : std::max(0.0, r.maxCoeff());
  };
  double worst = std::max(violation(c.eqLhs, c.eqRhs, true), violation(c.inLhs, c.inRhs, false));
  double scale = 1 + std::max(c.eqRhs.size() ? c.eqRhs.cwiseAbs().maxCoeff() : 0.0,
                              c.inRhs.size() ? c.inRhs.cwiseAbs().maxCoeff() : 0.0);
  if (worst > 1e-6 * scale)
    userError(
        nullptr, {}, "E-fit",
        fmt::format("the coefficient constraints cannot all hold (violated by {:.3g})", worst));
  return w;
}

} // namespace shiftlaw::sindy
