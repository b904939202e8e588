#include "compiler/passes/cordic.h"

#include "support/diagnostics.h"
#include "support/mpfr_real.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace shiftlaw::passes {

namespace {

constexpr int kBits = 256;

/// One MPFR variable at kBits.
struct Real : MpfrReal {
  Real() : MpfrReal(kBits) {}
  explicit Real(double d) : MpfrReal(kBits, d) {}
};

/// round(x 2^frac), ties away from zero.
int64_t roundScaled(const mpfr_t x, int frac) {
  Real s;
  mpfr_mul_2si(s.v, x, frac, MPFR_RNDN); // exact
  mpfr_round(s.v, s.v);
  return static_cast<int64_t>(mpfr_get_sj(s.v, MPFR_RNDN));
}

/// acc += |x - k 2^-frac|, rounded up.
void addDistance(mpfr_t acc, const mpfr_t x, int64_t k, int frac) {
  Real d;
  mpfr_set_sj_2exp(d.v, k, -frac, MPFR_RNDN); // exact: k has at most 63 bits
  mpfr_sub(d.v, x, d.v, MPFR_RNDU);
  mpfr_abs(d.v, d.v, MPFR_RNDU);
  mpfr_add(acc, acc, d.v, MPFR_RNDU);
}

int ceilLog2(double x) {
  return static_cast<int>(std::ceil(std::log2(x)));
}

} // namespace

CordicPlan planCordic(int64_t lo, int64_t hi, int argFrac, int outFrac) {
  SHIFTLAW_ASSERT(lo <= hi, "empty CORDIC argument range");
  SHIFTLAW_ASSERT(outFrac >= 1, "CORDIC result precision below one bit");
  CordicPlan p;
  // n - 1 = outFrac + 1 steps leave |z| <= atan 2^-(n-1) < 1/2 ulp.
  int n = outFrac + 2;
  // Constants rounded at angleFrac: n + m of them within 1/16 ulp together. m depends on
  // angleFrac (the argument's codes scale with it), so both are found together.
  p.angleFrac = std::max(argFrac, outFrac + ceilLog2(n + 1) + 3);
  // Floors: sqrt 2 (n + 1) 2^-workFrac, with the gain's rounding, within 3/8 ulp.
  p.workFrac = outFrac + ceilLog2((std::sqrt(2.0) * (n + 1) + 1) / 0.375);
  Real angle, pi2, t;
  mpfr_const_pi(pi2.v, MPFR_RNDN);
  mpfr_div_2ui(pi2.v, pi2.v, 1, MPFR_RNDN);
  __int128 widestArg = std::max<__int128>(-static_cast<__int128>(lo), hi);
  for (;;) { // angleFrac only grows, and m with it, so this ends
    p.angles.clear();
    for (int i = 0; i < n; ++i) {
      mpfr_set_ui_2exp(t.v, 1, -i, MPFR_RNDN);
      mpfr_atan(angle.v, t.v, MPFR_RNDN);
      p.angles.push_back(roundScaled(angle.v, p.angleFrac));
    }
    p.quarter = roundScaled(pi2.v, p.angleFrac);
    // Quarter turns: the fewest that bring the widest |theta| within reach of the steps.
    __int128 reach = p.angles.back(), widest = widestArg << (p.angleFrac - argFrac);
    for (int64_t a : p.angles)
      reach += a;
    p.quarterTurns = 0;
    while (widest > reach + static_cast<__int128>(p.quarter) * p.quarterTurns) {
      ++p.quarterTurns;
      if (p.quarterTurns > 64)
        userError(nullptr, {}, "E-limit",
                  "a CORDIC argument spans more than 64 quarter turns: use --functions table");
    }
    int angleFrac = std::max(argFrac, outFrac + ceilLog2(n + p.quarterTurns) + 3);
    if (angleFrac <= p.angleFrac) break;
    p.angleFrac = angleFrac;
  }
  if (p.angleFrac > 58 || p.workFrac > 58) // x, y and z have 2 to 5 integer bits and a sign
    userError(nullptr, {}, "E-width",
              fmt::format("a CORDIC for {} result bits needs {} fraction bits, more than 64-bit "
                          "values hold",
                          outFrac, std::max(p.angleFrac, p.workFrac)));
  int64_t last = p.angles.back();
  // Convergence, on the integers: every constant at most the sum of those after it plus the
  // last one. (atan 2^-i - sum_{j>i} atan 2^-j <= atan 2^-(n-1) holds for the exact values,
  // and Q = pi/2 < the steps' total 1.74; rounding could only break it by an ulp, which this
  // check would catch.)
  std::vector<int64_t> constants(static_cast<size_t>(p.quarterTurns), p.quarter);
  constants.insert(constants.end(), p.angles.begin(), p.angles.end());
  __int128 after = last;
  for (size_t k = constants.size(); k-- > 0;) {
    SHIFTLAW_ASSERT(constants[k] <= after, "a CORDIC constant exceeds the sum of those after it");
    after += constants[k];
  }

  // Gain: K = prod_{i<n} sqrt(1 + 4^-i); the floors' stretch S = sum_{i=1}^{n-1} prod_{j>i}.
  Real gain, stretch, suffix, g;
  mpfr_set_ui(gain.v, 1, MPFR_RNDN);
  for (int i = 0; i < n; ++i) {
    mpfr_set_ui_2exp(g.v, 1, -2 * i, MPFR_RNDN);
    mpfr_add_ui(g.v, g.v, 1, MPFR_RNDN);
    mpfr_sqrt(g.v, g.v, MPFR_RNDN);
    mpfr_mul(gain.v, gain.v, g.v, MPFR_RNDN);
  }
  mpfr_set_ui(stretch.v, 0, MPFR_RNDN);
  mpfr_set_ui(suffix.v, 1, MPFR_RNDN); // prod_{j>i} for i = n-1
  for (int i = n - 1; i >= 1; --i) {
    mpfr_add(stretch.v, stretch.v, suffix.v, MPFR_RNDU);
    mpfr_set_ui_2exp(g.v, 1, -2 * i, MPFR_RNDU);
    mpfr_add_ui(g.v, g.v, 1, MPFR_RNDU);
    mpfr_sqrt(g.v, g.v, MPFR_RNDU);
    mpfr_mul(suffix.v, suffix.v, g.v, MPFR_RNDU);
  }
  Real inverse;
  mpfr_ui_div(inverse.v, 1, gain.v, MPFR_RNDN);
  p.gain = roundScaled(inverse.v, p.workFrac);

  Real bound, term;
  // The angle: residual, the steps' rounded constants, the quarter turns' constant.
  mpfr_set_sj_2exp(bound.v, last, -p.angleFrac, MPFR_RNDU);
  for (int i = 0; i < n; ++i) {
    mpfr_set_ui_2exp(t.v, 1, -i, MPFR_RNDN);
    mpfr_atan(angle.v, t.v, MPFR_RNDN);
    addDistance(bound.v, angle.v, p.angles[static_cast<size_t>(i)], p.angleFrac);
  }
  for (int k = 0; k < p.quarterTurns; ++k)
    addDistance(bound.v, pi2.v, p.quarter, p.angleFrac);
  // The floors: sqrt 2 2^-workFrac S.
  mpfr_sqrt_ui(term.v, 2, MPFR_RNDU);
  mpfr_mul(term.v, term.v, stretch.v, MPFR_RNDU);
  mpfr_mul_2si(term.v, term.v, -p.workFrac, MPFR_RNDU);
  mpfr_add(bound.v, bound.v, term.v, MPFR_RNDU);
  // The start vector's length: |G K 2^-workFrac - 1|.
  mpfr_mul_si(term.v, gain.v, p.gain, MPFR_RNDN);
  mpfr_mul_2si(term.v, term.v, -p.workFrac, MPFR_RNDN);
  mpfr_sub_ui(term.v, term.v, 1, MPFR_RNDN);
  mpfr_abs(term.v, term.v, MPFR_RNDU);
  mpfr_add(bound.v, bound.v, term.v, MPFR_RNDU);
  // The output rounding, half up: 1/2 ulp. And 2^-30 ulp for the 256-bit constants' own error.
  mpfr_set_ui_2exp(term.v, 1, -outFrac - 1, MPFR_RNDU);
  mpfr_add(bound.v, bound.v, term.v, MPFR_RNDU);
  mpfr_set_ui_2exp(term.v, 1, -outFrac - 30, MPFR_RNDU);
  mpfr_add(bound.v, bound.v, term.v, MPFR_RNDU);
  p.bound = mpfr_get_d(bound.v, MPFR_RNDU);
  return p;
}

} // namespace shiftlaw::passes
