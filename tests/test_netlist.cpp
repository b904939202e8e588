// verify --netlist with the real tools: yosys's netlist, flattened through its own cell models,
// simulated by Verilator on the RTL's vectors. Two of the designs below were wrong in yosys's
// netlist until the Verilog emitter worked around it (compiler/backend/verilog.cpp): the thesis
// law on xc7 (the pre-adder's operands extended with zeros) and the pendulum laws on ice40up5k
// (a partial product's addend left undriven).
#include "support/run.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>
#include <regex>

using namespace shiftlaw::testing;
namespace fs = std::filesystem;

namespace {

fs::path compiled(const std::string& law, const std::string& name, const std::string& flags) {
  fs::path dir = scratchDir("netlist-" + name) / "d";
  RunResult c =
      run(binary() + " compile " + examplePath(law) + " --out " + dir.string() + " " + flags);
  EXPECT_EQ(c.status, 0) << c.out;
  return dir;
}

RunResult verifyNetlist(const fs::path& dir, const std::string& flags = "") {
  return run(binary() + " verify " + dir.string() + " --netlist --vectors 20000 --search 0 " +
             flags);
}

/// The synthesised netlist verify cached (in the target's cells).
std::string synthesised(const fs::path& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir / ".verify"))
    if (e.path().filename() == "synthesised.v") return readFile(e.path());
  ADD_FAILURE() << "no synthesised netlist under " << dir / ".verify";
  return "";
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
    ++n;
  return n;
}

} // namespace

TEST(Netlist, TheThesisLawOnXc7UsesThePreAdderAndMatches) {
  fs::path dir = compiled("thesis_xyz.law", "xc7", "--max-error 0.02 --target xc7");
  RunResult r = verifyNetlist(dir);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("verify: netlist PASSED (xc7: 7 DSP48E1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("on the same 20008 vectors"), std::string::npos) << r.out;
  // The case yosys got wrong: adds packed into the DSP48E1's pre-adder.
  EXPECT_GE(count(synthesised(dir), ".USE_DPORT(\"TRUE\")"), 1);
}

TEST(Netlist, ThePendulumStudentOnUp5kHasEveryPredictedMac) {
  fs::path dir = compiled("pendulum_student.law", "up5k", "--target ice40up5k");
  RunResult r = verifyNetlist(dir);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("verify: netlist PASSED (ice40up5k: 7 SB_MAC16"), std::string::npos)
      << r.out;
  // Its chained partial products are the case yosys left with an undriven addend (C and D x).
  std::string netlist = synthesised(dir);
  EXPECT_EQ(count(netlist, "SB_MAC16 #("), 7);
  EXPECT_EQ(count(netlist, "16'hxxxx"), 0);
}

TEST(Netlist, ANetlistWithOneLutFlippedFails) {
  fs::path dir = compiled("pendulum.law", "flip", "--target ice40up5k");
  ASSERT_EQ(verifyNetlist(dir).status, 0);
  std::string netlist = synthesised(dir);
  // The first LUT's function complemented: LUT_INIT(16'hXXXX) -> ~XXXX.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(netlist, m, std::regex("\\.LUT_INIT\\(16'h([0-9a-f]{4})\\)")));
  unsigned init = std::stoul(m[1].str(), nullptr, 16);
  std::string flipped = netlist;
  flipped.replace(static_cast<size_t>(m.position(1)), 4, fmt::format("{:04x}", ~init & 0xffffu));
  fs::path broken = dir.parent_path() / "broken.v", same = dir.parent_path() / "same.v";
  std::ofstream(broken) << flipped;
  std::ofstream(same) << netlist;
  RunResult bad = verifyNetlist(dir, "--netlist-file " + broken.string());
  EXPECT_EQ(bad.status, 1) << bad.out;
  EXPECT_NE(bad.out.find("verify: FAILED\nthe netlist: vector"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find(": netlist "), std::string::npos) << bad.out;
  // The control: the same netlist, unedited, through the same path.
  RunResult good = verifyNetlist(dir, "--netlist-file " + same.string());
  EXPECT_EQ(good.status, 0) << good.out;
}

TEST(Netlist, CellsWithoutAModelAreNamed) {
  // yosys 0.23 has no simulation model of ECP5's MULT18X18D: said, and the RTL still verified.
  fs::path dir = compiled("pendulum.law", "ecp5", "--target ecp5");
  RunResult r = verifyNetlist(dir);
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("verify: PASSED"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("was not simulated: yosys has no simulation model of MULT18X18D "
                       "[W-netlist]"),
            std::string::npos)
      << r.out;
}

TEST(Netlist, TheGenericFlowNeedsNoModels) {
  // A generic design synthesised by yosys's generic flow: its gates need no models.
  fs::path dir = compiled("delfly_pd.law", "generic", "");
  RunResult r = verifyNetlist(dir);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("verify: netlist PASSED (generic: yosys's gates only)"), std::string::npos)
      << r.out;
}

TEST(Netlist, TheSpiControllersNetlistFliesThePendulum) {
  // The board's logic (the peripheral around the core) as yosys builds it, in the loop for 20
  // episodes; cosim checks every step against the fixed-point model and fails on a difference.
  fs::path dir = compiled("pendulum_student.law", "spi", "--target ice40up5k");
  RunResult r = run(binary() + " cosim " + dir.string() +
                    " --env pendulum --interface spi --netlist --seeds 0..19");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("over 20 episodes: the ice40up5k netlist == interpreter on every step"),
            std::string::npos)
      << r.out;
}

TEST(Netlist, CosimRefusesANetlistItCannotSimulate) {
  fs::path dir = compiled("pendulum.law", "cosim-ecp5", "--target ecp5");
  RunResult r = run(binary() + " cosim " + dir.string() + " --env pendulum --netlist --seeds 0..1");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("yosys has no simulation model of MULT18X18D [E-limit]"), std::string::npos)
      << r.out;
}
