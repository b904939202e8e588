#include "trainer/rl/adam.h"

#include <cmath>

namespace shiftlaw::rl {

void Adam::step(Vector& params, const Vector& grads) {
  ++t_;
  float b1 = static_cast<float>(beta1_), b2 = static_cast<float>(beta2_);
  m_ = b1 * m_ + (1 - b1) * grads;
  v_ = b2 * v_ + (1 - b2) * grads.cwiseProduct(grads);
  double c1 = 1 - std::pow(beta1_, static_cast<double>(t_));
  double c2 = 1 - std::pow(beta2_, static_cast<double>(t_));
  float stepSize = static_cast<float>(lr_ / c1);
  float root2 = static_cast<float>(std::sqrt(c2));
  params.array() -= stepSize * m_.array() / (v_.array().sqrt() / root2 + static_cast<float>(eps_));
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
