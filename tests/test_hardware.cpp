// Every example through the real tools: verilator --lint-only -Wall is silent, shiftlaw verify
// passes, yosys synth_ice40 and synth_xilinx accept the design, no multiplier cell has a
// constant operand, and yosys finds exactly the multipliers the compiler predicted.
#include "support/random_law.h"
#include "support/run.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

using namespace shiftlaw::testing;
namespace fs = std::filesystem;

namespace {

struct Case {
  std::string name, file, flags;
};

std::vector<Case> cases() {
  const std::string seedRanges =
      "--inputs \"x=[-3.1,0.5],y=[-2.7,2.9],z=[-3.8,3.8]\" --outputs \"u0=[-2,2]\"";
  return {{"thesis_xyz", "thesis_xyz.law", "--max-error 0.02"},
          {"thesis_xyz_default", "thesis_xyz.law", ""},
          {"thesis_raw", "thesis_raw.law", ""},
          {"pendulum", "pendulum.law", ""},
          {"two_output", "two_output.law", ""},
          {"delfly_pd", "delfly_pd.law", ""}, // reads 3 of its 5 inputs
          {"seed", "thesis.seed", "--dialect seed " + seedRanges},
          {"seed_pre_sbq", "thesis.seed",
           "--dialect seed --section pre-quantized --coeffs sbq " + seedRanges},
          {"pysindy", "thesis.pysindy",
           "--dialect pysindy --inputs \"x0=[-3.1,0.5],x1=[-2.7,2.9],x2=[-3.8,3.8]\" --outputs "
           "\"u0=[-2,2]\""},
          {"random_1", "random:1", ""},
          {"random_2", "random:2", "--coeffs csd:2"},
          {"random_3", "random:3", "--max-error 0.01"},
          // Products wider than the UP5K's 16 x 16 ports, split into partial products.
          {"wide_ports", "wide_ports.law", "--target ice40up5k --max-error 0.01"},
          // DSP-shared schedules (II > 1): the same numbers, fewer multipliers.
          {"thesis_xyz_dsp1", "thesis_xyz.law", "--max-error 0.02 --target ice40up5k --dsp 1"},
          {"thesis_xyz_dsp2", "thesis_xyz.law", "--max-error 0.02 --target ice40up5k --dsp 2"},
          {"thesis_raw_dsp4", "thesis_raw.law", "--dsp 4"},
          {"two_output_dsp2", "two_output.law", "--dsp 2"},
          {"random_4_dsp1", "random:4", "--dsp 1"},
          {"random_5_dsp2", "random:5", "--dsp 2"}};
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
