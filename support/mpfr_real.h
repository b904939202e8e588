// One MPFR variable that frees itself: the function tables, the CORDIC planner and verify's
// exact reference all evaluate sin, cos and tanh in MPFR at a precision of their own.
#pragma once

#include <mpfr.h>

namespace shiftlaw {

struct MpfrReal {
  mpfr_t v;
  explicit MpfrReal(int bits) { mpfr_init2(v, bits); }
  /// `bits` of precision, set to d exactly (a double has 53 bits).
  MpfrReal(int bits, double d) : MpfrReal(bits) { mpfr_set_d(v, d, MPFR_RNDN); }
  ~MpfrReal() { mpfr_clear(v); }
  MpfrReal(const MpfrReal&) = delete;
  MpfrReal& operator=(const MpfrReal&) = delete;
};

} // namespace shiftlaw
