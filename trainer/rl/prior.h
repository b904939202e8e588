// Residual policy learning: a fixed law (the flight code's PD, say) that the policy's action
// is added to, so the policy learns a correction instead of the whole controller
// (Silver et al. 2018, "Residual Policy Learning"; Johannink et al. 2019). The plant gets
// law(obs) + u * residual_scale with u the policy's action in [-1, 1]; the plant saturates the
// sum as it saturates any command.
//
// The law travels with the policy (policy.json keeps its text), so a saved teacher acts the
// same everywhere: eval, rollout, DAgger's labels.
#pragma once

#include "sim/controllers.h"
#include "sim/plants/registry.h"

#include <memory>
#include <string>
#include <vector>

namespace shiftlaw::rl {

class Prior {
public:
  Prior() = default;
  /// The residual's default span, as a fraction of each action's half range: measured on the
  /// DelFly (docs/training.md), a full-range residual learnt to override the law and lost its
  /// precision under sensor noise.
  static constexpr double kDefaultResidualFraction = 0.25;

  /// Compiles `text` (a law file, named `name` in messages) for `env`: a UserError when it does
  /// not compile or its inputs and outputs are not the plant's observation and actions. The
  /// residual spans `residualFraction` (in (0, 1]) of each action's half range
  /// (actionHalfRange).
  static Prior fromLaw(const std::string& name, const std::string& text, sim::EnvId env,
                       double residualFraction = kDefaultResidualFraction);
  /// As a policy file stores it (plant units per policy unit, one per action).
  void setResidualScale(std::vector<double> scale);

  bool empty() const { return !law_; }
  const std::string& lawText() const { return text_; }
  const std::vector<double>& residualScale() const { return scale_; }
  /// The plant's action for observation `obs` and policy action `u` (one per action).
  void plantAction(const float* obs, const float* u, double* action) const;

private:
  std::string text_;
  std::vector<double> scale_;
  std::shared_ptr<const sim::FloatLaw> law_; // shared: copies of a policy share one law
};

} // namespace shiftlaw::rl
