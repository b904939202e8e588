// The tanh-squashed Gaussian actor SAC uses (SB3's SquashedDiagGaussianDistribution), with the
// reparameterised sample and the gradients of log-probability through it.
//
// The actor network outputs [mean; log_std] (log_std clamped to [-20, 2]). A sample is
// a = tanh(mean + std * eps) with eps ~ N(0, 1), and
//   log p(a) = sum_i (-eps_i^2 / 2 - log_std_i - log(2 pi) / 2) - sum_i log(1 - a_i^2 + 1e-6).
// With the reparameterisation, the Gaussian term's only dependence on the parameters is
// -log_std (the eps^2 part cancels between mean and the sample), which is what backward uses.
#pragma once

#include "trainer/rl/mlp.h"

#include <cmath>

namespace shiftlaw::rl {

struct SquashedSample {
  Matrix eps, stdev, a;                                       ///< nAct x B
  Vector logp;                                                ///< B
  Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic> clamped; ///< log_std outside the clamp
};

/// The sample for given standard-normal noise `eps` (nAct x B).
inline SquashedSample squashedFromNoise(const Matrix& out, int nAct, const Matrix& eps) {
  SquashedSample s;
  Matrix logStd = out.bottomRows(nAct);
  s.clamped = (logStd.array() < -20.0f) || (logStd.array() > 2.0f);
  logStd = logStd.cwiseMax(-20.0f).cwiseMin(2.0f);
  s.stdev = logStd.array().exp();
  s.eps = eps;
  Matrix u = out.topRows(nAct) + s.stdev.cwiseProduct(s.eps);
  s.a = u.array().tanh();
  const float halfLog2Pi = 0.5f * std::log(2.0f * static_cast<float>(M_PI));
  s.logp =
      (-0.5f * s.eps.array().square() - logStd.array() - halfLog2Pi).colwise().sum().transpose();
  s.logp -= (1.0f - s.a.array().square() + 1e-6f).log().colwise().sum().matrix().transpose();
  return s;
}

/// rows x cols standard-normal draws, column by column.
inline Matrix standardNormal(long rows, long cols, Rng& rng) {
  Matrix eps(rows, cols);
  for (long j = 0; j < cols; ++j)
    for (long i = 0; i < rows; ++i)
      eps(i, j) = static_cast<float>(rng.normal());
  return eps;
}

inline SquashedSample sampleSquashed(const Matrix& out, int nAct, Rng& rng) {
  return squashedFromNoise(out, nAct, standardNormal(nAct, out.cols(), rng));
}

/// dLoss/d[mean; log_std] for a loss that depends on the sample through dLoss/da and on
/// log p through dLoss/dlogp (per sample).
inline Matrix squashedBackward(const SquashedSample& s, const Matrix& dA, const Vector& dLogp) {
  int nAct = static_cast<int>(s.a.rows());
  Matrix d(2 * nAct, s.a.cols());
  // log p depends on a through -log(1 - a^2 + 1e-6): d/da = 2a / (1 - a^2 + 1e-6).
  Matrix dAtotal = dA;
  dAtotal.array() += (2.0f * s.a.array() / (1.0f - s.a.array().square() + 1e-6f)).rowwise() *
                     dLogp.transpose().array();
  Matrix dU = dAtotal.array() * (1.0f - s.a.array().square());
  d.topRows(nAct) = dU;
  Matrix dLogStd = dU.array() * s.stdev.array() * s.eps.array();
  dLogStd.array().rowwise() -= dLogp.transpose().array();
  dLogStd = s.clamped.select(Matrix::Zero(nAct, s.a.cols()), dLogStd);
  d.bottomRows(nAct) = dLogStd;
  return d;
}

} // namespace shiftlaw::rl
