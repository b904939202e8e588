// The exact law model: decimal parsing, polynomials, PySINDy term order, SBQ and CSD.
#include "compiler/law/coefficients.h"
#include "compiler/law/polynomial.h"

#include <gtest/gtest.h>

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
