// IR text: golden pass tests in the FileCheck style, and the print -> parse -> print round trip.
//
// Each tests/ir/*.ir file holds a module and, in its comments:
//   // RUN: pass[,pass]        the registry's passes to apply, in order; options in braces:
//                             narrow-mul-operands{width-a=9;width-b=9}
//   // CHECK: text             must appear after the previous match
//   // CHECK-NEXT: text        must be on the line after the previous match
//   // CHECK-NOT: text         must not appear between the previous match and the next one
// Every golden test also proves the passes kept the numbers (interpreter before == after).
#include "compiler/driver/compile.h"
#include "compiler/passes/passes.h"
#include "compiler/passes/registry.h"
#include "support/ir_interp.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>

using namespace shiftlaw;
using namespace shiftlaw::ir;
namespace fs = std::filesystem;

namespace {

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs one registry pass, "name" or "name{key=value,...}", with the registry's defaults for
/// every option not given.
Module runPass(const std::string& spec, const Module& m) {
  std::string name = spec.substr(0, spec.find('{'));
  const passes::PassInfo* pass = passes::findPass(passes::passRegistry(), name);
  if (!pass) throw std::runtime_error("unknown pass " + name);
  passes::PassOptions options;
  if (size_t brace = spec.find('{'); brace != std::string::npos) {
    std::stringstream list(spec.substr(brace + 1, spec.rfind('}') - brace - 1));
    for (std::string assignment; std::getline(list, assignment, ';');)
      passes::setPassOption(*pass, options, assignment);
  }
  passes::PassStats stats;
  return pass->run(m, options, stats);
}

struct Directive {
  std::string kind, text;
};

std::vector<Directive> directives(const std::string& source, std::vector<std::string>& run) {
  std::vector<Directive> out;
  std::istringstream lines(source);
  for (std::string line; std::getline(lines, line);) {
    for (const char* kind : {"CHECK-NEXT:", "CHECK-NOT:", "CHECK:", "RUN:"}) {
      size_t p = line.find(std::string("// ") + kind);
      if (p != 0) continue;
      std::string text = line.substr(3 + std::string(kind).size());
      text.erase(0, text.find_first_not_of(' '));
      if (std::string(kind) == "RUN:") {
        std::stringstream list(text);
        for (std::string pass; std::getline(list, pass, ',');)
          run.push_back(pass);
      } else {
        out.push_back({kind, text});
      }
      break;
    }
  }
  return out;
}

/// Matches CHECK lines against `output`; returns "" or a description of the first failure.
std::string fileCheck(const std::string& output, const std::vector<Directive>& checks) {
  std::vector<std::string> lines;
  std::istringstream in(output);
  for (std::string l; std::getline(in, l);)
    lines.push_back(l);
  size_t at = 0; // the next line that may match
  std::vector<std::string> pendingNot;
  bool matchedAny = false;
  for (const Directive& d : checks) {
    if (d.kind == "CHECK-NOT:") {
      pendingNot.push_back(d.text);
      continue;
    }
    size_t found = lines.size();
    if (d.kind == "CHECK-NEXT:") {
      if (!matchedAny || at >= lines.size() || lines[at].find(d.text) == std::string::npos)
        return "CHECK-NEXT: '" + d.text + "' is not on the next line";
      found = at;
    } else {
      for (size_t i = at; i < lines.size(); ++i)
        if (lines[i].find(d.text) != std::string::npos) {
          found = i;
          break;
        }
      if (found == lines.size()) return "CHECK: '" + d.text + "' not found";
    }
    for (const auto& n : pendingNot)
      for (size_t i = at; i < found; ++i)
        if (lines[i].find(n) != std::string::npos)
          return "CHECK-NOT: '" + n + "' found: " + lines[i];
    pendingNot.clear();
    at = found + 1;
    matchedAny = true;
  }
  for (const auto& n : pendingNot)
    for (size_t i = at; i < lines.size(); ++i)
      if (lines[i].find(n) != std::string::npos) return "CHECK-NOT: '" + n + "' found: " + lines[i];
  return "";
}

class GoldenIr : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenIr, PassOutputMatchesAndKeepsTheNumbers) {
  std::string source = read(fs::path(SHIFTLAW_SOURCE_DIR) / "tests" / "ir" / GetParam());
  std::vector<std::string> run;
  std::vector<Directive> checks = directives(source, run);
  ASSERT_FALSE(run.empty()) << "no RUN line";
  Module input = parseModule(source, GetParam());
  verify(input, "parse");
  Module m = input;
  for (const auto& pass : run) {
    m = runPass(pass, m);
    verify(m, pass);
  }
  std::string output = print(m);
  std::string failure = fileCheck(output, checks);
  EXPECT_EQ(failure, "") << output;
  // A lossy pass (narrow-mul-operands) changes the numbers by design; its error is the error
  // analysis's business (test_passes), not this one's.
  bool exact = std::all_of(run.begin(), run.end(), [](const std::string& spec) {
    return passes::findPass(passes::passRegistry(), spec.substr(0, spec.find('{')))->exact;
  });
  if (!exact) return;
  std::mt19937_64 rng(3);
  for (int k = 0; k < 2000; ++k) {
    std::vector<int64_t> v;
    for (const auto& p : input.inputs) {
      int64_t lim = int64_t(1) << (p.format.width - 1);
      v.push_back(std::uniform_int_distribution<int64_t>(-lim, lim - 1)(rng));
    }
    ASSERT_TRUE(shiftlaw::testing::interpret(input, v) == shiftlaw::testing::interpret(m, v));
  }
}

std::vector<std::string> irFiles() {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(fs::path(SHIFTLAW_SOURCE_DIR) / "tests" / "ir"))
    if (e.path().extension() == ".ir") files.push_back(e.path().filename().string());
  std::sort(files.begin(), files.end());
  return files;
}

INSTANTIATE_TEST_SUITE_P(Files, GoldenIr, ::testing::ValuesIn(irFiles()), [](const auto& info) {
  return info.param.substr(0, info.param.find('.'));
});

TEST(IrText, RoundTripsAfterEveryPass) {
  std::ostringstream log;
  CompileOptions o;
  o.printAfter = {"all"};
  o.log = &log;
  // Pipelined, DSP-shared (schedule-dsp's bindings) and split (split-wide-products') designs.
  struct Case {
    const char* name;
    const char* target;
    std::optional<int> dsp;
    std::optional<double> maxError;
  };
  for (const Case& c :
       {Case{"thesis_xyz.law", "generic", {}, {}}, Case{"thesis_raw.law", "generic", {}, {}},
        Case{"two_output.law", "generic", {}, {}}, Case{"pendulum.law", "generic", {}, {}},
        Case{"thesis_xyz.law", "ice40up5k", 2, 0.02},
        Case{"wide_ports.law", "ice40up5k", {}, 0.01}}) {
    const char* name = c.name;
    o.target = c.target;
    o.dsp = c.dsp;
    o.maxError = c.maxError;
    log.str("");
    CompiledDesign d =
        compileLawText(name, read(fs::path(SHIFTLAW_SOURCE_DIR) / "examples" / name), o);
    if (c.dsp) EXPECT_NE(log.str().find("dsp-shared"), std::string::npos);
    if (std::string(name) == "wide_ports.law")
      EXPECT_NE(log.str().find("products-split"), std::string::npos) << "wide_ports is not split";
    // Split the log into its modules and round-trip each.
    std::string text = log.str();
    size_t count = 0;
    for (size_t p = text.find("module @"); p != std::string::npos;
         p = text.find("module @", p + 1)) {
      size_t end = text.find("\n}\n", p);
      ASSERT_NE(end, std::string::npos);
      std::string module = text.substr(p, end + 3 - p);
      Module parsed = parseModule(module);
      verify(parsed, "parse");
      EXPECT_EQ(print(parsed), module) << name;
      ++count;
    }
    EXPECT_EQ(count, d.passes.size()) << name;
  }
}

// Found by fuzz_ir: a name ending in several '\r' lost one per print/parse round trip.
TEST(IrText, ControlCharactersInANameAreAUserError) {
  EXPECT_THROW(parseModule("module @m {\n  port input \"x\" : fix<8,4> in [-8, 127/16]\n"
                           "  %0 = input \"x\" : fix<8,4>  // x\r\r\n}\n"),
               UserError);
}

TEST(IrText, MalformedTextIsAUserError) {
  for (const char* bad :
       {"module @m {\n  %0 = frob : fix<8,4>\n}\n", "module @m {\n  %1 = const 1 : fix<?,0>\n}\n",
        "module @m {\n  %0 = add %3, %4 : fix<?,0>\n}\n", "module @m {\n",
        "module @m {\n  port input \"x\" : fix<8,4> in [1/0, 2]\n}\n"}) {
    try {
      parseModule(bad, "bad.ir");
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const UserError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("bad.ir:", 0), 0u) << e.what();
    }
  }
}

} // namespace

namespace {

/// A dsp-shared module whose bindings are given by `muls` (the two muls' "{...}" texts).
std::string sharedModule(const std::string& first, const std::string& second,
                         const std::string& extraStage = "") {
  return "module @b {\n"
         "  port input \"x\" : fix<8,4> in [-8, 127/16]\n"
         "  port output \"u\" : fix<32,16> in [-1000, 1000]\n"
         "  stage const-muls-lowered widths-inferred dsp-shared" +
         extraStage +
         "\n"
         "  %0 = input \"x\" : fix<8,4>\n"
         "  %1 = mul %0, %0 : fix<16,8> " +
         first +
         "\n"
         "  %2 = mul %1, %0 : fix<24,12> " +
         second +
         "\n"
         "  output \"u\" %2\n"
         "}\n";
}

} // namespace

TEST(IrBindings, TheVerifierChecksTheSchedule) {
  // Valid: x*x at step 1, then (x*x)*x at step 2 on the same DSP.
  Module ok = parseModule(sharedModule("{step 1, dsp 0}", "{step 2, dsp 0}"));
  EXPECT_NO_THROW(verify(ok, "test"));
  EXPECT_EQ(ok.dspSteps(), 2);
  EXPECT_EQ(ok.dspUnits(), 1);
  EXPECT_EQ(print(ok), print(parseModule(print(ok)))); // bindings round-trip
  // The second product reads the first in the same step.
  EXPECT_THROW(verify(parseModule(sharedModule("{step 1, dsp 0}", "{step 1, dsp 1}")), "t"),
               InternalError);
  // One DSP twice in a step (and the dependency broken too, so use independent steps).
  EXPECT_THROW(verify(parseModule(sharedModule("{step 2, dsp 0}", "{step 2, dsp 0}")), "t"),
               InternalError);
  // A multiply left unscheduled in a dsp-shared module.
  EXPECT_THROW(verify(parseModule(sharedModule("{step 1, dsp 0}", "")), "t"), InternalError);
  // Shared and pipelined at once.
  EXPECT_THROW(
      verify(parseModule(sharedModule("{step 1, dsp 0}", "{step 2, dsp 0}", " pipelined")), "t"),
      InternalError);
}

TEST(IrBindings, BindingsOnlyWhereTheirPassRan) {
  const char* text = "module @b {\n"
                     "  port input \"x\" : fix<8,4> in [-8, 127/16]\n"
                     "  port output \"u\" : fix<16,8> in [-100, 100]\n"
                     "  stage const-muls-lowered widths-inferred\n"
                     "  %0 = input \"x\" : fix<8,4>\n"
                     "  %1 = mul %0, %0 : fix<16,8> {split 18x18}\n"
                     "  output \"u\" %1\n"
                     "}\n";
  EXPECT_THROW(verify(parseModule(text), "t"), InternalError); // not products-split
  std::string onAdd = "module @b {\n"
                      "  port input \"x\" : fix<8,4> in [-8, 127/16]\n"
                      "  port output \"u\" : fix<9,4> in [-100, 100]\n"
                      "  stage const-muls-lowered widths-inferred products-split\n"
                      "  %0 = input \"x\" : fix<8,4>\n"
                      "  %1 = add %0, %0 : fix<9,4> {split 18x18}\n"
                      "  output \"u\" %1\n"
                      "}\n";
  EXPECT_THROW(verify(parseModule(onAdd), "t"), InternalError); // a binding on an add
  for (const char* bad : {"{split 18}", "{split x}", "{frob 1}", "{step 1}", "{step 1, dsp 0"}) {
    std::string t = sharedModule(bad, "{step 2, dsp 0}");
    EXPECT_THROW(parseModule(t), UserError) << bad;
  }
}

namespace {

/// A pipelined module with every flag where its pass would set it (OpFlags).
const std::string kFlagged =
    "module @f {\n"
    "  port input \"x\" : fix<8,4> in [-8, 127/16]\n"
    "  port input \"z\" : fix<8,4> in [-8, 127/16]\n"
    "  port output \"u\" : fix<6,2> in [-4, 4]\n"
    "  port output \"v\" : fix<8,4> in [-8, 8]\n"
    "  stage const-muls-lowered widths-inferred pipelined\n"
    "  %0 = input \"x\" : fix<8,4> {saturated-on-load}  // x\n"
    "  %1 = sat %0, -64, 64 : fix<8,4>  // x_s\n"
    "  %2 = input \"z\" : fix<8,4>  // z\n"
    "  %3 = add %1, %2 : fix<9,4>  // s\n"
    "  %4 = mul %2, %3 : fix<17,8> {b-first}  // p\n"
    "  %5 = trunc %4 offset 32 : fix<11,2>  // p_round\n"
    "  %6 = sat %5, -16, 15 : fix<6,2> {early-compares, split-compares}  // u\n"
    "  %7 = const 12 : fix<5,4> {in-adders}  // c\n"
    "  %8 = csign %7, %2 : fix<5,4> {in-adders}  // dz\n"
    "  %9 = sub %2, %8 : fix<8,4> {fused-csign}  // z1\n"
    "  output \"u\" %6\n"
    "  output \"v\" %9\n"
    "}\n";

/// kFlagged with `from` replaced by `to` (which must occur).
std::string flaggedWith(const std::string& from, const std::string& to) {
  std::string text = kFlagged;
  size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

} // namespace

TEST(IrFlags, RoundTripAndVerify) {
  Module m = parseModule(kFlagged);
  EXPECT_NO_THROW(verify(m, "test"));
  EXPECT_EQ(print(m), kFlagged);
  EXPECT_TRUE(m.ops[0].flags.saturatedOnLoad && m.ops[6].flags.splitCompares &&
              m.ops[9].flags.fusedCSign && m.ops[4].flags.bFirst);
  EXPECT_THROW(parseModule(flaggedWith("{b-first}", "{b-last}")), UserError);
}

// One malformed instance of each flag, each rejected for its own reason.
TEST(IrFlags, TheVerifierRejectsAFlagWhereItsPassWouldNotSetIt) {
  struct Bad {
    const char *from, *to, *reason;
  };
  for (const Bad& bad : {
           // An add of two plain values has no csign to steer; a mul no adder.
           Bad{"fix<9,4>  // s", "fix<9,4> {fused-csign}  // s", "without a csign operand"},
           Bad{"{b-first}", "{b-first, fused-csign}", "fused-csign on a 'mul'"},
           // The csign's reader does not fuse it, so it needs its own signal.
           Bad{"fix<8,4> {fused-csign}", "fix<8,4>", "does not steer it"},
           // The constant's csign has a signal of its own, which needs the constant's.
           Bad{"fix<5,4> {in-adders}  // dz", "fix<5,4>  // dz", "no in-adders csign"},
           // A plain trunc is no register to compare beside; a split needs early compares.
           Bad{"trunc %4 offset 32", "trunc %4", "early-compares without"},
           Bad{"{early-compares, split-compares}", "{split-compares}", "split-compares without"},
           // Not pipelined: no register to absorb a saturation or to compare beside.
           Bad{" pipelined\n", "\n", "saturated-on-load, but"},
           // z has readers besides a sat: it keeps its register.
           Bad{"fix<8,4>  // z", "fix<8,4> {saturated-on-load}  // z", "saturated-on-load, but"},
           // The sum is a, not b.
           Bad{"mul %2, %3", "mul %3, %2", "b-first on a multiply"},
       }) {
    Module m = parseModule(flaggedWith(bad.from, bad.to));
    try {
      verify(m, "test");
      ADD_FAILURE() << "accepted: " << bad.to;
    } catch (const InternalError& e) {
      EXPECT_NE(std::string(e.what()).find(bad.reason), std::string::npos) << e.what();
    }
  }
}
