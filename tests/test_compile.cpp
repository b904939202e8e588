// compile() end to end: the examples, the dialects' quirks, precision control, determinism
// and the report contract (DESIGN 1.3).
#include "compiler/backend/backend.h"
#include "compiler/driver/compile.h"
#include "compiler/targets/targets.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

using namespace shiftlaw;

namespace {

std::string example(const std::string& name) {
  std::ifstream in(std::string(SHIFTLAW_SOURCE_DIR) + "/examples/" + name);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

CompileOptions seed(const std::string& section = "quantized", const std::string& variant = "") {
  CompileOptions o;
  o.frontend.dialect = Dialect::Seed;
  o.frontend.section = section;
  o.frontend.variant = variant;
  o.frontend.inputs = "x=[-3.1,0.5],y=[-2.7,2.9],z=[-3.8,3.8]";
  o.frontend.outputs = "u0=[-2,2]";
  return o;
}

std::map<std::string, double> implementedTerms(const CompiledDesign& d) {
  std::map<std::string, double> out;
  nlohmann::json report = nlohmann::json(d.report); // must outlive the loop
  for (const auto& t : report.at("terms"))
    out[t.at("monomial").get<std::string>()] = t.at("implemented").get<double>();
  return out;
}

TEST(Compile, ThesisLawMeetsMaxErrorWith16BitInputs) {
  CompileOptions o;
  o.maxError = 0.02;
  CompiledDesign d = compileLawText("thesis_xyz.law", example("thesis_xyz.law"), o);
  EXPECT_LE(d.errorBound, 0.02);
  EXPECT_EQ(d.coeffError, 0); // SBQ coefficients are implemented exactly
  auto r = nlohmann::json(d.report);
  for (const auto& in : r.at("inputs"))
    EXPECT_EQ(in.at("width").get<int>(), 16);
  for (const auto& t : r.at("terms"))
    EXPECT_EQ(t.at("coefficient"), t.at("implemented"));
  EXPECT_EQ(r.at("terms").size(), 13u);
  // A tighter target needs at least as many internal bits and still meets its target.
  o.maxError = 0.001;
  CompiledDesign tight = compileLawText("thesis_xyz.law", example("thesis_xyz.law"), o);
  EXPECT_LE(tight.errorBound, 0.001);
  EXPECT_GE(tight.internalFrac, d.internalFrac);
}

// Operands wider than the DSP ports: floored when that meets --max-error, else split into
// port-sized partial products. 24 x 24 bits on 16 x 16 ports: each operand is a 15-bit
// unsigned low piece and a 9-bit signed top piece, so 2 x 2 = 4 DSPs.
TEST(Compile, WideProductsAreNarrowedOrSplit) {
  CompileOptions o;
  o.target = "ice40up5k";
  o.maxError = 1.0; // coarse: flooring the operands to 16 bits is enough
  auto loose = nlohmann::json::parse(
      reportText(compileLawText("wide_ports.law", example("wide_ports.law"), o)));
  EXPECT_EQ(loose["wide_products"], "narrowed");
  EXPECT_GE(loose["narrowed_operands"].get<int>(), 1);
  EXPECT_EQ(loose["ops"]["dsp_mults"], 1);
  o.maxError = 0.01; // flooring 8 bits of x and y cannot reach this
  CompiledDesign d = compileLawText("wide_ports.law", example("wide_ports.law"), o);
  auto tight = nlohmann::json(d.report);
  EXPECT_LE(d.errorBound, 0.01);
  EXPECT_EQ(tight["wide_products"], "split");
  EXPECT_EQ(tight["narrowed_operands"], 0);
  EXPECT_EQ(tight["split_products"], 1);
  EXPECT_EQ(tight["ops"]["mul_ops"], 1);
  EXPECT_EQ(tight["ops"]["dsp_mults"], 4);
  EXPECT_NE(d.verilog.find("4 partial products"), std::string::npos);
  // A DSP-shared schedule multiplies at port width only: it must narrow, and cannot meet 0.01.
  o.dsp = 1;
  EXPECT_THROW(compileLawText("wide_ports.law", example("wide_ports.law"), o), UserError);
}

// --dsp N on a target with 16 x 16 ports cannot split products, so the default target (one
// output ulp) may be out of reach: the compile goes on at the best reachable bound and says
// so; a --max-error it cannot meet fails with the bound and the flag that reaches it.
TEST(Compile, SharedDspsReachTheBestBoundAtTheDefaultTarget) {
  for (const char* law : {"two_output.law", "thesis_xyz.law"}) {
    SCOPED_TRACE(law);
    CompileOptions o;
    o.target = "ice40up5k";
    o.dsp = 2;
    CompiledDesign d = compileLawText(law, example(law), o);
    ASSERT_FALSE(d.warnings.empty());
    EXPECT_NE(d.warnings.back().find("W-precision"), std::string::npos) << d.warnings.back();
    EXPECT_NE(d.warnings.back().find("drop --dsp"), std::string::npos) << d.warnings.back();
    EXPECT_GT(d.errorBound, 0.0);
    // A --max-error far below it fails, naming the reachable bound and the flag reaching it.
    CompileOptions t = o;
    t.maxError = d.errorBound / 10;
    try {
      compileLawText(law, example(law), t);
      ADD_FAILURE() << "a bound of " << *t.maxError << " was reachable";
    } catch (const UserError& e) {
      std::string what = e.what();
      EXPECT_NE(what.find("the best reachable bound is"), std::string::npos) << what;
      size_t at = what.find("--max-error ", what.find("). "));
      ASSERT_NE(at, std::string::npos) << what;
      t.maxError = std::stod(what.substr(at + 12));
      EXPECT_LE(compileLawText(law, example(law), t).errorBound, *t.maxError);
    }
  }
}

TEST(Compile, ReportHasTheContractKeys) {
  CompiledDesign d = compileLawText("pendulum.law", example("pendulum.law"), {});
  auto r = nlohmann::json(d.report);
  for (const char* key : {"top", "inputs", "outputs", "latency_cycles", "initiation_interval",
                          "error_bound", "coeff_error", "ops", "terms"})
    EXPECT_TRUE(r.contains(key)) << key;
  for (const char* key : {"dsp_mults", "adders", "shifts", "registers"})
    EXPECT_TRUE(r["ops"].contains(key));
  for (const auto& p : r["inputs"])
    for (const char* key : {"name", "width", "frac", "lo", "hi"})
      EXPECT_TRUE(p.contains(key));
  EXPECT_EQ(r["initiation_interval"], 1);
  // Declared format honoured: w is fix(16, 11).
  EXPECT_EQ(r["inputs"][2]["width"], 16);
  EXPECT_EQ(r["inputs"][2]["frac"], 11);
  // The unused let z costs nothing. Horner in c: c (-2.5 s - 3 w + 0.625 c s) is one multiply
  // plus c s; s^2 w = s (s w) is two: four multiplies (flat products would need five).
  EXPECT_EQ(r["ops"]["dsp_mults"], 4);
}

TEST(Compile, SeedDialectReadsTheThesisLaw) {
  CompiledDesign fromSeed = compileLawText("thesis.seed", example("thesis.seed"), seed());
  CompiledDesign native = compileLawText("thesis_xyz.law", example("thesis_xyz.law"), {});
  auto a = implementedTerms(fromSeed), b = implementedTerms(native);
  ASSERT_EQ(a.size(), 13u);
  for (const auto& [mono, c] : b)
    EXPECT_EQ(a.at(mono), c) << mono; // 0.14062 snapped to 9/64
  EXPECT_EQ(a.at("y^2 z"), 0.140625);
}

TEST(Compile, SbqOfThePreQuantizedSectionIsTheThesisQuantization) {
  CompileOptions o = seed("pre-quantized");
  o.coeffs = CoeffPolicy::parse("sbq", CoeffPolicy::Flag::Coeffs);
  auto ours = implementedTerms(compileLawText("thesis.seed", example("thesis.seed"), o));
  auto thesis = implementedTerms(compileLawText("thesis.seed", example("thesis.seed"), seed()));
  EXPECT_EQ(ours, thesis);
}

TEST(Compile, SeedHardwareFeaturesAreParenthesised) {
  // "(12.00000 * 2*x*z  +  y)" is 12*(2xz + y); "x**2" is x^2; 0.01562 snaps to 1/64.
  auto t = implementedTerms(
      compileLawText("thesis.seed", example("thesis.seed"), seed("quantized", "hw_regular_STLSQ")));
  EXPECT_EQ(t.at("x z"), -24);
  EXPECT_EQ(t.at("y"), -12);
  EXPECT_EQ(t.at("x"), 0.5);
  EXPECT_EQ(t.at("x^2 y"), 0.015625);
}

TEST(Compile, PySindyPrintNamesOutputsFromTheLeftSide) {
  CompileOptions o;
  o.frontend.dialect = Dialect::PySindy;
  o.frontend.inputs = "x0=[-3.1,0.5],x1=[-2.7,2.9],x2=[-3.8,3.8]";
  o.frontend.outputs = "u0=[-2,2]";
  CompiledDesign d = compileLawText("thesis.pysindy", example("thesis.pysindy"), o);
  auto r = nlohmann::json(d.report);
  EXPECT_EQ(r["outputs"][0]["name"], "u0");
  auto t = implementedTerms(d);
  EXPECT_EQ(t.size(), 13u);
  EXPECT_NEAR(t.at("x0 x1"), -2.702, 1e-4);
  // keep: non-dyadic values are rounded finely enough that coefficients move the output by at
  // most a quarter of the target (one output ulp).
  EXPECT_LE(d.coeffError, std::ldexp(1.0, -r["outputs"][0]["frac"].get<int>()) / 4);
  EXPECT_GT(d.coeffError, 0);
}

TEST(Compile, NormalisationLetsBecomeStages) {
  CompiledDesign d = compileLawText("thesis_raw.law", example("thesis_raw.law"), {});
  auto r = nlohmann::json(d.report);
  ASSERT_EQ(r["stages"].size(), 3u);
  EXPECT_EQ(r["stages"][0]["name"], "x");
  EXPECT_EQ(r["terms"].size(), 13u); // the polynomial keeps its 13 SBQ terms in x, y, z
  CompileOptions inlined;
  inlined.inlineLets = true;
  CompiledDesign e = compileLawText("thesis_raw.law", example("thesis_raw.law"), inlined);
  EXPECT_GT(nlohmann::json(e.report)["terms"].size(), 13u); // expanded over c, s, w
}

TEST(Compile, CoefficientPolicies) {
  std::string law = "input x in [-1, 1]\noutput u in [-8, 8]\nu = 0.3*x + 2.7*x^2 - 5.1\n";
  CompileOptions o;
  o.coeffs = CoeffPolicy::parse("csd:1", CoeffPolicy::Flag::Coeffs);
  auto t = implementedTerms(compileLawText("c.law", law, o));
  EXPECT_EQ(t.at("x"), 0.25);
  EXPECT_EQ(t.at("x^2"), 2);
  EXPECT_EQ(t.at("1"), -4);
  o.coeffs = CoeffPolicy::parse("sbq", CoeffPolicy::Flag::Coeffs);
  t = implementedTerms(compileLawText("c.law", law, o));
  EXPECT_EQ(t.at("x"), 0.3125); // 2^-2 + 2^-4
  EXPECT_EQ(t.at("x^2"), 2.5);
  EXPECT_THROW(CoeffPolicy::parse("csd:0", CoeffPolicy::Flag::Coeffs), UserError);
  EXPECT_THROW(CoeffPolicy::parse("bogus", CoeffPolicy::Flag::Coeffs), UserError);
}

TEST(Compile, ByteIdenticalForIdenticalInput) {
  for (const char* name : {"thesis_xyz.law", "thesis_raw.law", "two_output.law", "pendulum.law"}) {
    CompiledDesign a = compileLawText(name, example(name), {});
    CompiledDesign b = compileLawText(name, example(name), {});
    EXPECT_EQ(a.verilog, b.verilog);
    EXPECT_EQ(a.cSource, b.cSource);
    EXPECT_EQ(runtime::tapeToJson(a.tape), runtime::tapeToJson(b.tape));
    EXPECT_EQ(reportText(a), reportText(b));
  }
}

TEST(Compile, VerilogIsReadable) {
  CompiledDesign d = compileLawText("thesis_xyz.law", example("thesis_xyz.law"), {});
  EXPECT_NE(d.verilog.find("module thesis_xyz ("), std::string::npos);
  EXPECT_NE(d.verilog.find("error_bound ="), std::string::npos);
  EXPECT_NE(d.verilog.find("y2_full"), std::string::npos); // names from monomials
  EXPECT_NE(d.verilog.find("u_hx"),
            std::string::npos); // and from Horner steps (u = ... + x * u_hx)
  EXPECT_EQ(d.verilog.find(" * 16'sd"), std::string::npos);
  // No multiplication by a literal in any line of code (comments may say "v * 2^-F").
  std::istringstream lines(d.verilog);
  int multiplies = 0;
  for (std::string line; std::getline(lines, line);) {
    line = line.substr(0, line.find("//"));
    for (size_t p = line.find(" * "); p != std::string::npos; p = line.find(" * ", p + 1)) {
      ++multiplies;
      char next = line[p + 3];
      EXPECT_FALSE(std::isdigit(static_cast<unsigned char>(next)) || next == '-') << line;
    }
  }
  EXPECT_EQ(multiplies, nlohmann::json(d.report)["ops"]["dsp_mults"].get<int>());
}

TEST(Compile, PrintAfterShowsTheIr) {
  std::ostringstream log;
  CompileOptions o;
  o.printAfter = {"lower-const-mul", "pipeline"};
  o.log = &log;
  compileLawText("thesis_xyz.law", example("thesis_xyz.law"), o);
  std::string text = log.str();
  EXPECT_NE(text.find("IR after lower-const-mul"), std::string::npos);
  EXPECT_NE(text.find("IR after pipeline"), std::string::npos);
  EXPECT_EQ(text.find("cmul"), std::string::npos);
  o.printAfter = {"no-such-pass"};
  EXPECT_THROW(compileLawText("thesis_xyz.law", example("thesis_xyz.law"), o), UserError);
}

} // namespace

// The target table's capabilities agree with each other and with the files they name, so a
// new row (docs/architecture.md, "Adding a target") cannot be half written.
TEST(Targets, EveryRowsCapabilitiesAreConsistent) {
  std::set<std::string> names;
  for (const shiftlaw::TargetCaps& t : shiftlaw::allTargets()) {
    EXPECT_TRUE(names.insert(t.name).second) << t.name << " twice";
    EXPECT_GT(t.clockMhz, 0) << t.name;
    EXPECT_GE(t.mulWidthA, t.mulWidthB) << t.name << ": A is the wider DSP port";
    // Placed targets sit in the serial wrapper on their package's pins, and only they do.
    EXPECT_EQ(t.places(), !t.serialPins.empty()) << t.name;
    if (!t.serialPins.empty()) {
      EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(SHIFTLAW_SOURCE_DIR) /
                                          "rtl_templates" / t.serialPins))
          << t.name << ": " << t.serialPins;
      EXPECT_FALSE(t.package.empty()) << t.name;
      EXPECT_GT(t.logicCells, 0) << t.name << ": a placed part has a known size";
    }
    if (t.countsBlockRams()) EXPECT_GT(t.blockRams, 0) << t.name;
    if (t.delayLinesInBlockRam()) EXPECT_TRUE(t.countsBlockRams()) << t.name;
  }
  EXPECT_TRUE(shiftlaw::targetCaps("ice40up5k").places());
  EXPECT_FALSE(shiftlaw::targetCaps("ice40hx8k").places()); // no wrapper, no UP5K pins
  EXPECT_TRUE(shiftlaw::targetCaps("ice40hx8k").delayLinesInBlockRam());
  EXPECT_FALSE(shiftlaw::targetCaps("xc7").countsBlockRams());
}

// ---- The compile's steps, each on its own (compile.h) ----

TEST(CompileSteps, PlanPortsFitsTheDefaultWidthAndTargetsOneUlp) {
  CompileOptions o;
  AnalyzedLaw a = analyzeLawText("plan.law",
                                 "input x in [-1, 1]\ninput w in [-8, 8] fix(16, 11)\n"
                                 "output u in [-2, 2]\nu = 0.5*x + 0.25*w\n",
                                 o);
  EXPECT_EQ(a.top, "plan");
  PortPlan p = planPorts(a.law, o);
  ASSERT_EQ(p.inputFormats.size(), 2u);
  // 16 bits for [-1, 1]: 1 * 2^f <= 2^15 - 1 at most for f = 14; a declared format is kept.
  EXPECT_EQ(p.inputFormats[0].width, 16);
  EXPECT_EQ(p.inputFormats[0].frac, 14);
  EXPECT_EQ(p.inputFormats[1].frac, 11);
  // [-2, 2]: frac 13 (2 * 2^13 = 16384 fits), and both ends are codes: the target is one ulp.
  ASSERT_EQ(p.outputFormats.size(), 1u);
  EXPECT_EQ(p.outputFormats[0].frac, 13);
  ASSERT_EQ(p.targets.size(), 1u);
  EXPECT_EQ(p.targets[0], std::ldexp(1.0, -13));
  o.maxError = 0.02;
  EXPECT_EQ(planPorts(a.law, o).targets[0], 0.02);
}

TEST(CompileSteps, ExactLawIsTheCompiledDesignsLawWithoutADesign) {
  CompileOptions o;
  o.maxError = 0.02;
  std::string law = example("thesis_xyz.law");
  runtime::ExpandedLaw exact = exactLaw("thesis_xyz.law", law, o);
  CompiledDesign d = compileLawText("thesis_xyz.law", law, o);
  EXPECT_EQ(runtime::lawImplToJson(exact), runtime::lawImplToJson(d.law));
}

TEST(CompileSteps, TheStepsRunByHandAreTheCompile) {
  CompileOptions o;
  o.target = "ice40up5k";
  o.maxError = 0.02;
  std::string text = example("thesis_xyz.law");
  CompiledDesign whole = compileLawText("thesis_xyz.law", text, o);

  AnalyzedLaw a = analyzeLawText("thesis_xyz.law", text, o);
  const TargetCaps& target = targetCaps(o.target);
  PortPlan plan = planPorts(a.law, o);
  CoefficientChoice coeffs = chooseCoefficients(a.law, o, plan);
  EXPECT_EQ(coeffs.worst(), whole.coeffError);
  passes::PassOptions passOptions = passOptionsFor(a, coeffs, plan, target, o);
  PrecisionChoice precision = searchPrecision(passOptions, plan, target, o);
  EXPECT_EQ(precision.internalFrac, whole.internalFrac);
  applyPrecision(passOptions, precision, target, o);
  ProvenModule proven = runAndProve(passOptions, o, nullptr);
  EXPECT_EQ(proven.errorBound(), whole.errorBound);
  EXPECT_LE(proven.errorBound(), 0.02);
  EXPECT_EQ(proven.stats.latency, whole.latency);
  EXPECT_EQ(ir::print(proven.module), whole.irText);
}

TEST(CompileSteps, AnUnknownPrintAfterPassIsAUsageErrorBeforeAnyWork) {
  CompileOptions o;
  o.printAfter = {"no-such-pass"};
  try {
    analyzeLawText("a.law", "input x in [-1, 1]\noutput u in [-1, 1]\nu = x\n", o);
    FAIL() << "accepted an unknown pass";
  } catch (const UserError& e) {
    EXPECT_EQ(e.code(), "E-usage");
  }
}

// The Verilog decides nothing: it builds what the final module's flags say (the passes after
// the schedule set them). The same module with its flags cleared prints the plain circuits: a
// CORDIC's csigns as signals of their own, an input's register in front of its saturation, a
// rounding's saturation comparing in its own stage.
TEST(Compile, TheVerilogBuildsWhatTheFlagsSay) {
  CompileOptions o;
  o.functions = passes::BuildOptions::Functions::Cordic;
  CompiledDesign d = compileLawText("functions.law", example("functions.law"), o);
  for (const char* flag :
       {"{fused-csign}", "{in-adders}", "{saturated-on-load}", "{early-compares, split-compares}"})
    EXPECT_NE(d.irText.find(flag), std::string::npos) << flag;
  ir::Module plain = d.module;
  for (ir::Op& op : plain.ops)
    op.flags = {};
  ir::verify(plain, "cleared flags");
  std::vector<std::string> names = backend::prepareNames(plain);
  backend::HeaderInfo header{"functions.law", {}, d.errorBound, d.coeffError, d.latency, "t"};
  std::string flagged = backend::emitVerilog(d.module, names, header),
              unflagged = backend::emitVerilog(plain, names, header);
  for (const char* circuit : {"cordic_th_in_q0_z_dz =", "reg  signed [15:0] th_q;"}) {
    EXPECT_EQ(flagged.find(circuit), std::string::npos) << circuit;
    EXPECT_NE(unflagged.find(circuit), std::string::npos) << circuit;
  }
  EXPECT_NE(flagged.find("compared a stage early"), std::string::npos);
  EXPECT_EQ(unflagged.find("compared a stage early"), std::string::npos);
  EXPECT_EQ(backend::emitCSource(d.module, names, header),
            backend::emitCSource(plain, names, header)); // flags never change a number
}
