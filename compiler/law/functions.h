// What the compiler needs to know about the elementary functions a law may apply (their names
// and evaluation are runtime/math_function.h's): a correctly rounded value (MPFR, for the
// hardware's tables), and the sound constants the error analysis uses (the largest |f'| and
// |f''| anywhere, and an enclosure of f over an interval). A fourth function is one entry in
// MathFunction and its names, and one row in each table here.
#pragma once

#include "runtime/math_function.h"

#include <gmpxx.h>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace shiftlaw {

/// f(x) rounded to nearest at `bits` bits of precision (MPFR), as an exact rational.
mpq_class functionValue(MathFunction f, const mpq_class& x, int bits = 256);
/// round(f(x) * 2^frac) for x = num * 2^-xfrac: the nearest integer to the correctly rounded
/// value, ties away from zero (a tie cannot happen for a non-zero dyadic x: f(x) is
/// transcendental there). Used for every table entry.
int64_t roundedFunctionValue(MathFunction f, int64_t num, int xfrac, int frac);
/// The same for x = 2 pi num 2^-xfrac turns (num 2^-xfrac of a full turn): the entries of a table
/// indexed by the fraction of a turn (sin and cos of a range-reduced argument).
int64_t roundedTurnFunctionValue(MathFunction f, int64_t num, int xfrac, int frac);
/// round(pi/2 2^frac), ties away from zero (MPFR), for 0 <= frac <= 61.
int64_t roundedHalfPi(int frac);
/// round(2^frac / (2 pi)), ties away from zero (MPFR), for 0 <= frac <= 62: radians to turns.
int64_t roundedInverseTwoPi(int frac);
/// f(x) in double precision (std::sin, std::cos, std::tanh).
double functionDouble(MathFunction f, double x);

/// sup |f'| over the reals: 1 for all three.
double maxFirstDerivative(MathFunction f);
/// sup |f''| over the reals, rounded up: 1, 1 and 4 / (3 sqrt 3) = 0.7698...
double maxSecondDerivative(MathFunction f);

/// An interval enclosing f([lo, hi]), rounded outward.
struct FunctionRange {
  double lo, hi;
};
FunctionRange functionImage(MathFunction f, double lo, double hi);

} // namespace shiftlaw
