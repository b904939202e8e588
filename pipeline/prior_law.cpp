#include "pipeline/prior_law.h"

#include "compiler/driver/compile.h"

namespace shiftlaw::pipeline {

rl::Prior priorFromLaw(const std::string& name, const std::string& text, sim::EnvId env,
                       double residualFraction) {
  runtime::ExpandedLaw law = exactLaw(name, text, CompileOptions{});
  std::vector<std::string> inputs;
  for (const auto& in : law.inputs)
    inputs.push_back(in.name);
  sim::bindLawInputs(env, inputs); // a count or order mismatch is an error
  return rl::Prior(name, text, sim::FloatLaw::fromLawImpl(law, false), env, residualFraction);
}

} // namespace shiftlaw::pipeline
