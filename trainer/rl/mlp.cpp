#include "trainer/rl/mlp.h"

#include "support/diagnostics.h"
#include "trainer/rl/fork_join.h"

#include <fmt/format.h>

#include <atomic>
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
  act_.resize(static_cast<size_t>(layers() + 1));
  delta_.resize(static_cast<size_t>(layers()));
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

/// out = activation(out + bias), in one pass over out, a column at a time (Eigen's colwise
/// broadcast does not vectorise the fused expression).
void addBiasAndActivate(Activation a, bool hidden, Eigen::Map<const Vector> bias, Matrix& out) {
  const Activation f = hidden ? a : Activation::Identity;
  for (Eigen::Index j = 0; j < out.cols(); ++j) {
    auto z = out.col(j).array() + bias.array();
    switch (f) {
    case Activation::Identity:
      out.col(j) = z;
      break;
    case Activation::ReLU:
      out.col(j) = z.max(0.0f);
      break;
    case Activation::Tanh:
      out.col(j) = z.tanh();
      break;
    }
  }
}

/// dLoss/dpre from dLoss/dpost, given post (ReLU's mask post > 0 is pre > 0).
void activationBackward(Activation a, const Matrix& post, Matrix& d) {
  switch (a) {
  case Activation::Tanh:
    d.array() *= 1.0f - post.array().square();
    break;
  case Activation::ReLU:
    d.array() *= (post.array() > 0.0f).cast<float>();
    break;
  case Activation::Identity:
    break;
  }
}

std::atomic<uint64_t> flopsDone{0};

/// Counts the product out(rows x cols) += lhs(rows x depth) * rhs(depth x cols).
void countProduct(long rows, long depth, long cols) {
  flopsDone.fetch_add(2 * static_cast<uint64_t>(rows) * static_cast<uint64_t>(depth) *
                          static_cast<uint64_t>(cols),
                      std::memory_order_relaxed);
}

/// Below this many multiply-adds, handing one of two products to the helper costs more than
/// it saves.
constexpr long kForkMacs = 1L << 20;

} // namespace

uint64_t Mlp::productFlops() {
  return flopsDone.load(std::memory_order_relaxed);
}

const Matrix& Mlp::forward(const Matrix& x) {
  act_[0] = x;
  for (int l = 0; l < layers(); ++l) {
    Matrix& out = act_[static_cast<size_t>(l + 1)];
    out.noalias() = weight(l) * act_[static_cast<size_t>(l)];
    countProduct(dims_[l + 1], dims_[l], x.cols());
    addBiasAndActivate(shape_.activation, l < layers() - 1, bias(l), out);
  }
  return act_.back();
}

void Mlp::backwardImpl(const Matrix& dOut, bool params, bool input, ForkJoin* fj) {
  const int top = layers() - 1;
  delta_[static_cast<size_t>(top)] = dOut;
  for (int l = top; l >= 0; --l) {
    const Matrix& d = delta_[static_cast<size_t>(l)];
    const Matrix& in = act_[static_cast<size_t>(l)];
    auto weightGradient = [&] {
      weightMut(l, grads).noalias() += d * in.transpose();
      countProduct(dims_[l + 1], d.cols(), dims_[l]);
      biasMut(l, grads) += d.rowwise().sum();
    };
    // What layer l passes down: to layer l - 1's pre-activation, or to the input.
    auto passDown = [&] {
      Matrix& below = l > 0 ? delta_[static_cast<size_t>(l - 1)] : inputGrad_;
      below.noalias() = weight(l).transpose() * d;
      countProduct(dims_[l], dims_[l + 1], d.cols());
      if (l > 0) activationBackward(shape_.activation, in, below);
    };
    const bool down = l > 0 || input;
    const long macs = static_cast<long>(dims_[l]) * dims_[l + 1] * d.cols();
    if (params && down && fj && macs >= kForkMacs) {
      fj->both(weightGradient, passDown);
    } else {
      if (params) weightGradient();
      if (down) passDown();
    }
  }
}

const Matrix& Mlp::backward(const Matrix& dOut) {
  backwardImpl(dOut, true, true, nullptr);
  return inputGrad_;
}

void Mlp::backwardParams(const Matrix& dOut, ForkJoin* fj) {
  backwardImpl(dOut, true, false, fj);
}

const Matrix& Mlp::inputGradient(const Matrix& dOut) {
  backwardImpl(dOut, false, true, nullptr);
  return inputGrad_;
}

const Matrix& Mlp::predict(const Matrix& x, Scratch& s) const {
  s.layer.resize(static_cast<size_t>(layers()));
  const Matrix* in = &x;
  for (int l = 0; l < layers(); ++l) {
    Matrix& out = s.layer[static_cast<size_t>(l)];
    out.noalias() = weight(l) * *in;
    countProduct(dims_[l + 1], dims_[l], x.cols());
    addBiasAndActivate(shape_.activation, l < layers() - 1, bias(l), out);
    in = &out;
  }
  return s.layer.back();
}

Matrix Mlp::predict(const Matrix& x) const {
  Scratch s;
  return predict(x, s);
}

} // namespace shiftlaw::rl
