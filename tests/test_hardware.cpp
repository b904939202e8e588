// Every example through the real tools: verilator --lint-only -Wall is silent, shiftlaw verify
// passes with a bound within 1.25 times the worst error found, yosys synth_ice40 and
// synth_xilinx accept the design, no multiplier cell has a constant operand, and yosys finds
// exactly the multipliers the compiler predicted.
#include "sim/rtl/design_dir.h"
#include "sim/verify/exact_reference.h"
#include "support/random_law.h"
#include "support/run.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <random>

using namespace shiftlaw::testing;
namespace fs = std::filesystem;

namespace {

struct Case {
  std::string name, file, flags;
  /// The largest error_bound / worst found allowed (issue 16: 1.25 on every example). Where a
  /// case is allowed more, its comment says what the analysis does not yet see.
  double boundOverWorst = 1.25;
};

std::vector<Case> cases() {
  const std::string seedRanges =
      "--inputs \"x=[-3.1,0.5],y=[-2.7,2.9],z=[-3.8,3.8]\" --outputs \"u0=[-2,2]\"";
  return {{"thesis_xyz", "thesis_xyz.law", "--max-error 0.02"},
          {"thesis_xyz_default", "thesis_xyz.law", ""},
          // iCE40: the long delay chains in block RAM (delay_lines.cpp), cycle-exact in verify.
          {"thesis_xyz_up5k", "thesis_xyz.law", "--max-error 0.02 --target ice40up5k"},
          {"pendulum_student_up5k", "pendulum_student.law", "--target ice40up5k"},
          {"thesis_raw", "thesis_raw.law", ""},
          {"pendulum", "pendulum.law", ""},
          {"two_output", "two_output.law", ""},
          {"delfly_pd", "delfly_pd.law", ""}, // reads 3 of its 5 inputs
          // sin, cos and tanh: tables (block RAM) with interpolation, pipelined and shared.
          {"functions", "functions.law", ""},
          // At --max-error 0.001 the functions' own bounds dominate, and the analysis takes each
          // whole (the table's or CORDIC's worst code, wherever the sub-box is): 1.50 to 1.55.
          {"functions_dsp2", "functions.law", "--target ice40up5k --dsp 2 --max-error 0.001", 1.6},
          {"delfly_trig", "delfly_trig.law", ""},
          // sin and cos as shift-add CORDICs: no DSP and no block RAM for them.
          {"functions_cordic", "functions.law",
           "--target ice40up5k --functions cordic --max-error 0.001", 1.6},
          {"functions_cordic_dsp2", "functions.law",
           "--target ice40up5k --functions cordic --dsp 2 --max-error 0.001", 1.6},
          {"delfly_trig_cordic", "delfly_trig.law", "--functions cordic"},
          {"seed", "thesis.seed", "--dialect seed " + seedRanges},
          {"seed_pre_sbq", "thesis.seed",
           "--dialect seed --section pre-quantized --coeffs sbq " + seedRanges},
          {"pysindy", "thesis.pysindy",
           "--dialect pysindy --inputs \"x0=[-3.1,0.5],x1=[-2.7,2.9],x2=[-3.8,3.8]\" --outputs "
           "\"u0=[-2,2]\""},
          {"random_1", "random:1", ""},
          {"random_2", "random:2", "--coeffs csd:2"},
          // Coefficients of any value at --max-error 0.01: the floors of its long shift-add sums
          // line up less often than the analysis assumes, 1.31 (1.30 with 20 million search
          // evaluations, 1.33 with --precision global).
          {"random_3", "random:3", "--max-error 0.01", 1.35},
          // Products wider than the UP5K's 16 x 16 ports, split into partial products.
          {"wide_ports", "wide_ports.law", "--target ice40up5k --max-error 0.01"},
          // DSP-shared schedules (II > 1): the same numbers, fewer multipliers.
          {"thesis_xyz_dsp1", "thesis_xyz.law", "--max-error 0.02 --target ice40up5k --dsp 1"},
          {"thesis_xyz_dsp2", "thesis_xyz.law", "--max-error 0.02 --target ice40up5k --dsp 2"},
          {"thesis_raw_dsp4", "thesis_raw.law", "--dsp 4"},
          {"two_output_dsp2", "two_output.law", "--dsp 2"},
          // 16 x 16 ports and --dsp: the default target gives way to the best reachable bound.
          {"two_output_dsp2_up5k", "two_output.law", "--dsp 2 --target ice40up5k"},
          {"random_4_dsp1", "random:4", "--dsp 1"},
          {"random_5_dsp2", "random:5", "--dsp 2"},
          // Degenerate laws (the class of `u = 0`, whose C model once failed -Werror).
          {"zero", "text:zero.law", ""},
          {"constant", "text:constant.law", ""},
          {"identity", "text:identity.law", ""},
          {"zero_dsp1", "text:zero.law", "--dsp 1"},
          // Keywords as the file's name and as let names, and lets named like the backend's
          // derived signals (u_r is an output register under --dsp).
          {"keyword_names", "text:wire.law", "--max-error 0.01"},
          {"keyword_names_dsp1", "text:wire.law", "--max-error 0.01 --target ice40up5k --dsp 1"},
          // An accumulator wide enough that saturation's compares split in two (verilog.cpp,
          // earlyCompare); verify's 100,000 vectors cover all 4096 codes of the one input, so
          // both limits are checked at every code around them.
          {"saturation_split", "text:saturating.law", "--frac-bits 30"},
          // Input limits that are no power of two and not symmetric: the input register
          // saturates as it loads, through compares written as logic on the port's bits
          // (verilog.cpp, compareLogic); the 100,000 vectors cover all 1024 codes of each
          // 10-bit input, the codes on either side of both limits included.
          {"input_limits", "text:input_limits.law", ""}};
}

/// The inline laws of the "text:" cases.
std::string inlineLaw(const std::string& file) {
  if (file == "zero.law") return "input x in [-1, 1]\noutput u in [-2, 2]\nu = 0\n";
  if (file == "constant.law") return "input x in [-1, 1]\noutput u in [-2, 2]\nu = 5\n";
  if (file == "identity.law") return "input x in [-1, 1]\noutput u in [-2, 2]\nu = x\n";
  if (file == "saturating.law")
    return "input x in [-4, 4] fix(12, 8)\noutput u in [-1.5, 1.25] fix(16, 12)\n"
           "u = 0.9*x + 0.1 - 0.1*x^2\n";
  if (file == "input_limits.law")
    return "input x in [-0.3, 0.7] fix(10, 8)\ninput y in [-1.75, 0.2] fix(10, 8)\n"
           "output u in [-2, 2] fix(16, 12)\nu = x - 0.5*y\n";
  if (file == "wire.law")
    return "input x in [-4, 4]\ninput y in [-4, 4]\noutput u in [-8, 8]\noutput v in [-8, 8]\n"
           "let reg = (x - 0.1) / 3\nlet logic = (y + 0.3) / 5\nlet u_r = reg * logic\n"
           "let x_q = (x + y - 0.7) / 7\nu = u_r * x + x_q * y + reg\nv = logic * x_q - u_r\n";
  ADD_FAILURE() << file;
  return "";
}

// Test logs name the case, not its bytes.
void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name;
}

class Hardware : public ::testing::TestWithParam<Case> {};

bool constantBits(const nlohmann::json& bits) {
  for (const auto& b : bits)
    if (b.is_number()) return false;
  return true;
}

TEST_P(Hardware, LintVerifyAndSynthesize) {
  const Case& c = GetParam();
  fs::path dir = scratchDir("hw-" + c.name);
  std::string law = examplePath(c.file);
  if (c.file.rfind("random:", 0) == 0) {
    law = (dir / "random.law").string();
    std::ofstream(law) << randomLaw(std::stoull(c.file.substr(7)),
                                    {4, 2, 20, 4, c.name != "random_3"});
  }
  if (c.file.rfind("text:", 0) == 0) {
    law = (dir / c.file.substr(5)).string();
    std::ofstream(law) << inlineLaw(c.file.substr(5));
  }
  fs::path out = dir / "design";
  RunResult compile = run(binary() + " compile " + law + " --out " + out.string() + " " + c.flags);
  ASSERT_EQ(compile.status, 0) << compile.out;
  auto report = nlohmann::json::parse(readFile(out / "report.json"));
  std::string top = report["top"];
  fs::path v = out / (top + ".v");

  RunResult lint = run("verilator --lint-only -Wall " + v.string());
  EXPECT_EQ(lint.status, 0) << lint.out;
  EXPECT_EQ(lint.out, "") << "lint warnings";

  RunResult verify = run(binary() + " verify " + out.string());
  EXPECT_EQ(verify.status, 0) << verify.out;
  EXPECT_NE(verify.out.find("verify: PASSED"), std::string::npos) << verify.out;
  // The proven bound is close to what happens: within 1.25 times the worst error that the
  // random vectors and the targeted search find (0 when no vector has any error).
  const std::string ratioKey = "error_bound / worst found = ";
  size_t at = verify.out.find(ratioKey);
  ASSERT_NE(at, std::string::npos) << verify.out;
  double ratio = std::stod(verify.out.substr(at + ratioKey.size()));
  EXPECT_LE(ratio, c.boundOverWorst) << "the bound is loose against the worst found:\n"
                                     << verify.out;

  // Coarse-grain netlist: every $mul has two variable operands; their number is predicted.
  fs::path coarse = dir / "coarse.json";
  RunResult y1 = run("yosys -q -p \"read_verilog " + v.string() + "; hierarchy -top " + top +
                     "; proc; opt; wreduce; opt_clean; write_json " + coarse.string() + "\"");
  ASSERT_EQ(y1.status, 0) << y1.out;
  auto netlist = nlohmann::json::parse(readFile(coarse));
  int muls = 0;
  for (auto& [name, cell] : netlist["modules"][top]["cells"].items()) {
    if (cell["type"] != "$mul") continue;
    ++muls;
    EXPECT_FALSE(constantBits(cell["connections"]["A"])) << name << " has a constant operand";
    EXPECT_FALSE(constantBits(cell["connections"]["B"])) << name << " has a constant operand";
  }
  EXPECT_EQ(muls, report["ops"]["dsp_mults"].get<int>());
  if (c.name.size() > 5 && c.name.substr(c.name.size() - 5) == "_up5k" &&
      c.flags.find("--dsp") == std::string::npos)
    EXPECT_GT(report["ops"]["block_ram_delay_lines"].get<int>(), 0) << "no delay line in block RAM";

  RunResult ice =
      run("yosys -q -p \"read_verilog " + v.string() + "; synth_ice40 -dsp -top " + top + "\"");
  EXPECT_EQ(ice.status, 0) << ice.out;
  RunResult xil = run("yosys -q -p \"read_verilog " + v.string() +
                      "; synth_xilinx -family xc7 -top " + top + "\"");
  EXPECT_EQ(xil.status, 0) << xil.out;
}

INSTANTIATE_TEST_SUITE_P(Examples, Hardware, ::testing::ValuesIn(cases()),
                         [](const auto& info) { return info.param.name; });

} // namespace

namespace {

// The worst-input search ranks inputs by ExactReference::approximateError (long double) and
// reports the witness's exact error: the ranking must agree with the exact error (GMP for a
// polynomial law, MPFR at 512 bits for one with sin, cos and tanh) to far below any error a
// design has.
TEST(ExactReference, TheSearchsLongDoubleRankingAgreesWithTheExactError) {
  for (const char* law : {"thesis_xyz.law", "functions.law"}) {
    fs::path dir = scratchDir(std::string("exact-") + law);
    ASSERT_EQ(run(binary() + " compile " + examplePath(law) + " --out " + dir.string()).status, 0);
    shiftlaw::sim::DesignFiles design = shiftlaw::sim::readDesignDir(dir.string());
    std::vector<int> fracs;
    for (const auto& p : design.tape.inputs)
      fracs.push_back(p.frac);
    shiftlaw::sim::ExactReference exact(design.law, fracs);
    std::mt19937_64 rng(7);
    std::vector<int64_t> x(design.tape.inputs.size()), out(design.tape.outputs.size()),
        scratch(design.tape.numSlots);
    double largest = 0;
    for (int v = 0; v < 2000; ++v) {
      for (size_t i = 0; i < x.size(); ++i) {
        const auto& p = design.tape.inputs[i];
        x[i] = std::uniform_int_distribution<int64_t>(p.qlo, p.qhi)(rng);
      }
      design.tape.run(x.data(), out.data(), scratch.data());
      for (size_t k = 0; k < out.size(); ++k) {
        int frac = design.tape.outputs[k].frac;
        double e = exact.error(k, x.data(), out[k], frac);
        EXPECT_NEAR(exact.approximateError(k, x.data(), out[k], frac), e, 1e-12) << law;
        largest = std::max(largest, e);
      }
    }
    EXPECT_GT(largest, 1e-6) << law << ": the comparison saw real errors";
  }
}

} // namespace
