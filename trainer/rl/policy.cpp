#include "trainer/rl/policy.h"

#include "trainer/rl/env.h"

#include <algorithm>
#include <cmath>

namespace shiftlaw::rl {

void Policy::normalizedObservation(const float* obs, float* out) const {
  std::copy(obs, obs + obsSize, out);
  normalizer.normalize(out, obsSize);
}

void Policy::act(const float* obs, float* u) const {
  Matrix x(obsSize, 1);
  normalizedObservation(obs, x.data());
  Matrix y = actor.predict(x);
  switch (head) {
  case Head::Gaussian:
    for (int i = 0; i < actSize; ++i)
      u[i] =
          static_cast<float>(std::clamp(y(i, 0) / actionScale[static_cast<size_t>(i)], -1.0, 1.0));
    break;
  case Head::Squashed:
    for (int i = 0; i < actSize; ++i)
      u[i] = std::tanh(y(i, 0));
    break;
  case Head::Categorical: {
    Eigen::Index best = 0;
    y.col(0).maxCoeff(&best);
    u[0] = static_cast<float>(best);
    break;
  }
  }
}

void Policy::plantAction(const float* obs, double* action) const {
  float u[8] = {};
  act(obs, u);
  if (!prior.empty()) {
    prior.plantAction(obs, u, action);
  } else if (head == Head::Categorical) { // the index of a two-way choice, as the plant's sign
    action[0] = u[0] > 0.5f ? 1 : -1;
  } else {
    for (size_t i = 0; i < actionHalfRange.size(); ++i)
      action[i] = std::clamp(static_cast<double>(u[i]), -1.0, 1.0) * actionHalfRange[i];
  }
}

sim::EnvId Policy::registeredPlant() const {
  if (!env)
    userError(nullptr, {}, "E-usage",
              "this policy was trained on a plant outside the registry (rl::envSource of a "
              "prototype): it has no --env name to run or save by");
  return *env;
}

} // namespace shiftlaw::rl
