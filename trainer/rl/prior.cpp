#include "trainer/rl/prior.h"

#include "support/diagnostics.h"
#include "trainer/rl/env.h"

#include <fmt/format.h>

#include <algorithm>

namespace shiftlaw::rl {

Prior::Prior(const std::string& name, std::string text, sim::FloatLaw law, sim::EnvId env,
             double residualFraction) {
  if (!(residualFraction > 0 && residualFraction <= 1))
    userError(nullptr, {}, "E-usage",
              "the residual's fraction of the action range must lie in (0, 1]");
  if (sim::discreteActions(env))
    userError(nullptr, {}, "E-usage",
              fmt::format("a residual policy needs continuous actions ({}'s are discrete)",
                          sim::envName(env)));
  size_t actions = sim::actionNames(env).size(), observations = sim::observationNames(env).size();
  if (law.numOutputs() != actions || law.numInputs() != observations)
    userError(nullptr, {}, "E-usage",
              fmt::format("{}: the residual's law has {} input(s) and {} output(s); {} has {} "
                          "observations and {} action(s)",
                          name, law.numInputs(), law.numOutputs(), sim::envName(env), observations,
                          actions));
  text_ = std::move(text);
  law_ = std::make_shared<const sim::FloatLaw>(std::move(law));
  for (size_t i = 0; i < actions; ++i)
    scale_.push_back(residualFraction * actionHalfRange(env, static_cast<int>(i)));
}

void Prior::setResidualScale(std::vector<double> scale) {
  scale_ = std::move(scale);
}

void Prior::plantAction(const float* obs, const float* u, double* action) const {
  law_->evaluate(obs, action);
  for (size_t i = 0; i < scale_.size(); ++i)
    action[i] += std::clamp(static_cast<double>(u[i]), -1.0, 1.0) * scale_[i];
}

} // namespace shiftlaw::rl
