// PPO's action distributions: a diagonal Gaussian (state-independent log_std, or gSDE's
// state-dependent one) and a categorical, with log-probabilities, entropies and the gradients
// of a loss through both (checked against finite differences in tests/test_rl.cpp).
#pragma once

#include "trainer/rl/mlp.h"

#include <cmath>
#include <vector>

namespace shiftlaw::rl {

/// log-probabilities and entropies of actions under the policy head, and the gradients of a
/// loss through them.
struct ActionHead {
  bool discrete;
  int nAct;                  ///< action dimensions, or discrete actions
  std::vector<double> scale; ///< continuous: plant units per policy unit
  /// gSDE: logStd is a latent x nAct matrix (column-major), and each action dimension's
  /// standard deviation is sqrt(sum_i latent_i^2 exp(2 logStd_ij) + 1e-6).
  bool sde = false;
  int latent = 0;

  /// Per sample and dimension: the Gaussian's standard deviation.
  Matrix sigma(const Vector& logStd, const Matrix* features, long n) const {
    Matrix s(nAct, n);
    if (!sde) {
      for (long j = 0; j < n; ++j)
        s.col(j) = logStd.array().exp();
      return s;
    }
    Eigen::Map<const Matrix> ls(logStd.data(), latent, nAct);
    Matrix var =
        features->array().square().matrix().transpose() * (2.0f * ls.array()).exp().matrix();
    return (var.transpose().array() + 1e-6f).sqrt();
  }

  /// Samples one action per column of `out` (means or logits) into `actions` (plant units, or
  /// the index) and returns log p.
  Vector sample(const Matrix& out, const Vector& logStd, Rng& rng, Matrix& actions,
                const Matrix* features = nullptr,
                const std::vector<Matrix>* exploration = nullptr) const {
    long n = out.cols();
    Vector logp(n);
    if (discrete) {
      actions.resize(1, n);
      for (long j = 0; j < n; ++j) {
        Vector p = softmax(out.col(j));
        double r = rng.uniform(), acc = 0;
        int k = 0;
        for (; k < nAct - 1; ++k) {
          acc += p(k);
          if (r < acc) break;
        }
        actions(0, j) = static_cast<float>(k);
        logp(j) = std::log(std::max(p(k), 1e-30f));
      }
      return logp;
    }
    actions.resize(nAct, n);
    if (sde) {
      // noise = features . W_env, W_env ~ N(0, exp(logStd)) drawn by resampleExploration.
      for (long j = 0; j < n; ++j)
        actions.col(j) =
            out.col(j) + ((*exploration)[static_cast<size_t>(j)].transpose() * features->col(j));
    } else {
      for (long j = 0; j < n; ++j)
        for (int i = 0; i < nAct; ++i)
          actions(i, j) = out(i, j) + std::exp(logStd(i)) * static_cast<float>(rng.normal());
    }
    return logProb(out, logStd, actions, features);
  }

  /// gSDE: a fresh exploration matrix per environment.
  void resampleExploration(const Vector& logStd, Rng& rng, std::vector<Matrix>& w) const {
    Eigen::Map<const Matrix> ls(logStd.data(), latent, nAct);
    for (Matrix& m : w) {
      m.resize(latent, nAct);
      for (int c = 0; c < nAct; ++c)
        for (int r = 0; r < latent; ++r)
          m(r, c) = std::exp(ls(r, c)) * static_cast<float>(rng.normal());
    }
  }

  Vector logProb(const Matrix& out, const Vector& logStd, const Matrix& actions,
                 const Matrix* features = nullptr) const {
    long n = out.cols();
    Vector logp(n);
    if (discrete) {
      for (long j = 0; j < n; ++j) {
        Vector z = out.col(j);
        float m = z.maxCoeff();
        float lse = m + std::log((z.array() - m).exp().sum());
        logp(j) = z(static_cast<long>(actions(0, j))) - lse;
      }
      return logp;
    }
    const float halfLog2Pi = 0.5f * std::log(2.0f * static_cast<float>(M_PI));
    Matrix sd = sigma(logStd, features, n);
    for (long j = 0; j < n; ++j) {
      float s = 0;
      for (int i = 0; i < nAct; ++i) {
        float z = (actions(i, j) - out(i, j)) / sd(i, j);
        s += -0.5f * z * z - std::log(sd(i, j)) - halfLog2Pi;
      }
      logp(j) = s;
    }
    return logp;
  }

  Vector entropy(const Matrix& out, const Vector& logStd, const Matrix* features = nullptr) const {
    long n = out.cols();
    Vector h(n);
    if (discrete) {
      for (long j = 0; j < n; ++j) {
        Vector p = softmax(out.col(j));
        h(j) = -(p.array() * (p.array().max(1e-30f)).log()).sum();
      }
      return h;
    }
    const float c = 0.5f + 0.5f * std::log(2.0f * static_cast<float>(M_PI));
    Matrix sd = sigma(logStd, features, n);
    for (long j = 0; j < n; ++j)
      h(j) = nAct * c + sd.col(j).array().log().sum();
    return h;
  }

  /// dLoss/dout and dLoss/dlogStd for dLoss/dlogp and dLoss/dentropy (per sample).
  void backward(const Matrix& out, const Vector& logStd, const Matrix& actions, const Vector& dLogp,
                const Vector& dEntropy, Matrix& dOut, Vector& dLogStd,
                const Matrix* features = nullptr) const {
    long n = out.cols();
    dOut.resize(out.rows(), n);
    dLogStd = Vector::Zero(logStd.size());
    if (discrete) {
      for (long j = 0; j < n; ++j) {
        Vector p = softmax(out.col(j));
        Vector logP = p.array().max(1e-30f).log();
        float h = -(p.array() * logP.array()).sum();
        Vector d = -p * dLogp(j);
        d(static_cast<long>(actions(0, j))) += dLogp(j);
        // dH/dz_k = -p_k (log p_k + H)
        d.array() += dEntropy(j) * (-p.array() * (logP.array() + h));
        dOut.col(j) = d;
      }
      return;
    }
    Matrix sd = sigma(logStd, features, n);
    // dLoss/dsigma per sample and dimension: log p gives (diff^2 / sigma^3 - 1 / sigma), the
    // entropy 1 / sigma.
    Matrix dSigma(nAct, n);
    for (long j = 0; j < n; ++j)
      for (int i = 0; i < nAct; ++i) {
        float s = sd(i, j), diff = actions(i, j) - out(i, j);
        dOut(i, j) = dLogp(j) * diff / (s * s);
        dSigma(i, j) = dLogp(j) * (diff * diff / (s * s * s) - 1 / s) + dEntropy(j) / s;
      }
    if (!sde) {
      // sigma = exp(logStd): dsigma/dlogStd = sigma.
      dLogStd = (dSigma.array() * sd.array()).rowwise().sum();
      return;
    }
    // sigma_j = sqrt(sum_i f_i^2 e^{2 s_ij} + 1e-6): dsigma_j/ds_ij = f_i^2 e^{2 s_ij} / sigma_j.
    Eigen::Map<const Matrix> ls(logStd.data(), latent, nAct);
    Matrix e2 = (2.0f * ls.array()).exp();
    Matrix g =
        features->array().square().matrix() * (dSigma.array() / sd.array()).matrix().transpose();
    Eigen::Map<Matrix>(dLogStd.data(), latent, nAct) = g.array() * e2.array();
  }

  static Vector softmax(const Vector& z) {
    Vector e = (z.array() - z.maxCoeff()).exp();
    return e / e.sum();
  }
};

} // namespace shiftlaw::rl
