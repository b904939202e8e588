// Coefficient quantisers and the signed-digit form every constant multiply is built from.
//
// SBQ (Sparse Bit Quantisation, from the seed thesis): the values
//   {0} U {+-2^a} U {+-(2^a + 2^b), +-(2^a - 2^b)},  a != b,  a, b in [minExp, maxExp].
// The thesis used [-6, 3] (167 values, magnitudes up to 12). Rounding goes to the nearest
// value; unlike the thesis's code, ties are broken the same way for both signs (toward fewer
// digits, then toward the smaller magnitude), and values beyond the largest magnitude saturate.
#pragma once

#include <gmpxx.h>

#include <string>
#include <vector>

namespace shiftlaw {

/// One nonzero digit of a signed-digit number: sign * 2^exponent.
struct SignedDigit {
  int sign;
  int exponent;
};

/// The canonical signed-digit (non-adjacent) form of a dyadic rational, most significant digit
/// first. It has the fewest nonzero digits of any signed-digit form.
std::vector<SignedDigit> csdDigits(const mpq_class& dyadic);

struct ExponentRange {
  int minExp = -6;
  int maxExp = 3;
};

/// All SBQ values in a range, sorted ascending.
std::vector<mpq_class> sbqValues(ExponentRange range);
/// The SBQ value nearest to c (rule above).
mpq_class quantizeSbq(const mpq_class& c, ExponentRange range);
/// The value nearest to c with at most `digits` signed power-of-two digits in `range`
/// (exhaustive for up to two digits, greedy nearest-power beyond).
mpq_class quantizeCsd(const mpq_class& c, int digits, ExponentRange range);
/// c rounded to the nearest multiple of 2^-fracBits (ties away from zero).
mpq_class roundToGrid(const mpq_class& c, int fracBits);

/// Seed export files print quantised values with 5 decimals (0.140625 -> "0.14062"). Returns
/// the thesis-grid SBQ value (range [-6, 3]) within half a printed digit of `printed`, or
/// `printed` itself when there is none.
mpq_class snapPrintedSbq(const mpq_class& printed, const std::string& text);

/// How coefficients are implemented (--coeffs).
struct CoeffPolicy {
  enum class Mode { Keep, Sbq, Csd };
  Mode mode = Mode::Keep;
  int csdDigits = 3;
  ExponentRange range; ///< sbq / csd exponent range
  /// Parses "keep", "sbq", "csd:K"; throws UserError otherwise.
  static CoeffPolicy parse(const std::string& text);
  std::string describe() const;
};

} // namespace shiftlaw
