// MathFunction evaluated in MPFR, correctly rounded to nearest at out's precision: the
// compiler's table entries and verify's exact reference both call this. Header-only, so that
// the runtime library itself needs no MPFR.
#pragma once

#include "runtime/math_function.h"

#include <mpfr.h>

namespace shiftlaw {

inline void evaluateFunction(MathFunction f, mpfr_t out, const mpfr_t x) {
  switch (f) {
  case MathFunction::Sin:
    mpfr_sin(out, x, MPFR_RNDN);
    return;
  case MathFunction::Cos:
    mpfr_cos(out, x, MPFR_RNDN);
    return;
  case MathFunction::Tanh:
    mpfr_tanh(out, x, MPFR_RNDN);
    return;
  }
}

} // namespace shiftlaw
