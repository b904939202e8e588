// The exact law model: decimal parsing, polynomials, PySINDy term order, SBQ and CSD.
#include "compiler/law/coefficients.h"
#include "compiler/law/polynomial.h"
#include "support/diagnostics.h"

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>

#include <set>

using namespace shiftlaw;

namespace {
/// n/d in canonical form (GMP compares only canonical rationals correctly).
mpq_class q(long n, long d = 1) {
  mpq_class r(n, d);
  r.canonicalize();
  return r;
}
} // namespace

TEST(ExactDecimal, ParsesExactly) {
  mpq_class v;
  ASSERT_TRUE(parseExactDecimal("0.1", v));
  EXPECT_EQ(v, q(1, 10)); // exactly one tenth, not the double 0.1000000000000000055...
  ASSERT_TRUE(parseExactDecimal("-2.5E+2", v));
  EXPECT_EQ(v, -250);
  ASSERT_TRUE(parseExactDecimal("1e-3", v));
  EXPECT_EQ(v, q(1, 1000));
  ASSERT_TRUE(parseExactDecimal(".5", v));
  EXPECT_EQ(v, q(1, 2));
}

TEST(ExactDecimal, RejectsMalformed) {
  mpq_class v;
  for (const char* bad : {"", "1.2.3", "1e", "1e+", "e5", "1x", "--1", "1e999", "."})
    EXPECT_FALSE(parseExactDecimal(bad, v)) << bad;
}

TEST(Polynomial, ExpandsExactly) {
  // ((w - 0.03) / 2.15)^2 = (w^2 - 0.06 w + 0.0009) / 4.6225
  Polynomial w = Polynomial::variable(1, 0);
  Polynomial z = (w - Polynomial::constant(1, q(3, 100))).scaled(q(100, 215));
  Polynomial z2 = z * z;
  EXPECT_EQ(z2.coefficient({2}), q(10000, 46225));
  EXPECT_EQ(z2.coefficient({1}), q(-600, 46225));
  EXPECT_EQ(z2.coefficient({0}), q(9, 46225));
}

TEST(Polynomial, GradedOrderMatchesPySindy) {
  // reference/sindy.md: degree 3 over 3 inputs, in combinations_with_replacement order.
  const char* expected[] = {"1",       "x0",      "x1",      "x2",      "x0^2",
                            "x0 x1",   "x0 x2",   "x1^2",    "x1 x2",   "x2^2",
                            "x0^3",    "x0^2 x1", "x0^2 x2", "x0 x1^2", "x0 x1 x2",
                            "x0 x2^2", "x1^3",    "x1^2 x2", "x1 x2^2", "x2^3"};
  Polynomial sum = Polynomial::constant(3, 1);
  Polynomial v = Polynomial::constant(3, 1) + Polynomial::variable(3, 0) +
                 Polynomial::variable(3, 1) + Polynomial::variable(3, 2);
  Polynomial cube = v * v * v; // every monomial of degree <= 3 appears with a positive coefficient
  std::vector<std::string> names;
  for (const auto& [m, c] : cube.terms())
    names.push_back(monomialName(m, {"x0", "x1", "x2"}));
  ASSERT_EQ(names.size(), 20u);
  for (size_t i = 0; i < 20; ++i)
    EXPECT_EQ(names[i], expected[i]);
}

TEST(Sbq, ThesisSetHas167Values) {
  // reference/seed-pipeline.md: 167 values, all multiples of 1/64, magnitudes up to 12.
  std::vector<mpq_class> values = sbqValues({-6, 3});
  EXPECT_EQ(values.size(), 167u);
  EXPECT_EQ(values.front(), -12);
  EXPECT_EQ(values.back(), 12);
  for (const auto& v : values)
    EXPECT_EQ(mpq_class(v * 64).get_den(), 1);
  std::set<mpq_class> set(values.begin(), values.end());
  EXPECT_TRUE(set.count(q(15, 4))); // 3.75 = 2^2 - 2^-2
  EXPECT_FALSE(set.count(11));      // needs three digits
  EXPECT_FALSE(set.count(13));
}

TEST(Sbq, RoundsSymmetricallyAndSaturates) {
  ExponentRange r{-6, 3};
  EXPECT_EQ(quantizeSbq(q(11903, 100000), r), q(1, 8));    // thesis: 0.119 -> 0.125
  EXPECT_EQ(quantizeSbq(q(-270196, 100000), r), q(-5, 2)); // -2.70196 -> -2.5
  EXPECT_EQ(quantizeSbq(q(13420, 100000), r), q(9, 64));   // 0.1342 -> 0.140625
  EXPECT_EQ(quantizeSbq(100, r), 12);
  EXPECT_EQ(quantizeSbq(-100, r), -12);
  // 11 is a tie between 10 (8+2) and 12 (8+4); both have two digits; the smaller magnitude
  // wins, for either sign (the thesis's code sent -11 to -12 but 11 to 10).
  EXPECT_EQ(quantizeSbq(11, r), 10);
  EXPECT_EQ(quantizeSbq(-11, r), -10);
  for (int k = -800; k <= 800; ++k) {
    mpq_class c = q(k, 64);
    EXPECT_EQ(quantizeSbq(-c, r), -quantizeSbq(c, r)) << k;
  }
}

TEST(Csd, DigitsReconstructAndAreMinimal) {
  // 3.75 = 4 - 0.25; 7 = 8 - 1; 0.140625 = 1/8 + 1/64.
  auto value = [](const std::vector<SignedDigit>& ds) {
    mpq_class v = 0;
    for (auto d : ds)
      v += d.sign * pow2(d.exponent);
    return v;
  };
  EXPECT_EQ(csdDigits(q(15, 4)).size(), 2u);
  EXPECT_EQ(csdDigits(7).size(), 2u);
  EXPECT_EQ(csdDigits(q(9, 64)).size(), 2u);
  for (int k = -4096; k <= 4096; ++k) {
    mpq_class c = q(k, 256);
    std::vector<SignedDigit> ds = csdDigits(c);
    EXPECT_EQ(value(ds), c);
    for (size_t i = 1; i < ds.size(); ++i)
      EXPECT_LT(ds[i].exponent + 1, ds[i - 1].exponent); // non-adjacent
  }
}

TEST(Csd, QuantizeKeepsAtMostKDigits) {
  for (int k = 1; k <= 4; ++k)
    for (int n = -300; n <= 300; n += 7) {
      mpq_class c = q(n, 37);
      mpq_class q = quantizeCsd(c, k, {-12, 8});
      EXPECT_LE(csdDigits(q).size(), static_cast<size_t>(k));
    }
  EXPECT_EQ(quantizeCsd(q(15, 4), 2, {-6, 3}), q(15, 4));
}

TEST(SnapPrinted, RestoresSbqValues) {
  EXPECT_EQ(snapPrintedSbq(q(1562, 100000), "0.01562"), q(1, 64));
  EXPECT_EQ(snapPrintedSbq(q(14062, 100000), "0.14062"), q(9, 64));
  // Not within half a printed digit of the grid: left alone.
  EXPECT_EQ(snapPrintedSbq(q(11903, 100000), "0.11903"), q(11903, 100000));
}

namespace {
/// The message of the UserError that parsing `text` throws, or "" when it parses.
std::string parseFailure(const std::string& text, Quantizer::Flag flag,
                         const std::string& range = "") {
  try {
    Quantizer::parse(text, flag, range);
  } catch (const UserError& e) {
    return e.what();
  }
  return "";
}
} // namespace

// The one quantiser parser: every --quant spelling reads back from its own spelling(), and
// --coeffs and --quant read the spellings they share to the same quantiser.
TEST(Quantizer, EverySpellingRoundTrips) {
  using F = Quantizer::Flag;
  for (const char* text : {"none", "sbq", "sbq:-6:7", "sbq:-2:1", "csd:1", "csd:2", "csd:8",
                           "csd:3:-12:4", "fixed:0", "fixed:8", "fixed:30"}) {
    Quantizer q = Quantizer::parse(text, F::Quant);
    EXPECT_EQ(Quantizer::parse(q.spelling(), F::Quant), q) << text << " -> " << q.spelling();
  }
  EXPECT_EQ(Quantizer::parse("sbq:-6:7", F::Quant).spelling(), "sbq:-6:7");
  EXPECT_EQ(Quantizer::parse("none", F::Quant).spelling(), "none");
  EXPECT_FALSE(Quantizer::parse("none", F::Quant).enabled());
  EXPECT_FALSE(Quantizer::parse("keep", F::Coeffs).enabled());
  // The same sbq for both flags: compile's --sbq-range is distill's MIN:MAX.
  EXPECT_EQ(Quantizer::parse("sbq", F::Coeffs), Quantizer::parse("sbq", F::Quant));
  EXPECT_EQ(Quantizer::parse("sbq", F::Coeffs, "-6:7"), Quantizer::parse("sbq:-6:7", F::Quant));
  // csd's default exponents differ by flag (as they always have): [-24, 15] for compile.
  EXPECT_EQ(Quantizer::parse("csd:2", F::Coeffs), Quantizer::parse("csd:2:-24:15", F::Quant));
  EXPECT_EQ(Quantizer::parse("csd:2", F::Quant), Quantizer::parse("csd:2:-6:3", F::Quant));
  EXPECT_EQ(Quantizer::parse("csd:2", F::Coeffs, "-6:3").describe(), "csd:2[2^-6..2^3]");
  EXPECT_EQ(Quantizer::parse("sbq", F::Coeffs).describe(), "sbq[2^-6..2^3]");
  EXPECT_EQ(Quantizer::parse("keep", F::Coeffs).describe(), "keep");
  // Values: the compiler's rules, the same through apply() and the double form.
  Quantizer sbq = Quantizer::parse("sbq", F::Quant);
  EXPECT_EQ(sbq.apply(q(13420, 100000)), q(9, 64));
  EXPECT_EQ(sbq(0.140), 0.140625);
  EXPECT_EQ(Quantizer::parse("fixed:2", F::Quant)(0.3), 0.25);
  EXPECT_EQ(Quantizer::parse("none", F::Quant)(0.3), 0.3);
}

TEST(Quantizer, EachFlagKeepsItsSpellingsAndMessages) {
  using F = Quantizer::Flag;
  std::string coeffs = "(expected keep, sbq or csd:K with K >= 1)";
  for (const char* bad :
       {"none", "sbq:-6:3", "csd:0", "csd:100", "csd:-1", "fixed:8", "csd:", "bogus", "keep:1"})
    EXPECT_NE(parseFailure(bad, F::Coeffs).find(coeffs), std::string::npos) << bad;
  EXPECT_EQ(parseFailure("csd:99", F::Coeffs), "");
  for (const char* bad : {"-6", "3:-6", "-49:3", "0:49", "-6:3:4", "a:b", "-6:3x"})
    EXPECT_NE(parseFailure("sbq", F::Coeffs, bad).find("expected MIN:MAX, e.g. -6:3"),
              std::string::npos)
        << bad;
  std::string quant = "expected none, sbq[:MIN:MAX], csd:K[:MIN:MAX] or fixed:F";
  for (const char* bad : {"keep", "float", "csd:0", "csd:9", "fixed:31", "fixed", "none:1"})
    EXPECT_NE(parseFailure(bad, F::Quant).find(quant), std::string::npos) << bad;
  EXPECT_NE(parseFailure("sbq:3:1", F::Quant).find("expected MIN:MAX exponents"),
            std::string::npos);
  EXPECT_NE(parseFailure("sbq:-6", F::Quant).find("expected MIN:MAX exponents"), std::string::npos);
  EXPECT_NE(parseFailure("sbq:x:3", F::Quant).find("'x' is not an integer"), std::string::npos);
}

// Found by fuzz_ir: a rational beyond the double range (an IR port bound of 10^400) made
// mpq_get_d return an infinity that the rounding step then fed back to GMP, which aborts.
TEST(Rational, ConversionsBeyondTheDoubleRangeSaturate) {
  mpq_class huge(mpz_class(1) << 2000);
  EXPECT_EQ(toDoubleDown(huge), DBL_MAX);
  EXPECT_EQ(toDoubleUp(huge), INFINITY);
  EXPECT_EQ(toDouble(huge), INFINITY);
  EXPECT_EQ(toDoubleDown(-huge), -INFINITY);
  EXPECT_EQ(toDoubleUp(-huge), -DBL_MAX);
  EXPECT_EQ(toDouble(-huge), -INFINITY);
  EXPECT_EQ(toDouble(mpq_class(3, 8)), 0.375);
}
