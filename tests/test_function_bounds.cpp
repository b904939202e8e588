// The function planner's bound for every argument range and scale (issue 32): random one-input
// laws with sin, cos and tanh of affine arguments, of scales from 1/100 to 1000 and ranges from
// a hundredth to hundreds of radians, compiled by the whole driver at per-node and global
// precision, with tables and with CORDICs, and every input code checked against L_impl
// evaluated here in long double (independently of the compiler and of MPFR).
//
// Before range reduction (docs/fixed-point.md, "Range reduction"), half of such laws stopped
// with an internal error: a table spanning a wide argument at 1024 entries had a bound too large
// for the approx op's 64-bit field.
#include "compiler/driver/compile.h"
#include "support/diagnostics.h"
#include "support/ir_interp.h"

#include <fmt/format.h>
#include <gmpxx.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

using namespace shiftlaw;
using shiftlaw::testing::i128;

namespace {

/// One random law: u = k1 f1(a1 x + b1) [+ k2 f2(a2 x + b2)], x in [lo, hi].
struct RandomLaw {
  std::string text;
  bool trig = false; ///< has a sin or cos (a CORDIC applies)
};

RandomLaw randomLaw(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0, 1);
  auto logUniform = [&](double lo, double hi) {
    return std::exp(std::log(lo) + unit(rng) * (std::log(hi) - std::log(lo)));
  };
  double halfWidth = logUniform(0.01, 100), centre = (unit(rng) - 0.5) * 4 * halfWidth;
  if (unit(rng) < 0.3) centre = 0;
  RandomLaw law;
  std::string body;
  int terms = unit(rng) < 0.7 ? 1 : 2;
  const char* names[] = {"sin", "cos", "tanh"};
  for (int t = 0; t < terms; ++t) {
    int f = static_cast<int>(unit(rng) * 3) % 3;
    law.trig = law.trig || f < 2;
    // The argument's scale, so a x spans from a hundredth of a radian to about 10^4.
    double a = logUniform(0.01, 1000) * (unit(rng) < 0.5 ? -1 : 1);
    double b = unit(rng) < 0.5 ? 0 : (unit(rng) - 0.5) * 10;
    double k = t == 0 ? 1 : 0.5;
    body += fmt::format("{}{:.4g}*{}({:.5g}*x + {:.4g})", t ? " + " : "", k, names[f], a, b);
  }
  law.text = fmt::format("input x in [{:.5g}, {:.5g}]\noutput u in [-2, 2]\nu = {}\n",
                         centre - halfWidth, centre + halfWidth, body);
  return law;
}

long double value(const std::string& exact) {
  return static_cast<long double>(mpq_class(exact).get_d()); // dyadic, at most 53 bits
}

long double evaluate(const runtime::LawPolynomial& p, const std::vector<long double>& vars) {
  long double sum = 0;
  for (const auto& term : p) {
    long double v = value(term.coefficient);
    for (size_t i = 0; i < term.exponents.size(); ++i)
      for (int k = 0; k < term.exponents[i]; ++k)
        v *= vars[i];
    sum += v;
  }
  return sum;
}

long double reference(const std::string& f, long double x) {
  return f == "sin" ? sinl(x) : f == "cos" ? cosl(x) : tanhl(x);
}

/// The worst |fixed - clip(L_impl)| over every input code, as a fraction of the bound.
double worstOverBound(const CompiledDesign& d) {
  const ir::Module& m = d.module;
  const ir::Port& in = m.inputs[0];
  const ir::Port& out = m.outputs[0];
  long double ulp = ldexpl(1.0L, -in.format.frac);
  long double lo = ceill(in.qlo.get_d() / ulp) * ulp, hi = floorl(in.qhi.get_d() / ulp) * ulp;
  int64_t limit = int64_t(1) << (in.format.width - 1);
  double worst = 0;
  for (int64_t code = -limit; code < limit; ++code) {
    std::vector<long double> vars{std::clamp<long double>(code * ulp, lo, hi)};
    for (const auto& f : d.law.implementedFunctions)
      vars.push_back(reference(f.function, evaluate(f.argument, vars)));
    long double want = std::clamp<long double>(evaluate(d.law.implemented[0], vars),
                                               out.qlo.get_d(), out.qhi.get_d());
    i128 got = shiftlaw::testing::interpret(m, {code})[0];
    double err =
        static_cast<double>(fabsl(ldexpl(static_cast<long double>(got), -out.format.frac) - want));
    // 1e-15: the long-double reference's own error.
    EXPECT_LE(err, d.errorBound + 1e-15) << "input code " << code;
    if (err > d.errorBound + 1e-15) return err / d.errorBound;
    worst = std::max(worst, err / d.errorBound);
  }
  return worst;
}

} // namespace

using Functions = passes::BuildOptions::Functions;

/// One precision mode and one way to build sin and cos: four tests, so ctest runs them side by
/// side. Each compiles the same 200 laws.
class FunctionBounds : public ::testing::TestWithParam<std::tuple<bool, Functions>> {};

TEST_P(FunctionBounds, EveryCodeOfRandomLawsIsWithinTheBound) {
  auto [perNode, functions] = GetParam();
  std::mt19937_64 rng(32);
  int laws = 0, compiled = 0, cordicLimits = 0;
  long codes = 0;
  double worst = 0;
  for (int i = 0; i < 200; ++i) {
    RandomLaw law = randomLaw(rng);
    // Ports of 8 to 12 bits: every code is checked, and G spans a range of precisions.
    int width = 8 + static_cast<int>(rng() % 5);
    if (functions == Functions::Cordic && !law.trig) continue;
    ++laws;
    CompileOptions o;
    o.defaultWidth = width;
    o.perNodePrecision = perNode;
    o.functions = functions;
    SCOPED_TRACE(fmt::format("law {} ({}-bit ports):\n{}", i, width, law.text));
    try {
      CompiledDesign d = compileLawText("random.law", law.text, o);
      worst = std::max(worst, worstOverBound(d));
      codes += long(1) << width;
      ++compiled;
    } catch (const UserError& e) {
      // A CORDIC turns through at most 64 quarter turns; a table has no such limit.
      ASSERT_EQ(functions, Functions::Cordic) << e.what();
      ASSERT_EQ(e.code(), "E-limit") << e.what();
      ++cordicLimits;
    }
  }
  EXPECT_LE(worst, 1.0);
  EXPECT_GT(worst, 0.5) << "sound, but no law comes near its bound";
  EXPECT_GT(compiled, functions == Functions::Table ? 199 : 50);
  std::cout << fmt::format("{} laws, {} designs, {} input codes; worst error / bound {:.3f}; {} "
                           "CORDICs beyond 64 quarter turns\n",
                           laws, compiled, codes, worst, cordicLimits);
}

INSTANTIATE_TEST_SUITE_P(Random, FunctionBounds,
                         ::testing::Combine(::testing::Bool(),
                                            ::testing::Values(Functions::Table, Functions::Cordic)),
                         [](const auto& info) {
                           return std::string(std::get<0>(info.param) ? "PerNode" : "Global") +
                                  (std::get<1>(info.param) == Functions::Table ? "Tables"
                                                                               : "Cordics");
                         });
