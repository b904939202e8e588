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
  bool operator==(const ExponentRange&) const = default;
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

/// How coefficients are quantised: one type for the compiler's --coeffs and the distiller's
/// --quant, read by one parser (compiler/law/quantizer.cpp).
struct Quantizer {
  enum class Kind { Keep, Sbq, Csd, Fixed };
  Kind kind = Kind::Keep; ///< keep: as written (the compiler rounds to its keep grid)
  int digits = 2;         ///< csd: signed digits per coefficient
  ExponentRange range;    ///< sbq, csd: the digits' exponents
  int fracBits = 8;       ///< fixed: multiples of 2^-fracBits

  /// The flag a spelling comes from. Both read the grammar
  ///   keep | none | sbq[:MIN:MAX] | csd:K[:MIN:MAX] | fixed:F
  /// but each accepts the part it always has, with its own messages and csd default range:
  ///   Coeffs (compile --coeffs): keep | sbq | csd:K (1 <= K <= 99, exponents [-24, 15]);
  ///     exponents come from --sbq-range (`rangeText`, MIN:MAX within [-48, 48]).
  ///   Quant (distill --quant): none | sbq[:MIN:MAX] | csd:K[:MIN:MAX] (K <= 8, exponents
  ///     [-6, 3]) | fixed:F (0 <= F <= 30).
  /// sbq's default exponents are the thesis's [-6, 3] for both.
  enum class Flag { Coeffs, Quant };
  /// Throws UserError (E-usage) for a spelling `flag` does not accept.
  static Quantizer parse(const std::string& text, Flag flag, const std::string& rangeText = "");

  /// The report's form: keep, sbq[2^-6..2^3], csd:2[2^-24..2^15], fixed:8.
  std::string describe() const;
  /// The --quant spelling that parses back to this quantiser: none, sbq:-6:3, csd:2:-6:3.
  std::string spelling() const;
  bool enabled() const { return kind != Kind::Keep; }
  /// The quantised value; `keep` returns c.
  mpq_class apply(const mpq_class& c) const;
  double operator()(double c) const;
  bool operator==(const Quantizer&) const = default;
};

/// compile's name for it (CompileOptions::coeffs).
using CoeffPolicy = Quantizer;

} // namespace shiftlaw
