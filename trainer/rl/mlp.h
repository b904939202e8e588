// A multilayer perceptron on Eigen, batch in columns, with its own backward pass.
//
// All parameters live in one contiguous vector (layer by layer: W column-major, then b), and so
// do their gradients: Adam, gradient clipping, Polyak averaging and saving work on plain
// vectors. Initialisations follow PyTorch (SAC, TD3) and SB3's orthogonal scheme (PPO).
#pragma once

#include "trainer/rl/rng.h"

#include <Eigen/Dense>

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
  /// Adds dLoss/dparams to grads for the batch of the last forward; returns dLoss/dinput.
  Matrix backward(const Matrix& dOut);
  /// Forward pass without caching (const, for acting and targets).
  Matrix predict(const Matrix& x) const;

  /// The last hidden layer's activation from the last forward (gSDE's features).
  const Matrix& lastHidden() const { return post_[static_cast<size_t>(layers() - 1)]; }

  Vector params, grads;
  void zeroGrad() { grads.setZero(); }

  Eigen::Map<const Matrix> weight(int layer) const;
  Eigen::Map<const Vector> bias(int layer) const;

private:
  Eigen::Map<Matrix> weightMut(int layer, Vector& store);
  Eigen::Map<Vector> biasMut(int layer, Vector& store);

  MlpShape shape_;
  std::vector<int> dims_;          ///< inputs, hidden..., outputs
  std::vector<long> offset_;       ///< start of layer l's W in params
  std::vector<Matrix> pre_, post_; ///< per layer: pre-activation and activation (post_[0] = x)
};

} // namespace shiftlaw::rl
