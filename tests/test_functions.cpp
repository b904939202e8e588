// sin, cos and tanh from the law language to the tape: parsing in every dialect, one variable
// per distinct call, the table's and the CORDIC's analytic bounds against every argument code,
// and the whole datapath's error bound against a long-double evaluation of L_impl done here,
// independently of the compiler and of MPFR.
#include "compiler/backend/backend.h"
#include "compiler/driver/compile.h"
#include "compiler/frontend/dialects.h"
#include "compiler/passes/cordic.h"
#include "compiler/passes/function_table.h"
#include "compiler/passes/passes.h"
#include "runtime/law_impl.h"
#include "runtime/tape.h"
#include "support/ir_interp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

using namespace shiftlaw;
using namespace shiftlaw::ir;
using shiftlaw::testing::i128;

namespace {

Law analyze(const std::string& text, FrontendOptions o = {}) {
  return analyzeLaw(parseLawText("t.law", text, o));
}

std::vector<std::string> functionNames(const Law& law) {
  std::vector<std::string> out;
  for (const auto& f : law.functions)
    out.push_back(f.name);
  return out;
}

long double reference(MathFunction f, long double x) {
  switch (f) {
  case MathFunction::Sin:
    return sinl(x);
  case MathFunction::Cos:
    return cosl(x);
  case MathFunction::Tanh:
    return tanhl(x);
  }
  return 0;
}

/// A polynomial over the base variables at a point, in long double.
long double evaluate(const Polynomial& p, const std::vector<long double>& vars) {
  long double sum = 0;
  for (const auto& [m, c] : p.terms()) {
    long double term = c.get_d(); // exact: L_impl's constants have at most 53 significant bits
    for (size_t v = 0; v < m.size(); ++v)
      for (int k = 0; k < m[v]; ++k)
        term *= vars[v];
    sum += term;
  }
  return sum;
}

struct Built {
  Law law, impl;
  Module module;
  passes::ErrorInfo errors;
};

using Functions = passes::BuildOptions::Functions;

/// The Phase::Lower passes by hand, inputs as `width`-bit ports.
Built build(const std::string& text, int internalFrac, int width,
            Functions functions = Functions::Table) {
  Built b;
  b.law = analyze(text);
  b.impl = implementCoefficients(b.law, CoeffPolicy{}, 24).law;
  passes::BuildOptions o;
  o.top = "t";
  for (const auto& in : b.law.inputs) {
    int frac = 0;
    while (abs(in.lo) <= pow2(width - 2 - frac) && abs(in.hi) < pow2(width - 2 - frac))
      ++frac;
    o.inputFormats.push_back(in.format ? *in.format : FixFormat{width, frac});
  }
  for (size_t k = 0; k < b.law.outputs.size(); ++k)
    o.outputFormats.push_back({16, 12});
  o.internalFrac = internalFrac;
  o.functions = functions;
  b.module = passes::inferWidths(passes::centerRounding(
      passes::dce(passes::balanceSums(passes::lowerConstMul(passes::buildDataflow(b.impl, o))))));
  ir::verify(b.module, "test");
  b.errors = passes::errorAnalysis(b.module);
  return b;
}

/// Every input vector of the module's ports.
std::vector<std::vector<int64_t>> allVectors(const Module& m) {
  std::vector<std::vector<int64_t>> out{{}};
  for (const auto& p : m.inputs) {
    std::vector<std::vector<int64_t>> next;
    int64_t lim = int64_t(1) << (p.format.width - 1);
    for (const auto& v : out)
      for (int64_t x = -lim; x < lim; ++x) {
        next.push_back(v);
        next.back().push_back(x);
      }
    out = std::move(next);
  }
  return out;
}

const char* kCorpus[] = {
    // Three functions of raw signals, one multiplied by an input.
    "input th in [-3.2, 3.2]\ninput thd in [-8, 8]\noutput u in [-2, 2]\n"
    "u = 0.75*sin(th) - 0.0625*cos(th)*thd + 1.25*tanh(0.5*thd)\n",
    // Nested, and a function of a product of inputs.
    "input x in [-2, 2]\ninput y in [-1, 1]\noutput u in [-2, 2]\n"
    "u = sin(cos(x) + 0.5*y) - 0.5*tanh(x*y)\n",
    // Of a normalisation let (rounded constants: L_impl's argument differs from L's), squared.
    "input x in [-1, 1]\ninput y in [-1, 1]\noutput u in [-3, 3]\n"
    "let z = (x - 0.1) / 0.3\nu = tanh(z)*y + cos(z)^2\n",
    // An argument spanning several periods.
    "input x in [-2, 2]\ninput y in [-1, 1]\noutput u in [-2, 2]\nu = sin(4*x) + 0.25*y\n",
};

} // namespace

TEST(Functions, EveryDialectCallsThem) {
  Law native = analyze("input th in [-3, 3]\ninput w in [-8, 8]\noutput u in [-2, 2]\n"
                       "u = 0.5*sin(th) - cos(2*th - 0.3)*w/8 + tanh(0.5*w)\n");
  EXPECT_EQ(functionNames(native),
            (std::vector<std::string>{"sin(th)", "cos(2 th - 0.3)", "tanh(0.5 w)"}));
  FrontendOptions py;
  py.dialect = Dialect::PySindy;
  py.inputs = "x0=[-3,3],x1=[-3,3],x2=[-1,1]";
  py.outputs = "u=[-4,4]";
  // PySINDy's CustomLibrary and FourierLibrary prints, a product written by juxtaposition.
  Law pysindy = analyze("(u)' = 0.512 sin(x0) + -1.030 cos(1 x1) x2 + 0.250 sin(2 x0)\n", py);
  EXPECT_EQ(functionNames(pysindy), (std::vector<std::string>{"sin(x0)", "cos(x1)", "sin(2 x0)"}));
  EXPECT_EQ(pysindy.outputs[0].poly.terms().size(), 3u);
  FrontendOptions seed;
  seed.dialect = Dialect::Seed;
  seed.inputs = "th=[-3,3],thd=[-8,8],u=[-2,2]";
  seed.outputs = "u0=[-2,2]";
  seed.section = "pre-quantized";
  Law thesis = analyze("Variant: custom\n  ── Pre-Quantized Equations ──\n"
                       "    Eq 0: (0.50000 * sin(th)) - (0.25000 * cos(th) * thd)\n",
                       seed);
  EXPECT_EQ(functionNames(thesis), (std::vector<std::string>{"sin(th)", "cos(th)"}));
}

TEST(Functions, EachDistinctCallIsOneVariable) {
  Law law = analyze("input x in [-1, 1]\ninput y in [-1, 1]\noutput u in [-4, 4]\n"
                    "output v in [-4, 4]\nlet s = sin(x)\nlet unused = tanh(y)\n"
                    "u = s + sin(x)*y + sin(1*x)^2\nv = cos(sin(x)) + sin(0)*y + cos(0)*x\n");
  // sin(x) three ways is one function; cos(sin(x)) comes after it; sin(0) and cos(0) fold;
  // the unused let's tanh(y) is gone.
  EXPECT_EQ(functionNames(law), (std::vector<std::string>{"sin(x)", "cos(sin(x))"}));
  EXPECT_EQ(law.numVars(), 4u);
  const Polynomial& v = law.outputs[1].poly;
  EXPECT_EQ(v.terms().size(), 2u); // cos(sin x) and x: sin(0) y folded to 0, cos(0) x to x
  EXPECT_EQ(v.coefficient({1, 0, 0, 0}), 1);
  // The argument of cos is the function variable sin(x) (index 2).
  EXPECT_EQ(law.functions[1].argument.coefficient({0, 0, 1, 0}), 1);
  // A constant argument folds to the nearest multiple of 2^-60 of the value.
  Law folded = analyze("input x in [-1, 1]\noutput u in [-1, 1]\nu = sin(0.5)*x\n");
  EXPECT_TRUE(folded.functions.empty());
  mpq_class c = folded.outputs[0].poly.coefficient({1});
  EXPECT_NEAR(c.get_d(), std::sin(0.5), 1e-16);
  EXPECT_LE(abs(c - mpq_class(std::sin(0.5))), pow2(-52));
}

TEST(Functions, TheTablesBoundHoldsForEveryArgumentCode) {
  // Every code of a 13-bit argument at 10 fraction bits, for each function, at two output
  // precisions and table sizes: |F(x) - f(x)| <= bound, and the bound is not loose.
  for (int f = 0; f < kNumMathFunctions; ++f)
    for (auto [outFrac, addrBits] : {std::pair{12, 9}, std::pair{16, 6}}) {
      auto fn = static_cast<MathFunction>(f);
      int64_t lo = -4000, hi = 3500;
      passes::FunctionTablePlan p = passes::planFunctionTable(fn, lo, hi, 10, outFrac, addrBits);
      ASSERT_LE(p.segments, int64_t(1) << p.addrBits);
      int64_t mask = (int64_t(1) << p.addrBits) - 1;
      int s = p.segmentBits;
      long double worst = 0;
      for (int64_t x = lo; x <= hi; ++x) {
        int64_t i = x >> s, t = x & ((int64_t(1) << s) - 1); // floor and the low bits
        int64_t y = p.value[static_cast<size_t>(i & mask)];
        if (s > 0) y += (p.slope[static_cast<size_t>(i & mask)] * t + (int64_t(1) << (s - 1))) >> s;
        long double err = fabsl(ldexpl(static_cast<long double>(y), -outFrac) -
                                reference(fn, ldexpl(static_cast<long double>(x), -10)));
        worst = std::max(worst, err);
        ASSERT_LE(err, p.bound) << functionName(fn) << " at code " << x;
      }
      EXPECT_GT(worst, 0.4L * p.bound) << functionName(fn) << " outFrac " << outFrac;
    }
}

TEST(Functions, TheCordicBoundHoldsForEveryArgumentCode) {
  // The rotation of cordic.h written out here from its comment, on the plan's constants, for
  // every code of arguments that need 0, 1 and 3 quarter turns: |cos - x|, |sin - y| <= bound.
  struct Range {
    int64_t lo, hi;
    int argFrac, outFrac, quarterTurns;
  };
  for (Range r : {Range{-1600, 1600, 10, 12, 0}, Range{-3300, 3217, 10, 12, 1},
                  Range{-13000, 9000, 11, 14, 3}, Range{0, 3000, 8, 16, 7}}) {
    passes::CordicPlan p = passes::planCordic(r.lo, r.hi, r.argFrac, r.outFrac);
    EXPECT_EQ(p.quarterTurns, r.quarterTurns) << r.lo << ".." << r.hi;
    EXPECT_EQ(p.angles.size(), static_cast<size_t>(r.outFrac + 2));
    int shift = p.workFrac - r.outFrac;
    auto floorDiv = [](int64_t v, int s) { return v >> s; }; // arithmetic: floor
    long double worst = 0;
    for (int64_t code = r.lo; code <= r.hi; ++code) {
      int64_t x = p.gain, y = 0, z = code * (int64_t(1) << (p.angleFrac - r.argFrac));
      for (int k = 0; k < p.quarterTurns; ++k) {
        int64_t d = z >= 0 ? 1 : -1, nx = -d * y, ny = d * x;
        x = nx, y = ny, z -= d * p.quarter;
      }
      for (size_t i = 0; i < p.angles.size(); ++i) {
        int64_t d = z >= 0 ? 1 : -1, tx = floorDiv(y, static_cast<int>(i)),
                ty = floorDiv(x, static_cast<int>(i));
        x -= d * tx, y += d * ty, z -= d * p.angles[i];
      }
      int64_t half = int64_t(1) << (shift - 1);
      long double theta = ldexpl(static_cast<long double>(code), -r.argFrac);
      long double c = ldexpl(static_cast<long double>(floorDiv(x + half, shift)), -r.outFrac),
                  s = ldexpl(static_cast<long double>(floorDiv(y + half, shift)), -r.outFrac);
      long double err = std::max(fabsl(c - cosl(theta)), fabsl(s - sinl(theta)));
      worst = std::max(worst, err);
      ASSERT_LE(err, p.bound) << "code " << code << " of " << r.lo << ".." << r.hi;
    }
    // About 1.5 ulp proven; the floors and the residual angle do not all line up at once.
    EXPECT_LT(p.bound, 1.6 * std::ldexp(1.0, -r.outFrac));
    EXPECT_GT(worst, 0.45L * p.bound) << r.lo << ".." << r.hi;
  }
}

TEST(Functions, RomBlocksFollowYosysCosts) {
  // Measured with yosys 0.23 synth_ice40 on ROMs of random words: 128 x 8 and 64 x 17 become
  // logic, 128 x 9 one SB_RAM40_4K; larger ones take their geometry's blocks.
  EXPECT_EQ(passes::romBlocks4K(128, 8), 0);
  EXPECT_EQ(passes::romBlocks4K(64, 17), 0);
  EXPECT_EQ(passes::romBlocks4K(128, 9), 1);
  EXPECT_EQ(passes::romBlocks4K(256, 5), 1);
  EXPECT_EQ(passes::romBlocks4K(1024, 2), 1);
  EXPECT_EQ(passes::romBlocks4K(1024, 20), 5);
  EXPECT_EQ(passes::romBlocks4K(512, 19), 3);
}

TEST(Functions, ErrorBoundIsSoundOverEveryInput) {
  // Exhaustive over 7-bit inputs: |fixed - clip(L_impl(x))| <= the proven bound, with L_impl
  // evaluated here in long double (its own error is below 1e-17); sin and cos as tables, then
  // as CORDICs.
  int folds = 0; // |x| in a table's input: half- and quarter-wave folds
  for (Functions functions : {Functions::Table, Functions::Cordic})
    for (const char* text : kCorpus) {
      Built b = build(text, 12, 7, functions);
      ASSERT_FALSE(b.impl.functions.empty());
      std::vector<double> sub = passes::subdividedBound(b.module); // what compile reports
      double worst = 0;
      for (const auto& v : allVectors(b.module)) {
        std::vector<i128> out = shiftlaw::testing::interpret(b.module, v);
        std::vector<long double> vars;
        for (size_t i = 0; i < v.size(); ++i) {
          // Inputs saturate to the representable part of their declared range.
          const Port& port = b.module.inputs[i];
          long double ulp = ldexpl(1.0L, -port.format.frac);
          long double lo = ceill(port.qlo.get_d() / ulp) * ulp,
                      hi = floorl(port.qhi.get_d() / ulp) * ulp;
          vars.push_back(std::clamp<long double>(v[i] * ulp, lo, hi));
        }
        for (const auto& f : b.impl.functions)
          vars.push_back(reference(f.function, evaluate(f.argument, vars)));
        std::vector<Polynomial> outputs = b.impl.expandedOutputs();
        for (size_t k = 0; k < outputs.size(); ++k) {
          const Signal& s = b.law.outputs[k].signal;
          long double want =
              std::clamp<long double>(evaluate(outputs[k], vars), s.lo.get_d(), s.hi.get_d());
          long double got = ldexpl(static_cast<long double>(out[k]), -12);
          double err = static_cast<double>(fabsl(got - want));
          ASSERT_LE(err, b.errors.outputBound[k] + 1e-15) << text;
          ASSERT_LE(err, sub[k] + 1e-15) << text << ": the subdivided bound is not sound";
          worst = std::max(worst, err / b.errors.outputBound[k]);
        }
      }
      EXPECT_GT(worst, 0.3) << "sound but loose: " << text;
      for (const auto& op : b.module.ops)
        if (op.kind == OpKind::CSign && op.a == op.b && functions == Functions::Table) ++folds;
    }
  EXPECT_GE(folds, 4) << "the corpus's tables should exercise the symmetry folds";
}

TEST(Functions, TapeTextAndJsonCarryTheTablesAndTheCordics) {
  for (Functions functions : {Functions::Table, Functions::Cordic})
    for (const char* text : kCorpus) {
      Built b = build(text, 12, 8, functions);
      passes::PipelineInfo info;
      Module m = passes::pipeline(b.module, info);
      ir::verify(m, "pipeline");
      // The IR text round-trips with its tables.
      EXPECT_EQ(print(parseModule(print(m))), print(m));
      EXPECT_EQ(parseModule(print(m)).tables, m.tables);
      runtime::Tape tape = runtime::tapeFromJson(runtime::tapeToJson(backend::emitTape(m)));
      ASSERT_EQ(tape.tables.size(), m.tables.size());
      std::vector<int64_t> scratch(tape.numSlots), out(m.outputs.size());
      for (const auto& v : allVectors(m)) {
        tape.run(v.data(), out.data(), scratch.data());
        std::vector<i128> want = shiftlaw::testing::interpret(m, v);
        for (size_t k = 0; k < out.size(); ++k)
          ASSERT_TRUE(want[k] == out[k]) << text;
      }
    }
}

TEST(Functions, LawImplJsonKeepsThemAndRejectsAnUnknownOne) {
  runtime::ExpandedLaw law;
  law.inputs = {{"x", "-1", "1"}};
  law.outputs = {{"u", "-2", "2"}};
  law.implementedFunctions = {{"sin", {{{1, 0}, "1/2"}}}};
  law.requestedFunctions = law.implementedFunctions;
  law.implemented = {{{{0, 1}, "3/4"}}};
  law.requested = law.implemented;
  runtime::ExpandedLaw back = runtime::lawImplFromJson(runtime::lawImplToJson(law));
  ASSERT_EQ(back.implementedFunctions.size(), 1u);
  EXPECT_EQ(back.implementedFunctions[0].function, "sin");
  EXPECT_EQ(back.implementedFunctions[0].argument[0].coefficient, "1/2");
  EXPECT_EQ(back.numVars(), 2u);
  std::string text = runtime::lawImplToJson(law);
  text.replace(text.find("\"sin\""), 5, "\"exp\"");
  EXPECT_THROW(runtime::lawImplFromJson(text), std::runtime_error);
}

// Seven functions of two raw signals: as tables, more than the UP5K's 30 EBRs at the default
// precision even with their symmetry folds.
const char* kSevenFunctions =
    "input th in [-3.2, 3.2]\ninput w in [-8, 8]\noutput u in [-8, 8]\n"
    "u = sin(th) + cos(th) + tanh(0.5*w) + sin(w) + cos(w) + tanh(w) + sin(0.25*w)\n";

int blockRams(const CompiledDesign& d) {
  int blocks = 0;
  for (const auto& f : d.report["functions"])
    blocks += f["ebr_blocks"].get<int>();
  return blocks;
}

TEST(Functions, TablesBeyondThePartsBlockRamAreWarnedAbout) {
  CompileOptions o;
  o.target = "ice40up5k";
  o.functions = Functions::Table;
  CompiledDesign d = compileLawText("seven.law", kSevenFunctions, o);
  ASSERT_GT(blockRams(d), 30);
  ASSERT_FALSE(d.warnings.empty());
  EXPECT_NE(d.warnings.back().find("W-block-ram"), std::string::npos) << d.warnings.back();
  EXPECT_NE(d.warnings.back().find("seven.law:4:5"), std::string::npos) << d.warnings.back();
  // A looser target needs fewer entries, and fits.
  o.maxError = 0.01;
  CompiledDesign loose = compileLawText("seven.law", kSevenFunctions, o);
  EXPECT_LE(blockRams(loose), 30);
  for (const auto& w : loose.warnings)
    EXPECT_EQ(w.find("W-block-ram"), std::string::npos) << w;
}

TEST(Functions, TablesFoldByTheirSymmetry) {
  // Over [-3.2, 3.2] sin and cos fold about 0 and pi/2 (a table over [0, pi/2]); tanh over
  // [-4, 4] about 0; sin(0.25 w) over [-2, 2] about 0 and pi/2 as well.
  CompileOptions o;
  o.target = "ice40up5k";
  o.functions = Functions::Table;
  CompiledDesign d = compileLawText("seven.law", kSevenFunctions, o);
  std::map<std::string, std::string> symmetry;
  for (const auto& f : d.report["functions"])
    symmetry[f["name"]] = f["symmetry"];
  EXPECT_EQ(symmetry["sin(th)"], "quarter-wave");
  EXPECT_EQ(symmetry["cos(th)"], "quarter-wave");
  EXPECT_EQ(symmetry["tanh(0.5 w)"], "half-wave");
  EXPECT_EQ(symmetry["sin(0.25 w)"], "quarter-wave");
  // A range on one side of zero has no magnitude to fold, and one within pi/2 no quarter.
  CompiledDesign one = compileLawText(
      "one.law", "input x in [0.1, 1.5]\noutput u in [-2, 2]\nu = sin(x) + tanh(x)\n", o);
  for (const auto& f : one.report["functions"])
    EXPECT_EQ(f["symmetry"], "none") << f["name"];
}

TEST(Functions, AutoMovesSinAndCosToCordicWhenTheTablesWouldNotFit) {
  // Auto keeps tables while they fit and gives the sin/cos with the largest tables a CORDIC
  // (tanh has none) until the rest fit; nothing is warned.
  CompileOptions o;
  o.target = "ice40up5k";
  CompiledDesign d = compileLawText("seven.law", kSevenFunctions, o);
  int cordics = 0;
  for (const auto& f : d.report["functions"]) {
    if (f["implementation"] == "cordic") {
      ++cordics;
      EXPECT_EQ(f["name"].get<std::string>().substr(0, 4) == "tanh", false);
      EXPECT_EQ(f["multiplies"], 0);
      EXPECT_EQ(f["ebr_blocks"], 0);
      EXPECT_EQ(f["steps"].get<int>(), d.internalFrac + 2);
    } else {
      EXPECT_EQ(f["implementation"], "table");
    }
  }
  EXPECT_GT(cordics, 0);
  EXPECT_LE(blockRams(d), 30);
  for (const auto& w : d.warnings)
    EXPECT_EQ(w.find("W-block-ram"), std::string::npos) << w;
  // Forced, every sin and cos is a CORDIC, one for each argument: th, w and 0.25 w.
  o.functions = Functions::Cordic;
  CompiledDesign c = compileLawText("seven.law", kSevenFunctions, o);
  int trig = 0;
  for (const auto& f : c.report["functions"])
    if (f["name"].get<std::string>().substr(0, 4) != "tanh") {
      EXPECT_EQ(f["implementation"], "cordic");
      ++trig;
    }
  EXPECT_EQ(trig, 5);
  auto csigns = std::count_if(c.module.ops.begin(), c.module.ops.end(),
                              [](const Op& op) { return op.kind == OpKind::CSign; });
  // Each step of each CORDIC steers x, y and z; the tanh tables' folds add a few.
  int steps = c.internalFrac + 2;
  EXPECT_GE(csigns, 3 * 3 * (steps - 1));
  EXPECT_LE(csigns, 3 * 3 * (steps + 4) + 4);
}
