// A multilayer perceptron on Eigen, batch in columns, with its own backward pass.
//
// All parameters live in one contiguous vector (layer by layer: W column-major, then b), and so
// do their gradients: Adam, gradient clipping, Polyak averaging and saving work on plain
// vectors. The large products are Eigen's GEMM on column-major maps, which the project builds
// with EIGEN_STACK_ALLOCATION_LIMIT raised so that its packing buffers live on the stack
// (CMakeLists.txt says why). Initialisations follow PyTorch (SAC, TD3) and SB3's orthogonal scheme
// (PPO).
#pragma once

#include "trainer/rl/rng.h"

#include <Eigen/Dense>

#include <cstdint>
#include <string>
#include <vector>

namespace shiftlaw::rl {

using Matrix = Eigen::MatrixXf; ///< column j is sample j
using Vector = Eigen::VectorXf;

enum class Activation { Identity, Tanh, ReLU };
Activation parseActivation(const std::string& name);
const char* activationName(Activation a);

struct MlpShape {
  int inputs = 0;
  std::vector<int> hidden; ///< widths of the hidden layers
  int outputs = 0;
  Activation activation = Activation::ReLU; ///< after every hidden layer; the output is linear
};

class ForkJoin;

class Mlp {
public:
  Mlp() = default;
  explicit Mlp(MlpShape shape);

  const MlpShape& shape() const { return shape_; }
  int layers() const { return static_cast<int>(dims_.size()) - 1; }

  /// PyTorch's nn.Linear default: W and b uniform in +-1/sqrt(fan_in).
  void initPyTorch(Rng& rng);
  /// SB3's ActorCriticPolicy: orthogonal W with gain `hiddenGain` (hidden layers) and
  /// `outputGain` (the last layer), zero biases.
  void initOrthogonal(Rng& rng, float hiddenGain, float outputGain);

  /// Forward pass that keeps what backward needs. Returns outputs x batch.
  const Matrix& forward(const Matrix& x);

  /// The backward passes of the last forward, for dLoss/doutput `dOut`. Each reuses buffers
  /// that keep their size from step to step, so a training step allocates nothing. With a
  /// two-thread `fj`, backwardParams runs each layer's weight gradient and the gradient it
  /// passes down at once (the same operations either way, so the same bits).
  ///
  /// Adds dLoss/dparams to grads and returns dLoss/dinput.
  const Matrix& backward(const Matrix& dOut);
  /// Adds dLoss/dparams to grads only (a network trained on its loss).
  void backwardParams(const Matrix& dOut, ForkJoin* fj = nullptr);
  /// dLoss/dinput only, grads untouched (a loss through a network held fixed, as the actor's
  /// loss sees the critics).
  const Matrix& inputGradient(const Matrix& dOut);

  /// Buffers for predict, so a const network can be evaluated again and again (and from two
  /// threads, each with its own Scratch) without allocating.
  struct Scratch {
    std::vector<Matrix> layer;
  };
  /// Forward pass without caching: the network's outputs, in `s`.
  const Matrix& predict(const Matrix& x, Scratch& s) const;
  /// The same, allocating (acting, evaluation, tests).
  Matrix predict(const Matrix& x) const;

  /// The last forward's outputs, and the last backward's dLoss/dinput.
  const Matrix& output() const { return act_.back(); }
  const Matrix& lastInputGradient() const { return inputGrad_; }

  /// The last hidden layer's activation from the last forward (gSDE's features).
  const Matrix& lastHidden() const { return act_[static_cast<size_t>(layers() - 1)]; }

  /// Floating-point operations (2 per multiply-add) of the matrix products every network of
  /// this process has done, for throughput reports; one relaxed atomic add per product.
  static uint64_t productFlops();

  Vector params, grads;
  void zeroGrad() { grads.setZero(); }

  Eigen::Map<const Matrix> weight(int layer) const;
  Eigen::Map<const Vector> bias(int layer) const;

private:
  Eigen::Map<Matrix> weightMut(int layer, Vector& store);
  Eigen::Map<Vector> biasMut(int layer, Vector& store);
  void backwardImpl(const Matrix& dOut, bool params, bool input, ForkJoin* fj);

  MlpShape shape_;
  std::vector<int> dims_;    ///< inputs, hidden..., outputs
  std::vector<long> offset_; ///< start of layer l's W in params
  /// act_[0] is the input, act_[l + 1] layer l's output after its activation: ReLU's and
  /// tanh's derivatives need only that, so the pre-activations are not kept.
  std::vector<Matrix> act_;
  /// delta_[l] = dLoss/d(layer l's pre-activation); delta_[0]'s predecessor is the input
  /// gradient, inputGrad_.
  std::vector<Matrix> delta_;
  Matrix inputGrad_;
};

} // namespace shiftlaw::rl
