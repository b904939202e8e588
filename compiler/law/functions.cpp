#include "compiler/law/functions.h"

#include "runtime/math_function_mpfr.h"
#include "support/diagnostics.h"
#include "support/mpfr_real.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace shiftlaw {

namespace {

struct FunctionRow {
  MathFunction function;
  double maxFirst, maxSecond;
};

// 4 / (3 sqrt 3) = 0.769800358919501..., the largest |tanh''| (at x = asinh(1/sqrt 2)), rounded
// up in the last printed digit.
constexpr FunctionRow kRows[kNumMathFunctions] = {
    {MathFunction::Sin, 1.0, 1.0},
    {MathFunction::Cos, 1.0, 1.0},
    {MathFunction::Tanh, 1.0, 0.7698003589195011},
};

const FunctionRow& row(MathFunction f) {
  return kRows[static_cast<size_t>(f)];
}

using Mpfr = MpfrReal;

} // namespace

int64_t roundedHalfPi(int frac) {
  SHIFTLAW_ASSERT(frac >= 0 && frac <= 61, "pi/2 at a frac outside [0, 61]");
  Mpfr v(256);
  mpfr_const_pi(v.v, MPFR_RNDN);
  mpfr_mul_2si(v.v, v.v, frac - 1, MPFR_RNDN); // exact
  mpfr_round(v.v, v.v);
  return static_cast<int64_t>(mpfr_get_sj(v.v, MPFR_RNDN));
}

int64_t roundedInverseTwoPi(int frac) {
  SHIFTLAW_ASSERT(frac >= 0 && frac <= 62, "1/(2 pi) at a frac outside [0, 62]");
  Mpfr v(256);
  mpfr_const_pi(v.v, MPFR_RNDN);
  mpfr_ui_div(v.v, 1, v.v, MPFR_RNDN);
  mpfr_mul_2si(v.v, v.v, frac - 1, MPFR_RNDN); // exact
  mpfr_round(v.v, v.v);
  return static_cast<int64_t>(mpfr_get_sj(v.v, MPFR_RNDN));
}

mpq_class functionValue(MathFunction f, const mpq_class& x, int bits) {
  // The argument is rounded to `bits` first; at 256 bits that moves f(x) by less than 2^-250
  // relative, far below anything a datapath of at most 64 bits can see.
  Mpfr arg(bits), result(bits);
  mpfr_set_q(arg.v, x.get_mpq_t(), MPFR_RNDN);
  evaluateFunction(f, result.v, arg.v);
  mpq_class q;
  mpfr_get_q(q.get_mpq_t(), result.v);
  return q;
}

int64_t roundedFunctionValue(MathFunction f, int64_t num, int xfrac, int frac) {
  Mpfr arg(256), result(256);
  mpfr_set_si_2exp(arg.v, num, -xfrac, MPFR_RNDN); // exact: num has at most 64 bits
  evaluateFunction(f, result.v, arg.v);
  mpfr_mul_2si(result.v, result.v, frac, MPFR_RNDN); // exact: a power of two
  mpfr_round(result.v, result.v);                    // to nearest, ties away from zero
  SHIFTLAW_ASSERT(mpfr_fits_slong_p(result.v, MPFR_RNDN), "function table entry beyond 64 bits");
  return mpfr_get_si(result.v, MPFR_RNDN);
}

int64_t roundedTurnFunctionValue(MathFunction f, int64_t num, int xfrac, int frac) {
  // 2 pi num 2^-xfrac rounded at 256 bits moves f by under 2^-240: the tables' 2^-30 ulp slack
  // (function_table.cpp) covers it many times over.
  Mpfr arg(256), result(256);
  mpfr_const_pi(arg.v, MPFR_RNDN);
  mpfr_mul_si(arg.v, arg.v, num, MPFR_RNDN);
  mpfr_mul_2si(arg.v, arg.v, 1 - xfrac, MPFR_RNDN); // exact
  evaluateFunction(f, result.v, arg.v);
  mpfr_mul_2si(result.v, result.v, frac, MPFR_RNDN); // exact
  mpfr_round(result.v, result.v);
  SHIFTLAW_ASSERT(mpfr_fits_slong_p(result.v, MPFR_RNDN), "function table entry beyond 64 bits");
  return mpfr_get_si(result.v, MPFR_RNDN);
}

double functionDouble(MathFunction f, double x) {
  return evaluateFunction(f, x);
}

double maxFirstDerivative(MathFunction f) {
  return row(f).maxFirst;
}

double maxSecondDerivative(MathFunction f) {
  return row(f).maxSecond;
}

FunctionRange functionImage(MathFunction f, double lo, double hi) {
  // libm's sin/cos/tanh are within an ulp or two, and shifting the argument by pi/2 rounds
  // it by less than 1e-15 (f is 1-Lipschitz): 1e-14 outward keeps the enclosure sound.
  auto widen = [](double v, int dir) { return dir < 0 ? v - 1e-14 : v + 1e-14; };
  if (f == MathFunction::Tanh)
    return {std::max(-1.0, widen(std::tanh(lo), -1)), std::min(1.0, widen(std::tanh(hi), 1))};
  if (!(hi - lo < 2 * std::numbers::pi)) return {-1, 1};
  // sin over [lo, hi]: the endpoint values, and +-1 where a peak (pi/2 + k pi) lies inside;
  // cos is sin shifted by pi/2. The peak test uses a margin so a rounded bound cannot hide one.
  double phase = f == MathFunction::Cos ? std::numbers::pi / 2 : 0;
  double a = lo + phase, b = hi + phase;
  double v1 = std::sin(a), v2 = std::sin(b);
  double outLo = widen(std::min(v1, v2), -1), outHi = widen(std::max(v1, v2), 1);
  const double margin = 1e-9;
  for (double k = std::floor((a - margin) / std::numbers::pi - 0.5) - 1;
       k <= std::ceil((b + margin) / std::numbers::pi - 0.5) + 1; ++k) {
    double peak = std::numbers::pi / 2 + k * std::numbers::pi;
    if (peak < a - margin || peak > b + margin) continue;
    if (std::fmod(std::fabs(k), 2.0) == 0)
      outHi = 1;
    else
      outLo = -1;
  }
  return {std::max(-1.0, outLo), std::min(1.0, outHi)};
}

} // namespace shiftlaw
