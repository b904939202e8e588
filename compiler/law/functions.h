// The elementary functions a law may apply to an expression: sin, cos and tanh (radians).
//
// Everything the compiler needs to know about one of them lives here, so a fourth function is
// one row in each table below: its name, a correctly rounded value (MPFR, for the hardware's
// tables and for verify's reference), and the sound constants the error analysis uses (the
// largest |f'| and |f''| anywhere, and an enclosure of f over an interval).
#pragma once

#include <gmpxx.h>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace shiftlaw {

enum class MathFunction : uint8_t { Sin, Cos, Tanh };
inline constexpr int kNumMathFunctions = 3;

/// "sin", "cos", "tanh".
const char* functionName(MathFunction f);
/// The function a name denotes, if any.
std::optional<MathFunction> functionByName(std::string_view name);
/// The names, for messages: "sin, cos and tanh".
std::string functionNameList();

/// f(x) rounded to nearest at `bits` bits of precision (MPFR), as an exact rational.
mpq_class functionValue(MathFunction f, const mpq_class& x, int bits = 256);
/// round(f(x) * 2^frac) for x = num * 2^-xfrac: the nearest integer to the correctly rounded
/// value, ties away from zero (a tie cannot happen for a non-zero dyadic x: f(x) is
/// transcendental there). Used for every table entry.
int64_t roundedFunctionValue(MathFunction f, int64_t num, int xfrac, int frac);
/// round(pi/2 2^frac), ties away from zero (MPFR), for 0 <= frac <= 61.
int64_t roundedHalfPi(int frac);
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
