#include "trainer/rl/adam.h"

#include <cmath>

namespace shiftlaw::rl {

void Adam::step(Vector& params, const Vector& grads) {
  ++t_;
  const float b1 = static_cast<float>(beta1_), b2 = static_cast<float>(beta2_);
  double c1 = 1 - std::pow(beta1_, static_cast<double>(t_));
  double c2 = 1 - std::pow(beta2_, static_cast<double>(t_));
  const float stepSize = static_cast<float>(lr_ / c1);
  const float root2 = static_cast<float>(std::sqrt(c2));
  const float eps = static_cast<float>(eps_), a1 = 1 - b1, a2 = 1 - b2;
  // One pass over the four vectors, with an exact square root (as torch.optim.Adam; Eigen's
  // array sqrt is an approximation under its default EIGEN_FAST_MATH).
  float* __restrict p = params.data();
  float* __restrict m = m_.data();
  float* __restrict v = v_.data();
  const float* __restrict g = grads.data();
  for (Eigen::Index i = 0; i < params.size(); ++i) {
    m[i] = b1 * m[i] + a1 * g[i];
    v[i] = b2 * v[i] + a2 * (g[i] * g[i]);
    p[i] -= stepSize * m[i] / (std::sqrt(v[i]) / root2 + eps);
  }
}

double clipGradNorm(std::initializer_list<Vector*> grads, double maxNorm) {
  double sq = 0;
  for (Vector* g : grads)
    sq += g->cast<double>().squaredNorm();
  double norm = std::sqrt(sq);
  double scale = maxNorm / (norm + 1e-6);
  if (scale < 1)
    for (Vector* g : grads)
      *g *= static_cast<float>(scale);
  return norm;
}

void polyak(Vector& target, const Vector& source, double tau) {
  float t = static_cast<float>(tau);
  target = t * source + (1 - t) * target;
}

} // namespace shiftlaw::rl
