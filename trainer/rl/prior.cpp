#include "trainer/rl/prior.h"

#include "compiler/driver/compile.h"
#include "support/diagnostics.h"
#include "trainer/rl/env.h"

#include <fmt/format.h>

#include <algorithm>

namespace shiftlaw::rl {

Prior Prior::fromLaw(const std::string& name, const std::string& text, sim::EnvId env,
                     double residualFraction) {
  if (!(residualFraction > 0 && residualFraction <= 1))
    userError(nullptr, {}, "E-usage",
              "the residual's fraction of the action range must lie in (0, 1]");
  CompiledDesign design = compileLawText(name, text, CompileOptions{});
  const runtime::ExpandedLaw& law = design.law;
  std::vector<std::string> inputs;
  for (const auto& in : law.inputs)
    inputs.push_back(in.name);
  size_t actions = sim::actionNames(env).size();
  if (env == sim::EnvId::CartPole)
    userError(nullptr, {}, "E-usage", "a residual policy needs continuous actions (not cartpole)");
  if (law.outputs.size() != actions)
    userError(nullptr, {}, "E-usage",
              fmt::format("{}: the residual's law has {} output(s); {} takes {} action(s)", name,
                          law.outputs.size(), sim::envName(env), actions));
  sim::bindLawInputs(env, inputs); // a count or order mismatch is an error
  Prior p;
  p.text_ = text;
  p.law_ = std::make_shared<const sim::FloatLaw>(sim::FloatLaw::fromLawImpl(law, false));
  for (size_t i = 0; i < actions; ++i)
    p.scale_.push_back(residualFraction * actionHalfRange(env, static_cast<int>(i)));
  return p;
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
