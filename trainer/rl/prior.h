// Residual policy learning: a fixed law (the flight code's PD, say) that the policy's action
// is added to, so the policy learns a correction instead of the whole controller
// (Silver et al. 2018, "Residual Policy Learning"; Johannink et al. 2019). The plant gets
// law(obs) + u * residual_scale with u the policy's action in [-1, 1]; the plant saturates the
// sum as it saturates any command.
//
// The law travels with the policy (policy.json keeps its text and its polynomials), so a saved
// teacher acts the same everywhere: eval, rollout, DAgger's labels. The trainer does not
// compile laws (docs/architecture.md's layers): its callers do (pipeline/prior_law.h).
#pragma once

#include "sim/controllers.h"
#include "sim/plants/registry.h"

#include <memory>
#include <string>
#include <vector>

namespace shiftlaw::rl {

class Prior {
public:
  /// The residual's default span, as a fraction of each action's half range: measured on the
  /// DelFly (docs/training.md), a full-range residual learnt to override the law and lost its
  /// precision under sensor noise.
  static constexpr double kDefaultResidualFraction = 0.25;

  Prior() = default;
  /// `law` (the law as written, from `text`) for `env`: a UserError (E-usage, naming `name`)
  /// when its outputs are not the plant's actions, its inputs not the plant's observations, or
  /// the plant's actions are discrete. The residual spans `residualFraction` (in (0, 1]) of
  /// each action's half range (actionHalfRange).
  Prior(const std::string& name, std::string text, sim::FloatLaw law, sim::EnvId env,
        double residualFraction = kDefaultResidualFraction);

  bool empty() const { return !law_; }
  const std::string& lawText() const { return text_; }
  const sim::FloatLaw& law() const { return *law_; }
  const std::vector<double>& residualScale() const { return scale_; }
  /// As a policy file stores it (plant units per policy unit, one per action).
  void setResidualScale(std::vector<double> scale);
  /// The plant's action for observation `obs` and policy action `u` (one per action).
  void plantAction(const float* obs, const float* u, double* action) const;

private:
  std::string text_;
  std::vector<double> scale_;
  std::shared_ptr<const sim::FloatLaw> law_; // shared: copies of a policy share one law
};

} // namespace shiftlaw::rl
