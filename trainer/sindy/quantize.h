// Coefficient quantisation for students, with the compiler's own quantiser type and rules
// (compiler/law/coefficients.h): SBQ with a configurable exponent range, CSD with K digits,
// linear fixed point. Post-training quantisation rounds a fitted model; quantisation-aware
// fitting (qatRefit) quantises one coefficient at a time, largest first, freezes it, and
// refits the others by least squares against what the frozen ones leave unexplained, so later
// coefficients absorb earlier rounding errors.
#pragma once

#include "compiler/law/coefficients.h"
#include "trainer/sindy/optimizers.h"

#include <string>

namespace shiftlaw::sindy {

/// The compiler's quantiser (--quant spellings: Quantizer::parse(text, Quantizer::Flag::Quant)).
using shiftlaw::Quantizer;

/// Every coefficient quantised (post-training).
MatrixXd quantizeAll(const MatrixXd& coef, const Quantizer& q);

/// Quantisation-aware refit on each target's support (see the file comment). Coefficients that
/// quantise to zero leave the support.
MatrixXd qatRefit(const MatrixXd& theta, const MatrixXd& y, const MatrixXd& coef,
                  const Quantizer& q);

} // namespace shiftlaw::sindy
