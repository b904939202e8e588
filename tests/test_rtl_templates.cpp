// rtl_templates/ on its own: the template engine's contract, `verilator --lint-only -Wall` on
// every Verilog template (around a stub core and a real one), the pins against the wrapper's
// ports, and the Verilator harness compiled warning-free with each front end against the
// ports header of a real design; and the harness's one latency check failing verify and
// cosim alike. Every embedded template must be covered by one of these.
#include "support/run.h"

#include "sim/rtl/design_dir.h"
#include "sim/rtl/rtl_template.h"
#include "sim/rtl/spi_wrapper.h"
#include "sim/rtl/verilator_harness.h"
#include "support/diagnostics.h"
#include "synth/boards.h"
#include "synth/synthesize.h"

#include <gtest/gtest.h>

#include <set>
#include <sstream>

using namespace shiftlaw::testing;
namespace fs = std::filesystem;
namespace sim = shiftlaw::sim;
namespace synth = shiftlaw::synth;
using shiftlaw::InternalError;

namespace {

/// The templates each test below checks; a template missing here fails EveryTemplateIsChecked.
const std::set<std::string> kVerilogTemplates = {"serial_wrapper.v.in", "shiftlaw_spi.v",
                                                 "spi_wrapper.v.in", "board_top.v.in"};
const std::set<std::string> kPinTemplates = {"up5k_sg48.pcf", "boards/upduino3.pcf",
                                             "boards/icebreaker.pcf"};
const std::set<std::string> kHarnessTemplates = {"harness/harness.h",        "harness/ports.h.in",
                                                 "harness/verify_main.cpp",  "harness/cosim_abi.h",
                                                 "harness/cosim_lib.cpp",    "harness/spi_master.h",
                                                 "harness/cosim_spi_lib.cpp"};

TEST(TemplateEngine, FillsNamedPlaceholdersAndLeavesOtherBracesAlone) {
  // Verilog's replications and nested concatenations are not placeholders.
  std::string text = "module {{NAME}}; assign y = {{{WIDTH}}{a}}; assign z = {{2{b}}, c}; "
                     "{{ SPACED }} {{lower}}\n";
  EXPECT_EQ(sim::fillPlaceholders("t", text, {{"NAME", "m"}, {"WIDTH", "4"}}),
            "module m; assign y = {4{a}}; assign z = {{2{b}}, c}; {{ SPACED }} {{lower}}\n");
  EXPECT_EQ(sim::fillPlaceholders("t", "{{A}}{{A}}{{B}}", {{"A", "1"}, {"B", ""}}), "11");
}

TEST(TemplateEngine, MissingAndUnusedValuesAreBugs) {
  EXPECT_THROW(sim::fillPlaceholders("t", "{{A}} {{B}}", {{"A", "1"}}), InternalError);
  EXPECT_THROW(sim::fillPlaceholders("t", "{{A}}", {{"A", "1"}, {"C", "2"}}), InternalError);
  EXPECT_THROW(sim::rtlTemplate("no_such_template.v"), InternalError);
}

TEST(TemplateEngine, EmbeddedTextIsTheFile) {
  for (const std::string& name : sim::rtlTemplateNames())
    EXPECT_EQ(sim::rtlTemplate(name),
              readFile(fs::path(SHIFTLAW_SOURCE_DIR) / "rtl_templates" / name))
        << name;
}

TEST(RtlTemplates, EveryTemplateIsChecked) {
  for (const std::string& name : sim::rtlTemplateNames())
    EXPECT_TRUE(kVerilogTemplates.count(name) || kPinTemplates.count(name) ||
                kHarnessTemplates.count(name))
        << "rtl_templates/" << name << " is not linted or compiled by this test";
}

/// A core with the ports of a compiled design (two inputs, two outputs, latency 1).
const char* kStubCore = R"(`default_nettype none
module stub (
  input  wire clk,
  input  wire rst,
  input  wire in_valid,
  output wire in_ready,
  input  wire signed [7:0] a,
  input  wire signed [3:0] b,
  output reg  signed [7:0] u,
  output reg  signed [3:0] v,
  output reg  out_valid
);
  assign in_ready = 1'b1;
  always @(posedge clk) begin
    out_valid <= !rst && in_valid;
    u <= a;
    v <= b;
  end
endmodule
`default_nettype wire
)";

const char* kStubReport = R"({"inputs": [{"name": "a", "width": 8}, {"name": "b", "width": 4}],
  "outputs": [{"name": "u", "width": 8}, {"name": "v", "width": 4}]})";

/// "" when `verilator --lint-only -Wall` accepts the files silently, else its output.
std::string lint(const std::string& top, const std::vector<fs::path>& files) {
  std::string command = "verilator --lint-only -Wall --top-module " + top;
  for (const auto& f : files)
    command += " " + f.string();
  RunResult r = run(command);
  return r.status == 0 ? r.out : "exit " + std::to_string(r.status) + ":\n" + r.out;
}

/// A compiled example's design directory.
fs::path compileExample(const std::string& name, const std::string& law, const std::string& flags) {
  fs::path dir = scratchDir("rtl-templates-" + name) / "design";
  RunResult c =
      run(binary() + " compile " + examplePath(law) + " --out " + dir.string() + " " + flags);
  EXPECT_EQ(c.status, 0) << c.out;
  return dir;
}

TEST(RtlTemplates, SerialWrapperLintsAroundAStubCore) {
  fs::path dir = scratchDir("rtl-templates-stub");
  std::ofstream(dir / "stub.v") << kStubCore;
  // Named after its module, as -Wall's DECLFILENAME wants.
  std::ofstream(dir / "stub_serial.v") << synth::serialWrapper("stub", "stub", kStubReport);
  EXPECT_EQ(lint("stub_serial", {dir / "stub.v", dir / "stub_serial.v"}), "");
}

TEST(RtlTemplates, SerialWrapperLintsAroundACompiledDesign) {
  fs::path design = compileExample("wrapper", "two_output.law", "--target ice40up5k");
  sim::DesignFiles d = sim::readDesignDir(design.string());
  fs::path wrapper = design / (d.top + "_serial.v");
  std::ofstream(wrapper) << synth::serialWrapper(d.top, d.top, d.reportText);
  EXPECT_EQ(lint(d.top + "_serial", {design / (d.top + ".v"), wrapper}), "");
}

/// The pins a .pcf constrains.
std::set<std::string> pcfPins(const std::string& pcf) {
  std::set<std::string> pins;
  std::istringstream in(pcf);
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string command, pin;
    if (words >> command >> pin && command == "set_io") pins.insert(pin);
  }
  return pins;
}

/// A module's port names: the lines from "module ..." up to ");", each "... name," or
/// "... name  // comment".
std::set<std::string> modulePorts(const std::string& verilog) {
  std::set<std::string> ports;
  std::istringstream in(verilog);
  bool inPorts = false;
  for (std::string line; std::getline(in, line);) {
    line = line.substr(0, line.find("//"));
    while (!line.empty() && line.back() == ' ')
      line.pop_back();
    if (line.rfind("module ", 0) == 0)
      inPorts = true;
    else if (line == ");")
      inPorts = false;
    else if (inPorts && !line.empty()) {
      std::string name = line.substr(line.find_last_of(' ') + 1);
      if (name.back() == ',') name.pop_back();
      ports.insert(name);
    }
  }
  return ports;
}

TEST(RtlTemplates, PinsAreTheWrapperPorts) {
  EXPECT_EQ(pcfPins(synth::serialPins(shiftlaw::targetCaps("ice40up5k"))),
            modulePorts(synth::serialWrapper("stub", "stub", kStubReport)));
}

TEST(RtlTemplates, SpiPeripheralLintsOnItsOwn) {
  fs::path dir = scratchDir("rtl-templates-spi");
  std::ofstream(dir / "shiftlaw_spi.v") << sim::spiPeripheral();
  EXPECT_EQ(lint("shiftlaw_spi", {dir / "shiftlaw_spi.v"}), "");
}

/// The SPI controller <top>_spi of a compiled example, linted with its peripheral and core.
void lintSpiWrapper(const std::string& name, const std::string& law, const std::string& flags) {
  fs::path design = compileExample(name, law, flags);
  sim::DesignFiles d = sim::readDesignDir(design.string());
  std::ofstream(design / "shiftlaw_spi.v") << sim::spiPeripheral();
  std::ofstream(design / (d.top + "_spi.v")) << sim::spiWrapper(d.top, d.top, d);
  EXPECT_EQ(lint(d.top + "_spi",
                 {design / (d.top + ".v"), design / "shiftlaw_spi.v", design / (d.top + "_spi.v")}),
            "")
      << law;
}

TEST(RtlTemplates, SpiWrapperLintsAroundCompiledDesigns) {
  lintSpiWrapper("spi-two", "two_output.law", "--target ice40up5k");
  // Five inputs and two outputs whose widths are not whole bytes (sign-extension bits unused).
  lintSpiWrapper("spi-delfly", "delfly_pd.law", "--target ice40up5k --max-error 0.01");
  lintSpiWrapper("spi-shared", "thesis_xyz.law", "--target ice40up5k --max-error 0.02 --dsp 2");
}

/// SB_HFOSC as far as verilator needs to know it (yosys has the primitive); the divider is
/// the board top's business, not this model's.
const char* kOscillatorModel = R"(`default_nettype none
/* verilator lint_off UNUSEDPARAM */
module SB_HFOSC #(parameter CLKHF_DIV = "0b00") (
  input  wire CLKHFPU,
  input  wire CLKHFEN,
  output wire CLKHF
);
  assign CLKHF = CLKHFPU & CLKHFEN;
endmodule
`default_nettype wire
)";

TEST(RtlTemplates, BoardTopsLintAndTheirPinsAreTheirPorts) {
  fs::path design = compileExample("board", "two_output.law", "--target ice40up5k");
  sim::DesignFiles d = sim::readDesignDir(design.string());
  std::ofstream(design / "shiftlaw_spi.v") << sim::spiPeripheral();
  std::ofstream(design / (d.top + "_spi.v")) << sim::spiWrapper(d.top, d.top, d);
  std::ofstream(design / "SB_HFOSC.v") << kOscillatorModel;
  for (const auto& board : synth::boards()) {
    std::string top = synth::boardTop(board, d.top, d.top, 48);
    fs::path file = design / (d.top + "_" + board.name + ".v");
    std::ofstream(file) << top;
    EXPECT_EQ(
        lint(d.top + "_" + board.name, {design / (d.top + ".v"), design / "shiftlaw_spi.v",
                                        design / (d.top + "_spi.v"), design / "SB_HFOSC.v", file}),
        "")
        << board.name;
    EXPECT_EQ(pcfPins(synth::boardPins(board)), modulePorts(top)) << board.name;
  }
}

/// Compiles `source` in `dir` warning-free against the verilated model in dir/obj.
std::string compileHarness(const fs::path& dir, const std::string& source, bool trace) {
  std::string include = std::string(SHIFTLAW_VERILATOR_ROOT) + "/include";
  RunResult r = run("c++ -std=c++17 -fsyntax-only -Wall -Wextra -Werror -DVM_TRACE=" +
                    std::string(trace ? "1" : "0") + " -I" + dir.string() + " -isystem " +
                    (dir / "obj").string() + " -isystem " + include + " -isystem " + include +
                    "/vltstd " + (dir / source).string());
  return r.status == 0 ? r.out : "exit " + std::to_string(r.status) + ":\n" + r.out;
}

void checkHarness(const std::string& name, const std::string& law, const std::string& flags) {
  fs::path design = compileExample(name, law, flags);
  sim::DesignFiles d = sim::readDesignDir(design.string());
  fs::path dir = design.parent_path() / "harness";
  fs::create_directories(dir);
  RunResult v = run("verilator --cc --trace -Mdir " + (dir / "obj").string() + " " +
                    (design / (d.top + ".v")).string());
  ASSERT_EQ(v.status, 0) << v.out;
  fs::copy_file(design / (d.top + ".h"), dir / (d.top + ".h"));
  for (auto frontEnd : {sim::HarnessFrontEnd::Verify, sim::HarnessFrontEnd::Cosim}) {
    std::vector<sim::HarnessFile> files = sim::harnessFiles(d, frontEnd);
    sim::writeHarness(dir, files);
    for (bool trace : {false, true})
      EXPECT_EQ(compileHarness(dir, files.back().name, trace), "")
          << files.back().name << (trace ? " with" : " without") << " tracing";
  }
}

TEST(RtlTemplates, HarnessCompilesForAPipelinedDesign) {
  checkHarness("pipelined", "two_output.law", "");
}

TEST(RtlTemplates, HarnessCompilesForADspSharedDesign) {
  checkHarness("shared", "thesis_xyz.law", "--max-error 0.02 --target ice40up5k --dsp 2");
}

TEST(RtlTemplates, SpiHarnessCompilesAroundTheController) {
  fs::path design = compileExample("spi-harness", "delfly_pd.law", "--target ice40up5k");
  sim::DesignFiles d = sim::readDesignDir(design.string());
  fs::path dir = design.parent_path() / "harness";
  fs::create_directories(dir);
  std::ofstream(dir / "shiftlaw_spi.v") << sim::spiPeripheral();
  std::ofstream(dir / (d.top + "_spi.v")) << sim::spiWrapper(d.top, d.top, d);
  RunResult v = run("verilator --cc --trace --top-module " + d.top + "_spi -Mdir " +
                    (dir / "obj").string() + " " + (design / (d.top + ".v")).string() + " " +
                    (dir / "shiftlaw_spi.v").string() + " " + (dir / (d.top + "_spi.v")).string());
  ASSERT_EQ(v.status, 0) << v.out;
  std::vector<sim::HarnessFile> files = sim::harnessFiles(d, sim::HarnessFrontEnd::CosimSpi);
  sim::writeHarness(dir, files);
  for (bool trace : {false, true})
    EXPECT_EQ(compileHarness(dir, files.back().name, trace), "")
        << (trace ? "with" : "without") << " tracing";
}

// The latency check lives once, in harness.h: a design whose report claims one cycle more
// than its pipeline has fails verify and cosim alike.
TEST(RtlTemplates, BothFrontEndsCatchAWrongLatency) {
  fs::path design =
      compileExample("latency", "thesis_xyz.law", "--max-error 0.02 --target ice40up5k --dsp 2");
  sim::DesignFiles d = sim::readDesignDir(design.string());
  std::string report = readFile(design / "report.json");
  std::string claimed = "\"latency_cycles\": " + std::to_string(d.latency);
  size_t at = report.find(claimed);
  ASSERT_NE(at, std::string::npos);
  report.replace(at, claimed.size(), "\"latency_cycles\": " + std::to_string(d.latency + 1));
  std::ofstream(design / "report.json") << report;

  RunResult verify = run(binary() + " verify " + design.string() + " --vectors 100");
  EXPECT_EQ(verify.status, 1) << verify.out;
  EXPECT_NE(verify.out.find("FAIL vector 0: out_valid after edge " + std::to_string(d.latency) +
                            ", expected " + std::to_string(d.latency + 1)),
            std::string::npos)
      << verify.out;
  RunResult cosim = run(binary() + " cosim " + design.string() + " --env pendulum --seeds 0..0");
  EXPECT_EQ(cosim.status, 1) << cosim.out;
  EXPECT_NE(cosim.out.find("RTL timing violation"), std::string::npos) << cosim.out;
}

} // namespace
