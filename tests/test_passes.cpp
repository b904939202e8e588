// Every pass, on its own: semantics preserved (the stand-in for yosys's equiv_opt), structure
// as promised, idempotence, sound widths and a sound error bound.
#include "compiler/backend/backend.h"
#include "compiler/driver/compile.h"
#include "compiler/frontend/dialects.h"
#include "compiler/passes/passes.h"
#include "compiler/passes/pipeline_schedule.h"
#include "runtime/tape.h"
#include "support/ir_interp.h"
#include "support/random_law.h"

#include <gtest/gtest.h>

#include <random>

using namespace shiftlaw;
using namespace shiftlaw::ir;
using shiftlaw::testing::i128;

namespace {

struct Lowered {
  Law law, impl;
  passes::BuildOptions build;
};

Lowered prepare(const std::string& text, int internalFrac, int inputWidth = 10,
                passes::BuildOptions::Factoring factoring = passes::BuildOptions::Factoring::Auto) {
  ParsedLaw parsed = parseLawText("t.law", text, {});
  Lowered l{analyzeLaw(parsed), Law{}, {}};
  l.impl = implementCoefficients(l.law, CoeffPolicy{}, 24).law;
  l.build.top = "t";
  for (const auto& in : l.law.inputs) {
    int frac = 0;
    while (true) {
      mpq_class lim = pow2(inputWidth - 1 - (frac + 1));
      if (!(abs(in.lo) <= lim && abs(in.hi) < lim)) break;
      ++frac;
    }
    l.build.inputFormats.push_back({inputWidth, frac});
  }
  for (size_t o = 0; o < l.law.outputs.size(); ++o)
    l.build.outputFormats.push_back({16, 12});
  l.build.internalFrac = internalFrac;
  l.build.factoring = factoring;
  return l;
}

/// Input vectors: every vector when the box is small, else corners plus seeded random ones.
std::vector<std::vector<int64_t>> vectors(const Module& m, size_t random = 3000) {
  std::vector<std::pair<int64_t, int64_t>> box;
  for (const auto& p : m.inputs) {
    int w = p.format.width;
    box.push_back({-(int64_t(1) << (w - 1)), (int64_t(1) << (w - 1)) - 1});
  }
  std::vector<std::vector<int64_t>> out;
  uint64_t total = 1;
  for (auto [lo, hi] : box)
    total *= static_cast<uint64_t>(hi - lo + 1);
  if (total <= 70000) {
    std::vector<int64_t> v;
    for (auto [lo, hi] : box)
      v.push_back(lo);
    while (true) {
      out.push_back(v);
      size_t i = 0;
      while (i < v.size() && v[i] == box[i].second)
        v[i] = box[i].first, ++i;
      if (i == v.size()) break;
      ++v[i];
    }
    return out;
  }
  std::mt19937_64 rng(7);
  for (uint64_t c = 0; c < (uint64_t(1) << box.size()); ++c) {
    std::vector<int64_t> v;
    for (size_t i = 0; i < box.size(); ++i)
      v.push_back((c >> i) & 1 ? box[i].second : box[i].first);
    out.push_back(v);
  }
  for (size_t k = 0; k < random; ++k) {
    std::vector<int64_t> v;
    for (auto [lo, hi] : box)
      v.push_back(std::uniform_int_distribution<int64_t>(lo, hi)(rng));
    out.push_back(v);
  }
  return out;
}

void expectEquivalent(const Module& before, const Module& after, const std::string& what) {
  for (const auto& v : vectors(before)) {
    std::vector<i128> a = shiftlaw::testing::interpret(before, v),
                      b = shiftlaw::testing::interpret(after, v);
    for (size_t k = 0; k < a.size(); ++k)
      ASSERT_TRUE(a[k] == b[k]) << what << " changed output " << k << " at vector " << v[0];
  }
}

size_t count(const Module& m, OpKind k) {
  return static_cast<size_t>(
      std::count_if(m.ops.begin(), m.ops.end(), [&](const Op& o) { return o.kind == k; }));
}

const char* kThesis = R"(input x in [-3.1, 0.5]
input y in [-2.7, 2.9]
input z in [-3.8, 3.8]
output u in [-2, 2]
u = (0.125 - y - 1.25*z - 2.5*x*y - 3*x*z + 0.625*x^2*y - 1.5*x^2*z + 0.140625*y^2*z
     - 0.3125*z^3 + 0.46875*x^3*y - 0.21875*x^3*z + 0.25*x*y^3 - 0.09375*x*z^3)
)";

std::vector<std::string> corpus() {
  std::vector<std::string> laws = {
      kThesis, "input a in [-1, 1]\ninput b in [-2, 2]\noutput u in [-4, 4]\n"
               "output v in [-1, 1]\nlet n = (a - 0.3) / 0.7\nu = n^2*b - 3*n + a*b\n"
               "v = 0.1 - n*b + 0.75*a*b\n"};
  for (uint64_t s = 1; s <= 6; ++s)
    laws.push_back(shiftlaw::testing::randomLaw(s, {3, 2, 14, 4, s % 2 == 0}));
  return laws;
}

TEST(Passes, EachPassPreservesTheNumbers) {
  for (const auto& text : corpus()) {
    for (int g : {4, 9}) {
      Lowered l = prepare(text, g, 6);
      Module m0 = passes::buildDataflow(l.impl, l.build);
      verify(m0, "build-dataflow");
      Module m1 = passes::lowerConstMul(m0);
      verify(m1, "lower-const-mul");
      expectEquivalent(m0, m1, "lower-const-mul");
      Module m2 = passes::balanceSums(m1);
      verify(m2, "balance-sums");
      expectEquivalent(m1, m2, "balance-sums");
      Module m3 = passes::dce(m2);
      expectEquivalent(m2, m3, "dce");
      Module m4 = passes::centerRounding(m3);
      Module m5 = passes::inferWidths(m4);
      verify(m5, "infer-widths");
      expectEquivalent(m4, m5, "infer-widths");
      passes::PipelineInfo info;
      Module m6 = passes::pipeline(m5, info);
      verify(m6, "pipeline");
      expectEquivalent(m5, m6, "pipeline");
    }
  }
}

TEST(Passes, LowerConstMulLeavesNoConstantMultiply) {
  Lowered l = prepare(kThesis, 10);
  Module m0 = passes::buildDataflow(l.impl, l.build);
  // 13 terms: y is a plain leaf (coefficient -1 -> neg), the constant term is a const; the
  // other 11 terms multiply by a constant.
  EXPECT_EQ(count(m0, OpKind::CMul), 11u);
  Module m1 = passes::lowerConstMul(m0);
  EXPECT_EQ(count(m1, OpKind::CMul), 0u);
  EXPECT_EQ(count(m1, OpKind::Mul), count(m0, OpKind::Mul));
}

TEST(Passes, ProductsAreShared) {
  // Flat products: x^2 y, x^3 and x^2 share x^2: three multiplies (x^2, x^2*y, x^2*x).
  Lowered l = prepare("input x in [-1, 1]\ninput y in [-1, 1]\noutput u in [-4, 4]\n"
                      "u = x^2*y + x^3 + 0.5*x^2\n",
                      10, 10, passes::BuildOptions::Factoring::Products);
  Module m = passes::dce(
      passes::balanceSums(passes::lowerConstMul(passes::buildDataflow(l.impl, l.build))));
  EXPECT_EQ(count(m, OpKind::Mul), 3u);
  // Two outputs using the same product compute it once.
  Lowered two =
      prepare("input x in [-1, 1]\ninput y in [-1, 1]\noutput u in [-4, 4]\noutput v in [-4, 4]\n"
              "u = x*y\nv = 0.5 - x*y\n",
              10);
  Module m2 = passes::buildDataflow(two.impl, two.build);
  EXPECT_EQ(count(m2, OpKind::Mul), 1u);
}

TEST(Passes, HornerFactoringSavesMultiplies) {
  // x^2 y + x^3 + 0.5 x^2 = x (x (y + x + 0.5)): two multiplies instead of three.
  Lowered small = prepare("input x in [-1, 1]\ninput y in [-1, 1]\noutput u in [-4, 4]\n"
                          "u = x^2*y + x^3 + 0.5*x^2\n",
                          10);
  EXPECT_EQ(count(passes::buildDataflow(small.impl, small.build), OpKind::Mul), 2u);
  // The thesis law: x (P1 + x (P2 + x P3)) + P0 with the y^2, y^3, y^2 z, z^2, z^3 products needs
  // 8 (the issue's count); the greedy factoring with look-ahead finds 7.
  Lowered thesis = prepare(kThesis, 10);
  Module m = passes::buildDataflow(thesis.impl, thesis.build);
  EXPECT_LE(count(m, OpKind::Mul), 8u);
  EXPECT_EQ(count(m, OpKind::Mul), 7u);
  // Every factoring computes the same law (up to the rounding the error bound covers): exact
  // at high precision.
  Lowered flat = prepare(kThesis, 40, 8, passes::BuildOptions::Factoring::Products);
  Lowered horner = prepare(kThesis, 40, 8, passes::BuildOptions::Factoring::Horner);
  Module a = passes::buildDataflow(flat.impl, flat.build),
         b = passes::buildDataflow(horner.impl, horner.build);
  expectEquivalent(a, b, "factoring");
}

TEST(Passes, BalanceSumsIsBalancedAndIdempotent) {
  Lowered l = prepare(
      "input x in [-1, 1]\noutput u in [-64, 64]\nu = 0.5 - x + 3*x^2 - 7*x^3 + 0.25*x^4\n", 10);
  Module m1 = passes::dce(
      passes::balanceSums(passes::lowerConstMul(passes::buildDataflow(l.impl, l.build))));
  Module m2 = passes::dce(passes::balanceSums(m1));
  EXPECT_EQ(print(m1), print(m2));
  EXPECT_LE(count(m1, OpKind::Neg), 1u);
  // Adder count = leaves - 1: 0.5, -x, 3x^2 = 4x^2 - x^2 (2 leaves), -7x^3 = -8x^3 + x^3 (2),
  // 0.25 x^4 (1): 7 leaves, 6 two-input add/sub.
  EXPECT_EQ(count(m1, OpKind::Add) + count(m1, OpKind::Sub), 6u);
}

TEST(Passes, WidthsHoldEveryIntermediateValue) {
  for (const auto& text : corpus()) {
    Lowered l = prepare(text, 8, 6);
    Module m = passes::inferWidths(passes::centerRounding(passes::dce(
        passes::balanceSums(passes::lowerConstMul(passes::buildDataflow(l.impl, l.build))))));
    std::vector<i128> all;
    for (const auto& v : vectors(m, 2000)) {
      shiftlaw::testing::interpret(m, v, &all);
      for (uint32_t i = 0; i < m.size(); ++i) {
        const Op& op = m.ops[i];
        if (op.kind == OpKind::Output) continue;
        i128 lim = i128(1) << (op.type.width - 1);
        ASSERT_TRUE(all[i] >= -lim && all[i] < lim)
            << "value %" << i << " overflows fix<" << op.type.width << ">";
      }
    }
  }
}

// The largest |fixed - clip(L_impl(xq))| of each output over vectors(m): L_impl evaluated
// exactly here from the law, independently of the IR.
std::vector<double> observedErrors(const Lowered& l, const Module& m) {
  std::vector<Polynomial> exact = l.impl.expandedOutputs();
  std::vector<double> worst(exact.size(), 0);
  for (const auto& v : vectors(m)) {
    std::vector<i128> out = shiftlaw::testing::interpret(m, v);
    std::vector<mpq_class> point;
    for (size_t i = 0; i < v.size(); ++i)
      point.push_back(mpq_class(static_cast<long>(v[i])) * pow2(-m.inputs[i].format.frac));
    // Inputs saturate to the representable part of their range before the law sees them.
    for (size_t i = 0; i < v.size(); ++i) {
      mpq_class grid = pow2(-m.inputs[i].format.frac);
      mpq_class lo = l.law.inputs[i].lo / grid, hi = l.law.inputs[i].hi / grid;
      mpz_class qlo, qhi;
      mpz_cdiv_q(qlo.get_mpz_t(), lo.get_num().get_mpz_t(), lo.get_den().get_mpz_t());
      mpz_fdiv_q(qhi.get_mpz_t(), hi.get_num().get_mpz_t(), hi.get_den().get_mpz_t());
      if (point[i] < qlo * grid) point[i] = qlo * grid;
      if (point[i] > qhi * grid) point[i] = qhi * grid;
    }
    for (size_t k = 0; k < exact.size(); ++k) {
      mpq_class want = exact[k].evaluate(point);
      const Signal& s = l.law.outputs[k].signal;
      if (want < s.lo) want = s.lo;
      if (want > s.hi) want = s.hi;
      mpq_class got = mpq_class(static_cast<long>(out[k])) * pow2(-l.build.outputFormats[k].frac);
      worst[k] = std::max(worst[k], toDoubleUp(abs(got - want)));
    }
  }
  return worst;
}

TEST(Passes, ErrorBoundIsSoundAndCenteringHelps) {
  // Exhaustive over 6-bit inputs: |fixed - clip(L_impl(xq))| <= error_bound, with L_impl
  // evaluated exactly here from the law, independently of the IR.
  int tighter = 0; // outputs whose subdivided bound beats the whole box's
  for (const auto& text : corpus()) {
    Lowered l = prepare(text, 7, 6);
    Module base = passes::dce(
        passes::balanceSums(passes::lowerConstMul(passes::buildDataflow(l.impl, l.build))));
    Module centred = passes::centerRounding(base);
    passes::ErrorInfo eBase = passes::errorAnalysis(base),
                      eCentred = passes::errorAnalysis(centred);
    // The bound compile reports: the analysis over sub-boxes, never looser than on the box.
    std::vector<double> sub = passes::subdividedBound(centred);
    std::vector<Polynomial> exact = l.impl.expandedOutputs();
    // One ulp of each output's accumulator: centring keeps the offset >= 1 (a registered
    // rounding, center_rounding.cpp), which may cost that where the best offset is 0.
    std::vector<double> accUlp(exact.size(), 0);
    for (const Op& op : centred.ops)
      if (op.kind == OpKind::Output && centred.op(op.a).kind == OpKind::Sat) {
        const Op& round = centred.op(centred.op(op.a).a);
        if (round.kind == OpKind::Trunc)
          accUlp[static_cast<size_t>(op.imm0)] = std::ldexp(1.0, -centred.op(round.a).type.frac);
      }
    for (size_t k = 0; k < exact.size(); ++k) {
      EXPECT_LE(eCentred.outputBound[k], eBase.outputBound[k] + accUlp[k] + 1e-12);
      EXPECT_LE(sub[k], eCentred.outputBound[k]);
      tighter += sub[k] < eCentred.outputBound[k];
    }
    double worst = 0;
    std::vector<double> observed = observedErrors(l, centred);
    for (size_t k = 0; k < exact.size(); ++k) {
      worst = std::max(worst, observed[k] / eCentred.outputBound[k]);
      EXPECT_LE(observed[k], eCentred.outputBound[k]) << text;
      EXPECT_LE(observed[k], sub[k]) << text << ": the subdivided bound is not sound";
    }
    EXPECT_GT(worst, 0.2) << "the bound is sound but suspiciously loose";
  }
  EXPECT_GT(tighter, 0) << "subdivision never tightened a bound of the corpus";
}

TEST(Passes, PerNodePrecisionMeetsTheTargetWithFewerBitsAndStaysSound) {
  // From a generous G with a target half again its bound, the allocation must spend the slack:
  // fewer datapath bits, every bound within target, and no observed error above the bound
  // (exhaustive over the corpus's narrow inputs).
  int leaner = 0;
  for (const auto& text : corpus()) {
    Lowered l = prepare(text, 9, 7);
    Module base = passes::centerRounding(passes::dce(
        passes::balanceSums(passes::lowerConstMul(passes::buildDataflow(l.impl, l.build)))));
    std::vector<double> target = passes::subdividedBound(base);
    for (double& t : target)
      t *= 1.5;
    passes::AllocationInfo info;
    Module m = passes::allocatePrecision(base, target, 0, 0, &info);
    ir::verify(m, "allocate-precision");
    std::vector<double> bound = passes::subdividedBound(m), observed = observedErrors(l, m);
    for (size_t k = 0; k < bound.size(); ++k) {
      EXPECT_LE(bound[k], target[k]) << text;
      EXPECT_LE(observed[k], bound[k]) << text << ": the allocated design's bound is not sound";
    }
    EXPECT_LE(info.bitsAfter, info.bitsBefore) << text;
    leaner += info.bitsAfter < info.bitsBefore;
  }
  EXPECT_GT(leaner, 0) << "the allocation never saved a bit on the corpus";
}

TEST(Passes, PerNodePrecisionStopsAtItsWorkBudgetOnALargeLawAndStaysWithinTarget) {
  // A degree-8 law in four inputs lowers to hundreds of ops: the descents stop at their work
  // budget (once 12 s of compile, now a fraction of one), and what they leave still meets the
  // target and costs no more than G. A small law stays well within the budget.
  auto allocate = [](const std::string& text, passes::AllocationInfo& info) {
    Lowered l = prepare(text, 14, 12);
    Module base = passes::centerRounding(passes::dce(
        passes::balanceSums(passes::lowerConstMul(passes::buildDataflow(l.impl, l.build)))));
    std::vector<double> target = passes::subdividedBound(base);
    for (double& t : target)
      t *= 1.5;
    Module m = passes::allocatePrecision(base, target, 0, 0, &info);
    ir::verify(m, "allocate-precision");
    std::vector<double> bound = passes::subdividedBound(m);
    for (size_t k = 0; k < bound.size(); ++k)
      EXPECT_LE(bound[k], target[k]) << text;
    EXPECT_LE(info.bitsAfter, info.bitsBefore) << text;
    return base.size();
  };
  passes::AllocationInfo large, small;
  size_t ops = allocate("input a in [-1, 1]\ninput b in [-1, 1]\ninput c in [-1, 1]\n"
                        "input d in [-1, 1]\noutput u in [-2, 2]\n"
                        "u = 2^-12 * (a + b + c + d + 1)^8\n",
                        large);
  EXPECT_GT(ops, 300u);
  EXPECT_TRUE(large.workBudgetReached);
  allocate("input x in [-1, 1]\ninput y in [-1, 1]\noutput u in [-4, 4]\n"
           "u = 0.3*x - 1.75*y + 0.6*x*y^2\n",
           small);
  EXPECT_FALSE(small.workBudgetReached);
  EXPECT_LT(small.bitsAfter, small.bitsBefore);
}

TEST(Passes, FloorsOfOneValueCancelInTheBound) {
  // u = floor(x/4) - floor(x/8) on the grid 2^-6 (v = 64 x): the floors drop bits 0..1 and
  // 0..2 of v, so 2^9 (fixed - exact) = 8 floor(v/4) - 8 floor(v/8) - v, which lies in
  // [-3, 4] (v = 3 and v = 4). Two intervals add to [-6, 7]; the shared bits give 4 exactly.
  Module m = parseModule(R"(module @t {
  port input "x" : fix<10,6> in [-8, 8]
  port output "u" : fix<9,6> in [-2, 2]
  stage const-muls-lowered
  %0 = input "x" : fix<10,6>
  %1 = sat %0, -512, 511 : fix<10,6>
  %2 = shift %1, -2 : fix<10,8>
  %3 = trunc %2 : fix<8,6>
  %4 = shift %1, -3 : fix<10,9>
  %5 = trunc %4 : fix<7,6>
  %6 = sub %3, %5 : fix<9,6>
  %7 = sat %6, -128, 128 : fix<9,6>
  output "u" %7
}
)");
  ir::verify(m, "test");
  int64_t worst = 0;
  for (int64_t v = -512; v <= 511; ++v) {
    auto floorDiv = [](int64_t a, int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); };
    worst = std::max(worst, std::abs(8 * floorDiv(v, 4) - 8 * floorDiv(v, 8) - v));
  }
  EXPECT_EQ(worst, 4);
  EXPECT_EQ(passes::errorAnalysis(m).outputBound[0], 4.0 / 512);
}

TEST(Passes, TheLowBitsOfASquareTakeOnlyTheSquaresPatterns) {
  // u = floor(x^2 to 2^-5) on the grid 2^-4 (v = 16 x): the floor drops bits 0..2 of v^2, and
  // v^2 mod 8 is 0, 1 or 4, never 7: the error is at most 4 of 2^-8, not 7.
  Module m = parseModule(R"(module @t {
  port input "x" : fix<8,4> in [-8, 8]
  port output "u" : fix<13,5> in [0, 64]
  stage const-muls-lowered
  %0 = input "x" : fix<8,4>
  %1 = sat %0, -128, 127 : fix<8,4>
  %2 = mul %1, %1 : fix<16,8>
  %3 = trunc %2 : fix<13,5>
  %4 = sat %3, 0, 2048 : fix<13,5>
  output "u" %4
}
)");
  ir::verify(m, "test");
  int64_t worst = 0;
  for (int64_t v = -128; v <= 127; ++v)
    worst = std::max(worst, v * v % 8);
  EXPECT_EQ(worst, 4);
  EXPECT_EQ(passes::errorAnalysis(m).outputBound[0], 4.0 / 256);
}

TEST(Passes, WhereBothSidesSaturateOnlyTheGapIsError) {
  // u = clip(floor(x/2 to 2^-4), -1, 1): where x >= 4 the exact value is >= 2 and the fixed one
  // >= 2 - 1/32, so both clamp to 1 and the error is 0; over the whole box, one dropped bit.
  Module m = parseModule(R"(module @t {
  port input "x" : fix<8,4> in [-8, 8]
  port output "u" : fix<7,4> in [-1, 1]
  stage const-muls-lowered
  %0 = input "x" : fix<8,4>
  %1 = sat %0, -128, 127 : fix<8,4>
  %2 = shift %1, -1 : fix<8,5>
  %3 = trunc %2 : fix<7,4>
  %4 = sat %3, -16, 16 : fix<7,4>
  output "u" %4
}
)");
  ir::verify(m, "test");
  EXPECT_EQ(passes::errorAnalysis(m).outputBound[0], 1.0 / 32);
  std::vector<passes::RealInterval> saturated{{4, 127.0 / 16}};
  EXPECT_EQ(passes::errorAnalysis(m, &saturated).outputBound[0], 0.0);
  // And the branch and bound finds it: only the unsaturated middle keeps the floor's error.
  std::vector<passes::BoundBox> worst;
  passes::subdividedBound(m, 64, &worst);
  ASSERT_FALSE(worst.empty());
  EXPECT_LT(worst[0].ranges[0].lo, 2.5);
  EXPECT_GT(worst[0].ranges[0].hi, -2.5);
}

TEST(Passes, MoreSubdivisionNeverLoosensTheBound) {
  for (const auto& text : corpus()) {
    Lowered l = prepare(text, 9, 8);
    Module m = passes::centerRounding(passes::dce(
        passes::balanceSums(passes::lowerConstMul(passes::buildDataflow(l.impl, l.build)))));
    std::vector<double> coarse = passes::subdividedBound(m, 64),
                        fine = passes::subdividedBound(m, 1024),
                        whole = passes::errorAnalysis(m).outputBound;
    for (size_t k = 0; k < fine.size(); ++k) {
      EXPECT_LE(coarse[k], whole[k]) << text;
      EXPECT_LE(fine[k], coarse[k]) << text;
    }
  }
}

TEST(Passes, AnOffsetOnARoundingThatDropsNoBitsIsAnError) {
  // floor((x + 3 ulp) / 2^0) = x + 3 ulp: exactly 3 ulp of error (allocate-precision once left
  // such an offset behind, and the analysis counted an offset only where bits were dropped).
  Module m = parseModule(R"(module @t {
  port input "x" : fix<8,4> in [-4, 4]
  port output "u" : fix<10,4> in [-16, 16]
  stage const-muls-lowered
  %0 = input "x" : fix<8,4>
  %1 = sat %0, -64, 64 : fix<8,4>
  %2 = trunc %1 offset 3 : fix<9,4>
  %3 = sat %2, -256, 256 : fix<10,4>
  output "u" %3
}
)");
  ir::verify(m, "test");
  passes::ErrorInfo e = passes::errorAnalysis(m);
  EXPECT_EQ(e.outputBound[0], 3.0 / 16);
  // And centring sets it back to 0: there is nothing to round.
  EXPECT_EQ(passes::errorAnalysis(passes::centerRounding(m)).outputBound[0], 0.0);
}

TEST(Passes, PipelineScheduleNeedsNoMoreDelayBitsThanAsap) {
  // The pipelined module's reg bits are exactly what the schedule claims, and never more than
  // the as-soon-as-possible schedule's; on a law whose linear part (three shifted copies of y,
  // wider than y) waits for x^4, computing it late must save delay bits.
  std::vector<std::string> laws = corpus();
  laws.push_back("input x in [-1, 1]\ninput y in [-1, 1]\noutput u in [-4, 4]\n"
                 "u = 0.9*x^4 + 1.75*y\n");
  bool savedOnTheLinearPart = false;
  for (const auto& text : laws) {
    Lowered l = prepare(text, 9, 8);
    Module sized = passes::inferWidths(passes::centerRounding(passes::dce(
        passes::balanceSums(passes::lowerConstMul(passes::buildDataflow(l.impl, l.build))))));
    passes::PipelineInfo info;
    Module m = passes::pipeline(sized, info);
    long regBits = 0;
    for (const Op& op : m.ops)
      if (op.kind == OpKind::Reg) regBits += op.type.width;
    EXPECT_EQ(regBits, info.delayBits) << text;
    EXPECT_LE(info.delayBits, info.asapDelayBits) << text;
    if (&text == &laws.back()) savedOnTheLinearPart = info.delayBits < info.asapDelayBits;
  }
  EXPECT_TRUE(savedOnTheLinearPart);
}

// Each output's level, counting a delay line's cycles: the latency every path must have.
std::vector<int> outputLevels(const Module& m) {
  std::vector<int> level(m.size(), 0), out;
  for (uint32_t i = 0; i < m.size(); ++i) {
    const Op& op = m.ops[i];
    int in = 0;
    for (ValueId v : {op.a, op.b})
      if (v.valid() && op.kind != OpKind::Approx) in = std::max(in, level[v.index]);
    if (op.kind == OpKind::Approx) in = level[op.b.index];
    level[i] = in + (op.kind == OpKind::Reg && op.imm0 >= 2 ? static_cast<int>(op.imm0)
                                                            : passes::pipelineCost(m, op));
    if (op.kind == OpKind::Output) out.push_back(level[op.a.index]);
  }
  return out;
}

TEST(Passes, DelayLinesKeepTheNumbersAndTheTimingWithinTheBlockBudget) {
  int converted = 0;
  std::vector<std::string> laws = corpus();
  // The thesis law: its inputs wait 3 to 6 cycles for the Horner products.
  laws.push_back("input x in [-3.1, 0.5]\ninput y in [-2.7, 2.9]\ninput z in [-3.8, 3.8]\n"
                 "output u in [-2, 2]\nu = 0.125 - y - 1.25*z - 2.5*x*y - 3*x*z + 0.625*x^2*y"
                 " - 1.5*x^2*z + 0.140625*y^2*z - 0.3125*z^3 + 0.46875*x^3*y - 0.21875*x^3*z"
                 " + 0.25*x*y^3 - 0.09375*x*z^3\n");
  for (const auto& text : laws) {
    Lowered l = prepare(text, 9, &text == &laws.back() ? 16 : 8);
    passes::PipelineInfo info;
    Module m =
        passes::pipeline(passes::inferWidths(passes::centerRounding(passes::dce(passes::balanceSums(
                             passes::lowerConstMul(passes::buildDataflow(l.impl, l.build)))))),
                         info);
    for (int blocks : {0, 1, 30}) {
      int used = -1;
      Module d = passes::delayLines(m, blocks, &used);
      ir::verify(d, "delay-lines");
      EXPECT_LE(used, blocks);
      int lines = 0;
      for (const Op& op : d.ops)
        if (op.kind == OpKind::Reg && op.imm0 >= 2) {
          ++lines;
          EXPECT_GE(op.imm0, 3) << "a line shorter than the flip-flops it replaces";
        }
      if (blocks == 0) EXPECT_EQ(print(d), print(m));
      converted += lines;
      // Every path as long as before, and the same numbers on every vector.
      EXPECT_EQ(outputLevels(d), outputLevels(m)) << text;
      for (const auto& v : vectors(m, 300))
        ASSERT_EQ(shiftlaw::testing::interpret(d, v), shiftlaw::testing::interpret(m, v)) << text;
    }
  }
  EXPECT_GT(converted, 0) << "no chain of the corpus became a delay line";
}

TEST(Passes, TapeMatchesTheReferenceInterpreter) {
  for (const auto& text : corpus()) {
    Lowered l = prepare(text, 9, 8);
    passes::PipelineInfo info;
    Module m =
        passes::pipeline(passes::inferWidths(passes::centerRounding(passes::dce(passes::balanceSums(
                             passes::lowerConstMul(passes::buildDataflow(l.impl, l.build)))))),
                         info);
    runtime::Tape tape = runtime::tapeFromJson(runtime::tapeToJson(backend::emitTape(m)));
    std::vector<int64_t> scratch(tape.numSlots), out(m.outputs.size());
    for (const auto& v : vectors(m)) {
      tape.run(v.data(), out.data(), scratch.data());
      std::vector<i128> want = shiftlaw::testing::interpret(m, v);
      for (size_t k = 0; k < out.size(); ++k)
        ASSERT_TRUE(want[k] == out[k]);
    }
  }
}

TEST(Verifier, RejectsBrokenIr) {
  Lowered l = prepare("input x in [-1, 1]\noutput u in [-4, 4]\nu = 3*x^2\n", 10);
  Module m = passes::buildDataflow(l.impl, l.build);
  Module bad = m;
  bad.ops[3].a = ValueId{static_cast<uint32_t>(bad.ops.size())}; // forward reference
  EXPECT_THROW(verify(bad, "test"), InternalError);
  Module lowered = passes::lowerConstMul(m);
  lowered.ops.push_back(Op{OpKind::CMul, ValueId{0}, {}, 3, 0, {16, 12}, ""});
  EXPECT_THROW(verify(lowered, "test"), InternalError);
  Module wrongFrac = m;
  for (auto& op : wrongFrac.ops)
    if (op.kind == OpKind::Mul) op.type.frac += 1;
  EXPECT_THROW(verify(wrongFrac, "test"), InternalError);
}

} // namespace

namespace {

TEST(Passes, AdderTreesFollowArrivalTimes) {
  // Seven linear leaves are ready after the input registers, which saturate as they load
  // (edge 1); x^4 = (x^2)^2 after edge 3. Pairing the earliest first: 1+1 -> 2 (three times),
  // 1+2 -> 3, 2+2 -> 3, 3+3 -> 4, 3+4 -> 5; the output saturation makes 6. Pairing by position
  // instead would give 7.
  Lowered l =
      prepare("input a in [-1, 1]\ninput b in [-1, 1]\ninput c in [-1, 1]\ninput d in [-1, 1]\n"
              "input e in [-1, 1]\ninput f in [-1, 1]\ninput g in [-1, 1]\ninput x in [-1, 1]\n"
              "output u in [-8, 8]\nu = a + b + c + d + e + f + g + x^4\n",
              10);
  passes::PipelineInfo info;
  passes::pipeline(passes::inferWidths(passes::dce(passes::balanceSums(
                       passes::lowerConstMul(passes::buildDataflow(l.impl, l.build))))),
                   info);
  EXPECT_EQ(info.latency, 6);
}

TEST(Passes, BalanceSumsMergesConstants) {
  Lowered l =
      prepare("input x in [-1, 1]\noutput u in [-8, 8]\nlet n = x - 0.5\nu = n*x + 0.75\n", 10);
  Module m = passes::dce(
      passes::balanceSums(passes::lowerConstMul(passes::buildDataflow(l.impl, l.build))));
  Module before = passes::lowerConstMul(passes::buildDataflow(l.impl, l.build));
  expectEquivalent(before, m, "balance-sums");
  EXPECT_LE(count(m, OpKind::Const),
            2u); // the stage's -0.5 and the law's 0.75 live in different trees
}

} // namespace
