// The exhaustive tiling search (compiler/passes/factor_exact.h) against values derived by hand
// and from the addition-chain literature, and the greedy factoring pass against it.
#include "compiler/frontend/dialects.h"
#include "compiler/law/law.h"
#include "compiler/passes/factor_exact.h"
#include "compiler/passes/passes.h"
#include "support/random_law.h"

#include <gtest/gtest.h>

using namespace shiftlaw;

namespace {

Monomial mono(std::initializer_list<int> e) {
  Monomial m;
  for (int x : e)
    m.push_back(static_cast<uint16_t>(x));
  return m;
}

Law analyze(const std::string& text) {
  ParsedLaw parsed = parseLawText("t.law", text, {});
  return analyzeLaw(parsed);
}

int dagSize(const std::set<Monomial>& targets) {
  return static_cast<int>(passes::minProductDag(targets).size());
}

int exact(const std::string& text) {
  Law law = analyze(text);
  std::vector<Polynomial> polys;
  for (const auto& o : law.outputs)
    polys.push_back(o.poly);
  passes::ExactFactoring r = passes::exactFactoring(polys);
  EXPECT_TRUE(r.complete);
  return r.multiplies;
}

/// The multiplies build-dataflow really emits; exactBudget 0 leaves only the greedy factoring.
int emitted(const std::string& text, long exactBudget = passes::BuildOptions{}.exactBudget) {
  Law law = analyze(text);
  passes::BuildOptions b;
  b.exactBudget = exactBudget;
  b.top = "t";
  for (size_t i = 0; i < law.inputs.size(); ++i)
    b.inputFormats.push_back({16, 12});
  for (size_t o = 0; o < law.outputs.size(); ++o)
    b.outputFormats.push_back({16, 12});
  ir::Module m = passes::buildDataflow(law, b);
  int n = 0;
  for (const auto& op : m.ops)
    n += op.kind == ir::OpKind::Mul;
  return n;
}

// One variable: the smallest DAG for {x^n} is a shortest addition chain for n, l(n) (Knuth,
// TAOCP 4.6.3): l(2) = 1, l(3) = 2, l(4) = 2, l(15) = 5, l(23) = 6, l(31) = 7.
TEST(ProductDag, SingleMonomialsAreAdditionChains) {
  EXPECT_EQ(dagSize({mono({2})}), 1);
  EXPECT_EQ(dagSize({mono({3})}), 2);
  EXPECT_EQ(dagSize({mono({4})}), 2);
  EXPECT_EQ(dagSize({mono({15})}), 5);
  EXPECT_EQ(dagSize({mono({23})}), 6);
  EXPECT_EQ(dagSize({mono({31})}), 7);
}

// Sets: x^2 y and x^2 z share x^2 (3 products, not 4); x^3 y needs 3 (a degree-4 monomial
// from degree-1 inputs takes 2 doublings at best, and x^3 y has no square root).
TEST(ProductDag, SharedFactors) {
  EXPECT_EQ(dagSize({mono({2, 1, 0}), mono({2, 0, 1})}), 3);
  EXPECT_EQ(dagSize({mono({3, 1})}), 3);
  EXPECT_EQ(dagSize({mono({2, 2})}), 2); // xy, (xy)^2
  EXPECT_EQ(dagSize({mono({1, 1}), mono({2, 0}), mono({0, 2})}), 3);
}

// Hand-derived optima in the space.
TEST(ExactFactoring, HandDerivedOptima) {
  const std::string xyz = "input x in [-1,1]\ninput y in [-1,1]\ninput z in [-1,1]\n"
                          "output u in [-8,8]\n";
  EXPECT_EQ(exact(xyz + "u = x*y\n"), 1);
  EXPECT_EQ(exact(xyz + "u = 3*x - y + 0.5\n"), 0);
  EXPECT_EQ(exact(xyz + "u = x*y + x*z\n"), 1);       // x * (y + z)
  EXPECT_EQ(exact(xyz + "u = x^2 + x^3\n"), 2);       // degree 3 needs 2
  EXPECT_EQ(exact(xyz + "u = x^2*y + x^2*z\n"), 2);   // x * (x * (y + z))
  EXPECT_EQ(exact(xyz + "u = x*y + y*z + x*z\n"), 2); // x * (y + z) + y * z
  EXPECT_EQ(exact(xyz + "u = x^4 + y^4\n"), 4);       // x^2, x^4, y^2, y^4
  EXPECT_EQ(exact(xyz + "u = x^3 + x^2 + x*y\n"), 2); // x * (x * (x + 1) + y)
}

// The example: the thesis's 13-term law needs at most 8 (three Horner steps in x and
// y^2, y^3, y^2 z, z^2, z^3); the exact optimum of the space, and the pass reaches it.
TEST(ExactFactoring, ThesisLaw) {
  const std::string law =
      "input x in [-3.1, 0.5]\ninput y in [-2.7, 2.9]\ninput z in [-3.8, 3.8]\n"
      "output u in [-2, 2]\n"
      "u = 0.125 - y - 1.25*z - 2.5*x*y - 3*x*z + 0.625*x^2*y - 1.5*x^2*z + 0.140625*y^2*z"
      " - 0.3125*z^3 + 0.46875*x^3*y - 0.21875*x^3*z + 0.25*x*y^3 - 0.09375*x*z^3\n";
  int best = exact(law);
  EXPECT_LE(best, 8);
  EXPECT_EQ(emitted(law, 0), best); // the greedy factoring alone reaches it
}

// Random small laws. The optimum never exceeds what build-dataflow emits (its programs are in
// the space, so a violation is a bug in one of the two); when the plan's search finished, the
// emitted count is the optimum; and the greedy factoring alone is measured against it.
TEST(ExactFactoring, PassAgainstOptimumOnRandomLaws) {
  int total = 0, greedyOptimal = 0, proven = 0, worstGap = 0;
  for (uint64_t seed = 1; seed <= 150; ++seed) {
    shiftlaw::testing::RandomLawShape shape;
    shape.inputs = 3;
    shape.outputs = 1 + static_cast<int>(seed % 2);
    shape.terms = 7;
    shape.degree = 4;
    std::string text = shiftlaw::testing::randomLaw(seed, shape);
    int best = exact(text), greedy = emitted(text, 0), pass = emitted(text);
    EXPECT_LE(best, greedy) << text;
    EXPECT_LE(best, pass) << text;
    passes::FactoringPlan plan = passes::planFactoring(
        analyze(text), passes::BuildOptions::Factoring::Auto, passes::BuildOptions{}.exactBudget);
    if (plan.provenOptimal) {
      ++proven;
      EXPECT_EQ(pass, best) << text;
      EXPECT_EQ(plan.multiplies, best) << text;
    }
    greedyOptimal += greedy == best;
    worstGap = std::max(worstGap, greedy - best);
    ++total;
  }
  std::printf("search finished within the compile budget on %d of %d laws; greedy alone optimal "
              "on %d, worst gap %d multiplies\n",
              proven, total, greedyOptimal, worstGap);
  EXPECT_GE(proven, total * 3 / 4);         // the compile-time budget covers most small laws
  EXPECT_GE(greedyOptimal, total * 6 / 10); // measured 105 of 150
}

// The work is bounded on laws built to explode it: many outputs whose options multiply.
TEST(ExactFactoring, BudgetBoundsTheWork) {
  std::string law = "input x in [-1,1]\ninput y in [-1,1]\ninput z in [-1,1]\n";
  for (int o = 0; o < 8; ++o)
    law += "output u" + std::to_string(o) + " in [-8,8]\n";
  for (int o = 0; o < 8; ++o)
    law += "u" + std::to_string(o) + " = x*y*z + x^2*y + y^2*z + x*z^2 + x^" +
           std::to_string(2 + o % 3) + "*y*z\n";
  Law l = analyze(law);
  std::vector<Polynomial> polys;
  for (const auto& out : l.outputs)
    polys.push_back(out.poly);
  passes::ExactFactoring r = passes::exactFactoring(polys, 30'000);
  EXPECT_FALSE(r.complete);
  EXPECT_LE(r.configurations, 30'001);
  EXPECT_GT(emitted(law), 0); // build-dataflow falls back to the greedy forms
}

} // namespace
