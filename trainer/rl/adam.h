// Adam as PyTorch implements it (bias-corrected moments, eps outside the square root), plus
// the helpers every algorithm shares: global gradient-norm clipping and Polyak averaging.
#pragma once

#include "trainer/rl/mlp.h"

#include <initializer_list>

namespace shiftlaw::rl {

class Adam {
public:
  Adam() = default;
  Adam(long size, double lr, double eps = 1e-8, double beta1 = 0.9, double beta2 = 0.999)
      : lr_(lr), eps_(eps), beta1_(beta1), beta2_(beta2), m_(Vector::Zero(size)),
        v_(Vector::Zero(size)) {}

  void step(Vector& params, const Vector& grads);

private:
  double lr_ = 1e-3, eps_ = 1e-8, beta1_ = 0.9, beta2_ = 0.999;
  Vector m_, v_;
  long t_ = 0;
};

/// torch.nn.utils.clip_grad_norm_ over several gradient vectors together; returns the norm
/// before clipping.
double clipGradNorm(std::initializer_list<Vector*> grads, double maxNorm);

/// target <- tau * source + (1 - tau) * target.
void polyak(Vector& target, const Vector& source, double tau);

} // namespace shiftlaw::rl
