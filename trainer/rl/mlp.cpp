#include "trainer/rl/mlp.h"

#include "support/diagnostics.h"

#include <fmt/format.h>

#include <cmath>

namespace shiftlaw::rl {

Activation parseActivation(const std::string& name) {
  if (name == "tanh") return Activation::Tanh;
  if (name == "relu") return Activation::ReLU;
  if (name == "identity") return Activation::Identity;
  userError(nullptr, {}, "E-usage",
            fmt::format("unknown activation '{}' (tanh, relu or identity)", name));
}

const char* activationName(Activation a) {
  switch (a) {
  case Activation::Tanh:
    return "tanh";
  case Activation::ReLU:
    return "relu";
  case Activation::Identity:
    return "identity";
  }
  return "identity";
}

Mlp::Mlp(MlpShape shape) : shape_(std::move(shape)) {
  dims_.push_back(shape_.inputs);
  for (int h : shape_.hidden)
    dims_.push_back(h);
  dims_.push_back(shape_.outputs);
  long n = 0;
  for (int l = 0; l < layers(); ++l) {
    offset_.push_back(n);
    n += static_cast<long>(dims_[l + 1]) * dims_[l] + dims_[l + 1];
  }
  params = Vector::Zero(n);
  grads = Vector::Zero(n);
  pre_.resize(layers());
  post_.resize(layers() + 1);
}

Eigen::Map<const Matrix> Mlp::weight(int l) const {
  return {params.data() + offset_[l], dims_[l + 1], dims_[l]};
}
Eigen::Map<const Vector> Mlp::bias(int l) const {
  return {params.data() + offset_[l] + static_cast<long>(dims_[l + 1]) * dims_[l], dims_[l + 1]};
}
Eigen::Map<Matrix> Mlp::weightMut(int l, Vector& store) {
  return {store.data() + offset_[l], dims_[l + 1], dims_[l]};
}
Eigen::Map<Vector> Mlp::biasMut(int l, Vector& store) {
  return {store.data() + offset_[l] + static_cast<long>(dims_[l + 1]) * dims_[l], dims_[l + 1]};
}

void Mlp::initPyTorch(Rng& rng) {
  for (int l = 0; l < layers(); ++l) {
    float bound = 1.0f / std::sqrt(static_cast<float>(dims_[l]));
    auto w = weightMut(l, params);
    for (long j = 0; j < w.cols(); ++j)
      for (long i = 0; i < w.rows(); ++i)
        w(i, j) = static_cast<float>(rng.uniform(-bound, bound));
    auto b = biasMut(l, params);
    for (long i = 0; i < b.size(); ++i)
      b(i) = static_cast<float>(rng.uniform(-bound, bound));
  }
}

void Mlp::initOrthogonal(Rng& rng, float hiddenGain, float outputGain) {
  for (int l = 0; l < layers(); ++l) {
    int rows = dims_[l + 1], cols = dims_[l];
    // Q of the QR of a Gaussian matrix (the taller orientation), signs fixed by R's diagonal.
    int tall = std::max(rows, cols), wide = std::min(rows, cols);
    Eigen::MatrixXd g(tall, wide);
    for (long j = 0; j < g.cols(); ++j)
      for (long i = 0; i < g.rows(); ++i)
        g(i, j) = rng.normal();
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(g);
    Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(tall, wide);
    Eigen::MatrixXd r = qr.matrixQR().topRows(wide).triangularView<Eigen::Upper>();
    for (int k = 0; k < wide; ++k)
      if (r(k, k) < 0) q.col(k) *= -1;
    Eigen::MatrixXd w = rows >= cols ? q : Eigen::MatrixXd(q.transpose());
    float gain = l == layers() - 1 ? outputGain : hiddenGain;
    weightMut(l, params) = (gain * w).cast<float>();
    biasMut(l, params).setZero();
  }
}

namespace {

void activate(Activation a, Matrix& m) {
  switch (a) {
  case Activation::Tanh:
    m = m.array().tanh();
    break;
  case Activation::ReLU:
    m = m.cwiseMax(0.0f);
    break;
  case Activation::Identity:
    break;
  }
}

/// dLoss/dpre from dLoss/dpost, given pre and post.
void activateBackward(Activation a, const Matrix& pre, const Matrix& post, Matrix& d) {
  switch (a) {
  case Activation::Tanh:
    d.array() *= 1.0f - post.array().square();
    break;
  case Activation::ReLU:
    d.array() *= (pre.array() > 0.0f).cast<float>();
    break;
  case Activation::Identity:
    break;
  }
}

} // namespace

const Matrix& Mlp::forward(const Matrix& x) {
  post_[0] = x;
  for (int l = 0; l < layers(); ++l) {
    pre_[l].noalias() = weight(l) * post_[l];
    pre_[l].colwise() += bias(l);
    post_[l + 1] = pre_[l];
    if (l < layers() - 1) activate(shape_.activation, post_[l + 1]);
  }
  return post_[layers()];
}

Matrix Mlp::backward(const Matrix& dOut) {
  Matrix d = dOut;
  for (int l = layers() - 1; l >= 0; --l) {
    if (l < layers() - 1) activateBackward(shape_.activation, pre_[l], post_[l + 1], d);
    weightMut(l, grads).noalias() += d * post_[l].transpose();
    biasMut(l, grads) += d.rowwise().sum();
    Matrix prev;
    prev.noalias() = weight(l).transpose() * d;
    d.swap(prev);
  }
  return d;
}

Matrix Mlp::predict(const Matrix& x) const {
  Matrix h = x;
  for (int l = 0; l < layers(); ++l) {
    Matrix z;
    z.noalias() = weight(l) * h;
    z.colwise() += bias(l);
    if (l < layers() - 1) activate(shape_.activation, z);
    h.swap(z);
  }
  return h;
}

} // namespace shiftlaw::rl
