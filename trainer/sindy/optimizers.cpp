#include "trainer/sindy/optimizers.h"

#include "support/diagnostics.h"
#include "trainer/sindy/qp_step.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

namespace shiftlaw::sindy {

MatrixXd lstsq(const MatrixXd& a, const MatrixXd& b) {
  return lstsq(a, b, a.rows());
}

MatrixXd lstsq(const MatrixXd& a, const MatrixXd& b, long rows) {
  Eigen::BDCSVD<MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
  double rcond =
      std::numeric_limits<double>::epsilon() * static_cast<double>(std::max(rows, a.cols()));
  svd.setThreshold(rcond);
  return svd.solve(b);
}

VectorXd ridge(const MatrixXd& a, const VectorXd& b, double alpha) {
  return ridge(a, b, alpha, a.rows());
}

VectorXd ridge(const MatrixXd& a, const VectorXd& b, double alpha, long rows) {
  MatrixXd h = a.transpose() * a;
  h.diagonal().array() += alpha;
  Eigen::LLT<MatrixXd> llt(h);
  if (llt.info() == Eigen::Success) return llt.solve(a.transpose() * b);
  return lstsq(a, b, rows);
}

namespace {

using Mask = Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic>;

double weight(const FitOptions& o, long feature) {
  return o.featureWeights.size() ? o.featureWeights(feature) : 1.0;
}

MatrixXd columns(const MatrixXd& x, const std::vector<long>& cols) {
  MatrixXd out(x.rows(), static_cast<long>(cols.size()));
  for (size_t k = 0; k < cols.size(); ++k)
    out.col(static_cast<long>(k)) = x.col(cols[k]);
  return out;
}

std::vector<long> support(const Mask& ind, long target) {
  std::vector<long> s;
  for (long f = 0; f < ind.cols(); ++f)
    if (ind(target, f)) s.push_back(f);
  return s;
}

/// The problem after compressing Theta = Q R: every optimizer below runs on (R, Q^T y), which
/// has the same least-squares geometry as (Theta, y) with `rows` samples; `lost` is
/// ||y||^2 - ||Q^T y||^2 per target (the part of y no coefficient can reach).
struct Problem {
  MatrixXd x, y;
  long rows;
  VectorXd lost, yNorm2;
};

FitResult stlsq(const Problem& p, const FitOptions& o, const MatrixXd& guess) {
  const MatrixXd &x = p.x, &y = p.y;
  const long nTargets = y.cols(), nFeatures = x.cols();
  int maxIter = o.maxIter < 0 ? 20 : o.maxIter;
  Mask ind = Mask::Constant(nTargets, nFeatures, true);
  const long selected = ind.count();
  MatrixXd previous = guess, coef = guess;
  FitResult r;
  r.converged = false;
  for (int k = 0; k < maxIter; ++k) {
    if (ind.count() == 0) break;
    coef = MatrixXd::Zero(nTargets, nFeatures);
    for (long t = 0; t < nTargets; ++t) {
      std::vector<long> s = support(ind, t);
      if (s.empty()) continue;
      VectorXd c = ridge(columns(x, s), y.col(t), o.alphaValue(), p.rows);
      for (size_t j = 0; j < s.size(); ++j)
        if (std::abs(c(static_cast<long>(j))) >= o.threshold * weight(o, s[j]))
          coef(t, s[j]) = c(static_cast<long>(j));
      for (long f = 0; f < nFeatures; ++f)
        ind(t, f) = coef(t, f) != 0;
    }
    r.iterations = k + 1;
    bool same = true;
    for (long t = 0; t < nTargets && same; ++t)
      for (long f = 0; f < nFeatures && same; ++f)
        same = (coef(t, f) != 0) == (previous(t, f) != 0);
    previous = coef;
    if (ind.count() == selected || same) {
      r.converged = true;
      break;
    }
  }
  r.coef = coef;
  return r;
}

/// w is features x targets; feature f's threshold is threshold * weight f.
MatrixXd prox(const MatrixXd& w, double threshold, const FitOptions& o) {
  MatrixXd t(w.rows(), w.cols());
  for (long f = 0; f < w.rows(); ++f)
    t.row(f).setConstant(threshold * weight(o, f));
  if (o.thresholder == "l0") return (w.array().abs() > t.array()).select(w, 0.0);
  return w.array().sign() * (w.array().abs() - t.array()).max(0.0);
}

FitResult sr3(const Problem& p, const FitOptions& o, const MatrixXd& guess) {
  const MatrixXd &x = p.x, &y = p.y;
  const long nTargets = y.cols(), nFeatures = x.cols();
  int maxIter = o.maxIter < 0 ? 30 : o.maxIter;
  MatrixXd h = x.transpose() * x;
  h.diagonal().array() += 1.0 / o.nu;
  MatrixXd xty = x.transpose() * y; // features x targets
  MatrixXd u = guess.transpose(), w = u;
  bool constrained = o.optimizer == "csr3" && o.constraintLhs.rows() > 0;
  QpConstraints qp;
  if (o.optimizer == "csr3" && (o.inequalityLhs.rows() > 0 || o.lowerBounds.size() > 0)) {
    qp = {o.constraintLhs, o.inequalityLhs, o.constraintRhs,
          o.inequalityRhs, o.lowerBounds,   o.upperBounds};
    if (qp.inLhs.rows() > 0 && qp.inLhs.cols() != nTargets * nFeatures)
      userError(nullptr, {}, "E-usage",
                fmt::format("inequality constraints have {} columns; targets x features is {}",
                            qp.inLhs.cols(), nTargets * nFeatures));
    constrained = false; // the QP step takes the equalities too
  }
  MatrixXd cFeatureOrder;
  MatrixXd hInv;
  if (constrained) {
    if (o.constraintLhs.cols() != nTargets * nFeatures)
      userError(nullptr, {}, "E-usage",
                fmt::format("constraints have {} columns; targets x features is {}",
                            o.constraintLhs.cols(), nTargets * nFeatures));
    // "target" order (target-major) to the feature-major order of vec(w) used below.
    cFeatureOrder.resize(o.constraintLhs.rows(), nTargets * nFeatures);
    for (long c = 0; c < o.constraintLhs.rows(); ++c)
      for (long t = 0; t < nTargets; ++t)
        for (long f = 0; f < nFeatures; ++f)
          cFeatureOrder(c, f * nTargets + t) = o.constraintLhs(c, t * nFeatures + f);
    hInv = h.inverse();
  }
  Eigen::LLT<MatrixXd> llt(h);
  FitResult r;
  r.converged = false;
  for (int k = 0; k < maxIter; ++k) {
    MatrixXd g = xty + u / o.nu;
    if (!qp.empty()) {
      w = solveQpStep(h, g, qp, w);
    } else if (!constrained) {
      w = llt.solve(g);
    } else {
      // KKT: w = (H^-1 kron I)(g + C^T lambda) with C vec(w) = d; vec is feature-major
      // (index f * nTargets + t), as PySINDy flattens.
      auto vec = [&](const MatrixXd& m) {
        VectorXd v(nFeatures * nTargets);
        for (long f = 0; f < nFeatures; ++f)
          for (long t = 0; t < nTargets; ++t)
            v(f * nTargets + t) = m(f, t);
        return v;
      };
      auto applyHInv = [&](const VectorXd& v) { // (H^-1 kron I) v
        VectorXd out(v.size());
        for (long t = 0; t < nTargets; ++t) {
          VectorXd col(nFeatures);
          for (long f = 0; f < nFeatures; ++f)
            col(f) = v(f * nTargets + t);
          VectorXd res = hInv * col;
          for (long f = 0; f < nFeatures; ++f)
            out(f * nTargets + t) = res(f);
        }
        return out;
      };
      const MatrixXd& c = cFeatureOrder;
      VectorXd gv = vec(g);
      MatrixXd cHc(c.rows(), c.rows());
      MatrixXd hct(c.cols(), c.rows());
      for (long i = 0; i < c.rows(); ++i)
        hct.col(i) = applyHInv(c.row(i).transpose());
      cHc = c * hct;
      VectorXd lambda = cHc.inverse() * (o.constraintRhs - c * applyHInv(gv));
      VectorXd wv = applyHInv(gv + c.transpose() * lambda);
      for (long f = 0; f < nFeatures; ++f)
        for (long t = 0; t < nTargets; ++t)
          w(f, t) = wv(f * nTargets + t);
    }
    MatrixXd next = prox(w, o.threshold, o);
    double change = (next - u).norm() / o.nu;
    u = next;
    r.iterations = k + 1;
    if (change < o.tolValue()) {
      r.converged = true;
      break;
    }
  }
  r.coef = u.transpose();
  return r;
}

/// scikit-learn's Lasso: (1 / (2 n)) ||y - Xw||^2 + alpha ||w||_1, cyclic coordinate descent,
/// stopped by the duality gap (tol scaled by ||y||^2 / n as sklearn does).
FitResult lasso(const Problem& p, const FitOptions& o) {
  const MatrixXd &x = p.x, &y = p.y;
  const long n = p.rows, nFeatures = x.cols();
  int maxIter = o.maxIter < 0 ? 1000 : o.maxIter;
  FitResult r;
  r.coef = MatrixXd::Zero(y.cols(), nFeatures);
  VectorXd colNorm2 = x.colwise().squaredNorm();
  for (long t = 0; t < y.cols(); ++t) {
    VectorXd w = VectorXd::Zero(nFeatures), resid = y.col(t);
    double alphaN = o.alphaValue() * static_cast<double>(n);
    double tol = o.tolValue() * p.yNorm2(t);
    bool converged = false;
    int it = 0;
    for (; it < maxIter && !converged; ++it) {
      double maxDelta = 0, maxW = 0;
      for (long j = 0; j < nFeatures; ++j) {
        if (colNorm2(j) == 0) continue;
        double old = w(j);
        if (old != 0) resid += old * x.col(j);
        double rho = x.col(j).dot(resid);
        double nw = (rho > 0 ? 1 : -1) * std::max(std::abs(rho) - alphaN, 0.0) / colNorm2(j);
        w(j) = nw;
        if (nw != 0) resid -= nw * x.col(j);
        maxDelta = std::max(maxDelta, std::abs(nw - old));
        maxW = std::max(maxW, std::abs(nw));
      }
      if (maxW == 0 || maxDelta / maxW < 1e-4 || it == maxIter - 1) {
        // Duality gap, as sklearn computes it.
        VectorXd xtr = x.transpose() * resid;
        double dualNormXtr = xtr.cwiseAbs().maxCoeff();
        double rNorm2 = resid.squaredNorm() + p.lost(t), wNorm1 = w.cwiseAbs().sum();
        double constant;
        double gap;
        if (dualNormXtr > alphaN) {
          constant = alphaN / dualNormXtr;
          gap = 0.5 * (rNorm2 + rNorm2 * constant * constant);
        } else {
          constant = 1;
          gap = rNorm2;
        }
        gap += alphaN * wNorm1 - constant * (resid.dot(y.col(t)) + p.lost(t));
        if (gap < tol) converged = true;
      }
    }
    r.coef.row(t) = w.transpose();
    r.iterations = std::max(r.iterations, it);
    r.converged = r.converged && converged;
  }
  return r;
}

} // namespace

Compressed compress(const MatrixXd& theta, const MatrixXd& y) {
  Eigen::HouseholderQR<MatrixXd> qr(theta);
  long k = std::min(theta.rows(), theta.cols());
  MatrixXd qty = qr.householderQ().transpose() * y;
  return {qr.matrixQR().topRows(k).triangularView<Eigen::Upper>(), qty.topRows(k)};
}

Regression::Regression(const MatrixXd& theta, const MatrixXd& y) : rows_(theta.rows()) {
  if (theta.rows() != y.rows())
    userError(nullptr, {}, "E-usage",
              fmt::format("{} library rows but {} target rows", theta.rows(), y.rows()));
  // Theta = Q R once; every solve below is on R (features x features), not on the samples.
  Compressed c = compress(theta, y);
  r_ = std::move(c.r);
  qty_ = std::move(c.qty);
  yNorm2_ = y.colwise().squaredNorm().transpose();
  lost_ = yNorm2_ - qty_.colwise().squaredNorm().transpose();
}

FitResult Regression::fit(const FitOptions& o) const {
  Problem p{r_, qty_, rows_, lost_, yNorm2_};
  VectorXd reg = VectorXd::Ones(r_.cols());
  FitOptions scaled = o;
  if (o.normalizeColumns) {
    reg = r_.colwise().norm().cwiseInverse().transpose(); // ||Theta_j|| = ||R_j||
    p.x = r_ * reg.asDiagonal();
    // Bounds and inequalities hold for the law's coefficients c = u reg, not for u.
    const long nf = r_.cols();
    for (long t = 0; t < scaled.lowerBounds.rows(); ++t)
      for (long f = 0; f < nf; ++f) {
        scaled.lowerBounds(t, f) /= reg(f);
        scaled.upperBounds(t, f) /= reg(f);
      }
    for (long k = 0; k < scaled.inequalityLhs.cols(); ++k)
      scaled.inequalityLhs.col(k) *= reg(k % nf);
  }
  const FitOptions& so = scaled;
  FitResult r;
  if (o.optimizer == "lasso") {
    r = lasso(p, o);
  } else {
    MatrixXd guess = lstsq(p.x, p.y, rows_).transpose(); // targets x features
    if (o.optimizer == "stlsq")
      r = stlsq(p, o, guess);
    else if (o.optimizer == "sr3" || o.optimizer == "csr3")
      r = sr3(p, so, guess);
    else
      userError(nullptr, {}, "E-usage",
                fmt::format("unknown --optimizer '{}' (stlsq, sr3, csr3 or lasso)", o.optimizer));
  }
  if (o.normalizeColumns) r.coef = r.coef * reg.asDiagonal();
  bool unbias =
      o.unbias &&
      !(o.optimizer == "csr3" &&
        (o.constraintLhs.rows() > 0 || o.inequalityLhs.rows() > 0 || o.lowerBounds.size() > 0));
  if (unbias) {
    for (long t = 0; t < r.coef.rows(); ++t) {
      std::vector<long> s;
      for (long f = 0; f < r.coef.cols(); ++f)
        if (std::abs(r.coef(t, f)) > 1e-14) s.push_back(f);
      r.coef.row(t).setZero();
      if (s.empty()) continue;
      VectorXd c = lstsq(columns(r_, s), qty_.col(t), rows_);
      for (size_t j = 0; j < s.size(); ++j)
        r.coef(t, s[j]) = c(static_cast<long>(j));
    }
  } else {
    r.coef = (r.coef.array().abs() > 1e-14).select(r.coef, 0.0);
  }
  return r;
}

FitResult fit(const MatrixXd& theta, const MatrixXd& y, const FitOptions& o) {
  return Regression(theta, y).fit(o);
}

} // namespace shiftlaw::sindy
