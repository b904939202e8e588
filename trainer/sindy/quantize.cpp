#include "trainer/sindy/quantize.h"

namespace shiftlaw::sindy {

MatrixXd quantizeAll(const MatrixXd& coef, const Quantizer& q) {
  MatrixXd out = coef;
  for (long t = 0; t < out.rows(); ++t)
    for (long f = 0; f < out.cols(); ++f)
      out(t, f) = out(t, f) == 0 ? 0 : q(out(t, f));
  return out;
}

MatrixXd qatRefit(const MatrixXd& theta, const MatrixXd& y, const MatrixXd& coef,
                  const Quantizer& q) {
  MatrixXd out = MatrixXd::Zero(coef.rows(), coef.cols());
  for (long t = 0; t < coef.rows(); ++t) {
    std::vector<long> free;
    for (long f = 0; f < coef.cols(); ++f)
      if (coef(t, f) != 0) free.push_back(f);
    VectorXd residual = y.col(t);
    while (!free.empty()) {
      MatrixXd a(theta.rows(), static_cast<long>(free.size()));
      for (size_t k = 0; k < free.size(); ++k)
        a.col(static_cast<long>(k)) = theta.col(free[k]);
      VectorXd c = lstsq(a, residual);
      Eigen::Index pick = 0;
      c.cwiseAbs().maxCoeff(&pick);
      long f = free[static_cast<size_t>(pick)];
      double v = q(c(pick));
      out(t, f) = v;
      residual -= v * theta.col(f);
      free.erase(free.begin() + pick);
    }
  }
  return out;
}

} // namespace shiftlaw::sindy
