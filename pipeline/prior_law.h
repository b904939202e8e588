// The residual prior of trainer/rl/prior.h from a law's text: compiled here, where the
// compiler may be used (the trainer may not), for `shiftlaw train --residual` and the run's
// train stage.
#pragma once

#include "trainer/rl/prior.h"

#include <string>

namespace shiftlaw::pipeline {

/// Compiles `text` (named `name` in messages; a compile error is the compiler's UserError) and
/// makes it the prior: the law as written, in double, as eval --mode float runs it. The input
/// names must be the plant's observations in order (sim::bindLawInputs).
rl::Prior priorFromLaw(const std::string& name, const std::string& text, sim::EnvId env,
                       double residualFraction = rl::Prior::kDefaultResidualFraction);

} // namespace shiftlaw::pipeline
