// shiftlaw synth with the real tools: yosys's DSP count equals the compiler's prediction, and
// iCE40 UP5K designs place and route inside the serial wrapper.
#include "support/run.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

using namespace shiftlaw::testing;
namespace fs = std::filesystem;

namespace {

nlohmann::json synth(const std::string& law, const std::string& name,
                     const std::string& compileFlags, const std::string& synthFlags,
                     nlohmann::json* report = nullptr) {
  fs::path dir = scratchDir("synth-" + name) / "d";
  RunResult c = run(binary() + " compile " + law + " --out " + dir.string() + " " + compileFlags);
  EXPECT_EQ(c.status, 0) << c.out;
  RunResult s = run(binary() + " synth " + dir.string() + " " + synthFlags);
  EXPECT_EQ(s.status, 0) << s.out;
  if (report) *report = nlohmann::json::parse(readFile(dir / "report.json"));
  return nlohmann::json::parse(readFile(dir / "synth.json"));
}

TEST(Synth, ThesisLawOnUp5k) {
  auto j = synth(examplePath("thesis_xyz.law"), "up5k", "--max-error 0.02 --target ice40up5k",
                 "--seeds 1");
  EXPECT_EQ(j["target"], "ice40up5k");
  EXPECT_EQ(j["dsps"], j["predicted_dsps"]);
  EXPECT_LE(j["dsps"].get<int>(), 8); // the part has 8 SB_MAC16
  EXPECT_EQ(j["cells"]["SB_MAC16"], j["dsps"]);
  EXPECT_GT(j["fmax_mhz"].get<double>(), 12.0); // met the 12 MHz constraint at least
  EXPECT_LE(j["utilization"]["ICESTORM_LC"]["used"].get<int>(), 5280);
  // The naive baseline (a * for every product and constant, one flat sum) on the same target.
  EXPECT_GE(j["baseline"]["dsps"].get<int>(), 2 * j["dsps"].get<int>());
  EXPECT_GT(j["baseline"]["luts"].get<int>(), j["luts"].get<int>());
  EXPECT_FALSE(j["baseline"]["fits"].get<bool>()); // far more SB_MAC16 than the UP5K's 8
  // icetime's independent estimate of the same placement; it is pessimistic through SB_MAC16
  // paths (reference/fpga.md), so only its order of magnitude is checked.
  double icetime = j["icetime_mhz"].get<double>();
  EXPECT_GT(icetime, 0.3 * j["fmax_mhz"].get<double>());
  EXPECT_LT(icetime, 1.5 * j["fmax_mhz"].get<double>());
  // docs/dsp-mapping.md quotes this synthesis (issue 32: it fell behind the code): its row's
  // SB_MAC16, LUT4, FF and carry counts and the logic cells placed (packing is before placement,
  // so one seed gives the three seeds' count).
  std::string doc = readFile(fs::path(SHIFTLAW_SOURCE_DIR) / "docs" / "dsp-mapping.md");
  auto at = doc.find("| shiftlaw, II = 1 |");
  ASSERT_NE(at, std::string::npos);
  std::string row = doc.substr(at, doc.find('\n', at) - at);
  std::vector<std::string> cells;
  for (size_t from = 1, bar; (bar = row.find('|', from)) != std::string::npos; from = bar + 1)
    cells.push_back(row.substr(from + 1, bar - from - 2));
  ASSERT_EQ(cells.size(), 7u) << row;
  EXPECT_EQ(cells[1], std::to_string(j["dsps"].get<int>())) << row;
  EXPECT_EQ(cells[2], std::to_string(j["luts"].get<int>())) << row;
  EXPECT_EQ(cells[3], std::to_string(j["ffs"].get<int>())) << row;
  EXPECT_EQ(cells[4], std::to_string(j["carries"].get<int>())) << row;
  EXPECT_EQ(cells[6],
            std::to_string(j["utilization"]["ICESTORM_LC"]["used"].get<int>()) + " / 5280")
      << row;
}

TEST(Synth, XilinxCountsMatchThePrediction) {
  auto j = synth(examplePath("two_output.law"), "xc7", "--target xc7", "");
  EXPECT_EQ(j["dsps"], j["predicted_dsps"]);
  EXPECT_EQ(j["pre_adders"], j["predicted_pre_adders"]);
}

// The Horner steps' A + B become DSP48E1 pre-adders (USE_DPORT), as many as the compiler
// predicts: three of the thesis law's four steps are sums; the fourth, 8 * (y * ...) - 5 * y,
// is a subtraction, which yosys 0.23 does not pack.
TEST(Synth, XilinxPreAddersTakeTheHornerSums) {
  auto j = synth(examplePath("thesis_xyz.law"), "xc7-thesis", "--max-error 0.02 --target xc7", "");
  EXPECT_EQ(j["dsps"], j["predicted_dsps"]);
  EXPECT_EQ(j["pre_adders"], j["predicted_pre_adders"]);
  EXPECT_EQ(j["pre_adders"].get<int>(), 3);
}

// sin, cos and tanh tables are read through a register, so yosys maps each to block RAM: as
// many SB_RAM40_4K as the compiler's report predicts, and the design still places on the UP5K.
TEST(Synth, FunctionTablesBecomeBlockRam) {
  nlohmann::json report;
  auto j =
      synth(examplePath("functions.law"), "functions", "--target ice40up5k", "--seeds 1", &report);
  int predicted = 0;
  for (const auto& f : report["functions"])
    predicted += f["ebr_blocks"].get<int>();
  EXPECT_EQ(report["functions"].size(), 3u);
  EXPECT_GT(predicted, 0);
  // And the delay lines: at least one block each, at most one per 16 bits of width (yosys may
  // narrow a line whose top bits only repeat its sign).
  int tables = predicted;
  predicted += report["ops"]["block_ram_delay_blocks"].get<int>();
  EXPECT_LE(j["brams"].get<int>(), predicted);
  EXPECT_GE(j["brams"].get<int>(), tables + report["ops"]["block_ram_delay_lines"].get<int>());
  EXPECT_EQ(j["cells"]["SB_RAM40_4K"].get<int>(), j["brams"].get<int>());
  EXPECT_LE(predicted, 30); // the UP5K's EBRs
  EXPECT_EQ(j["dsps"], j["predicted_dsps"]);
  EXPECT_GT(j["fmax_mhz"].get<double>(), 12.0);
  EXPECT_TRUE(j["baseline"].contains("skipped")); // the naive baseline is polynomial-only
  auto x = synth(examplePath("functions.law"), "functions-xc7", "--target xc7", "");
  EXPECT_GT(x["brams"].get<int>(), 0); // RAMB18E1 / RAMB36E1
  EXPECT_EQ(x["dsps"], x["predicted_dsps"]);
}

// A CORDIC is adders only: a law of sin(th) and cos(th) with constant coefficients places with
// no SB_MAC16 and no SB_RAM40_4K, where its tables take block RAM and an interpolation DSP each.
TEST(Synth, CordicNeedsNoDspAndNoBlockRam) {
  std::string law = (scratchDir("synth-cordic-law") / "trig.law").string();
  std::ofstream(law) << "input th in [-3.2, 3.2]\noutput u in [-2, 2]\n"
                        "u = 0.75 * sin(th) - 0.5 * cos(th)\n";
  nlohmann::json report;
  auto c = synth(law, "cordic", "--target ice40up5k --functions cordic --max-error 0.001",
                 "--seeds 1", &report);
  ASSERT_EQ(report["functions"].size(), 2u);
  for (const auto& f : report["functions"])
    EXPECT_EQ(f["implementation"], "cordic");
  // Block RAM only for the delay lines the report names (delay_lines.cpp), none for sin or cos.
  int lines = report["ops"]["block_ram_delay_lines"].get<int>();
  EXPECT_EQ(c["dsps"].get<int>(), 0);
  EXPECT_GE(c["brams"].get<int>(), lines);
  EXPECT_LE(c["brams"].get<int>(), report["ops"]["block_ram_delay_blocks"].get<int>());
  EXPECT_FALSE(c["cells"].contains("SB_MAC16"));
  EXPECT_EQ(c["cells"].value("SB_RAM40_4K", 0), c["brams"].get<int>());
  EXPECT_GT(c["fmax_mhz"].get<double>(), 12.0);
  // As tables: one interpolation multiply each. These are small (quarter-wave, 64 entries),
  // so yosys makes them logic, as the report predicts; at the default (tighter) target they are
  // larger and take EBRs, again as predicted.
  nlohmann::json tr, dr;
  auto t = synth(law, "cordic-table", "--target ice40up5k --functions table --max-error 0.001",
                 "--seeds 1", &tr);
  auto d =
      synth(law, "cordic-table-tight", "--target ice40up5k --functions table", "--seeds 1", &dr);
  auto predicted = [](const nlohmann::json& r) { // the tables' blocks
    int blocks = 0;
    for (const auto& f : r["functions"])
      blocks += f["ebr_blocks"].get<int>();
    return blocks;
  };
  EXPECT_EQ(t["dsps"].get<int>(), 2);
  auto delayLines = [](const nlohmann::json& r) {
    return std::pair{r["ops"]["block_ram_delay_lines"].get<int>(),
                     r["ops"]["block_ram_delay_blocks"].get<int>()};
  };
  EXPECT_GE(t["brams"].get<int>(), predicted(tr) + delayLines(tr).first);
  EXPECT_LE(t["brams"].get<int>(), predicted(tr) + delayLines(tr).second);
  EXPECT_EQ(predicted(tr), 0);
  EXPECT_GE(d["brams"].get<int>(), predicted(dr) + delayLines(dr).first);
  EXPECT_LE(d["brams"].get<int>(), predicted(dr) + delayLines(dr).second);
  EXPECT_GT(predicted(dr), 0);
  // The trade: logic for memory and multipliers.
  EXPECT_GT(c["luts"].get<int>(), t["luts"].get<int>());
}

// synth --board: the SPI controller on both UP5K boards, clocked by SB_HFOSC (at 24 MHz here,
// which every example closes; 48 MHz is measured in docs/spi.md), with the files a board
// designer flashes written into DIR.
TEST(Synth, TheStudentOnBothBoards) {
  for (const char* board : {"upduino3", "icebreaker"}) {
    SCOPED_TRACE(board);
    fs::path dir = scratchDir(std::string("synth-board-") + board) / "d";
    RunResult c = run(binary() + " compile " + examplePath("pendulum_student.law") + " --out " +
                      dir.string() + " --target ice40up5k");
    ASSERT_EQ(c.status, 0) << c.out;
    RunResult s =
        run(binary() + " synth " + dir.string() + " --board " + board + " --clock 24 --seeds 1");
    ASSERT_EQ(s.status, 0) << s.out;
    for (const std::string& file : std::vector<std::string>{
             "shiftlaw_spi.v", "pendulum_student_spi.v",
             "pendulum_student_" + std::string(board) + ".v", std::string(board) + ".pcf"})
      EXPECT_TRUE(fs::exists(dir / file)) << file;
    // The board's own record; the plain synth.json is not written over (issue 32).
    EXPECT_FALSE(fs::exists(dir / "synth.json"));
    auto j = nlohmann::json::parse(readFile(dir / ("synth_" + std::string(board) + ".json")));
    EXPECT_EQ(j["board"], board);
    EXPECT_EQ(j["clock"]["source"], "SB_HFOSC");
    EXPECT_EQ(j["clock"]["mhz"], 24);
    EXPECT_TRUE(j["clock"]["met"].get<bool>());
    EXPECT_GE(j["fmax_mhz"].get<double>(), 24.0);
    EXPECT_EQ(j["spi"]["max_sclk_mhz"], 3.0); // f_clk / 8
    EXPECT_EQ(j["spi"]["frame_bytes"], 10);
    EXPECT_EQ(j["utilization"]["ICESTORM_HFOSC"]["used"], 1);
    EXPECT_EQ(j["utilization"]["SB_IO"]["used"], 5); // sclk, cs_n, mosi, miso, rdy
    // Every predicted MAC is there behind the wrapper too (issue 32: yosys built 6 of 7 while
    // the low partial product's register was taken twice, sim/rtl/netlist.h found why).
    EXPECT_EQ(j["dsps"], j["predicted_dsps"]);
    EXPECT_GT(j["critical_path"]["delay_ns"].get<double>(), 0.0);
    // The bitstream a board designer flashes, its digest as sha256sum gives it, and read back:
    // iceunpack's .asc packs to the same bytes.
    std::string bin = "pendulum_student_" + std::string(board) + ".bin";
    ASSERT_TRUE(fs::exists(dir / bin));
    EXPECT_EQ(j["bitstream"]["file"], bin);
    EXPECT_EQ(j["bitstream"]["bytes"].get<uintmax_t>(), fs::file_size(dir / bin));
    RunResult digest = run("sha256sum " + (dir / bin).string());
    EXPECT_EQ(digest.out.substr(0, 64), j["bitstream"]["sha256"].get<std::string>());
    fs::path back = dir.parent_path() / "back.asc", again = dir.parent_path() / "again.bin";
    ASSERT_EQ(run("iceunpack " + (dir / bin).string() + " " + back.string()).status, 0);
    ASSERT_EQ(run("icepack " + back.string() + " " + again.string()).status, 0);
    EXPECT_EQ(readFile(again), readFile(dir / bin));
    std::string asc = readFile(back);
    EXPECT_NE(asc.find(".device 5k"), std::string::npos); // iceunpack reads it as a UP5K's
  }
}

// A board takes what fits its UP5K, and --clock means nothing without a board.
TEST(Synth, BoardsSayWhatTheyCannotPlace) {
  fs::path dir = scratchDir("synth-board-errors");
  std::ofstream(dir / "big.law")
      << "input x in [-1, 1] fix(24, 22)\ninput y in [-1, 1] fix(24, 22)\n"
         "output u in [-4, 4]\nu = x*y + x*x*y + y*y*x + x*x*x*y\n";
  RunResult c = run(binary() + " compile " + (dir / "big.law").string() + " --out " +
                    (dir / "d").string() + " --max-error 1e-6");
  ASSERT_EQ(c.status, 0) << c.out;
  RunResult clock = run(binary() + " synth " + (dir / "d").string() + " --clock 24");
  EXPECT_EQ(clock.status, 2) << clock.out;
  EXPECT_NE(clock.out.find("--clock requires --board"), std::string::npos) << clock.out;
  // A design compiled for another target is not the board's (issue 32: it was synthesised
  // as if it were).
  RunResult generic =
      run(binary() + " synth " + (dir / "d").string() + " --board upduino3 --seeds 1");
  EXPECT_EQ(generic.status, 2) << generic.out;
  EXPECT_NE(generic.out.find("was compiled for generic, and the UPduino v3.0 carries an "
                             "ice40up5k: compile it with --target ice40up5k"),
            std::string::npos)
      << generic.out;
  // One too large for the part: every resource it overflows, at once and before nextpnr.
  RunResult up5k = run(binary() + " compile " + (dir / "big.law").string() + " --out " +
                       (dir / "u").string() + " --max-error 1e-6 --target ice40up5k");
  ASSERT_EQ(up5k.status, 0) << up5k.out;
  RunResult big = run(binary() + " synth " + (dir / "u").string() + " --board upduino3 --seeds 1");
  EXPECT_EQ(big.status, 2) << big.out;
  EXPECT_NE(big.out.find("does not fit the UPduino v3.0's ice40up5k: it needs 11 DSPs (8 on the "
                         "part). Try compiling it with --target ice40up5k and --dsp N"),
            std::string::npos)
      << big.out;
  for (const char* file : {"synth_upduino3.json", "upduino3.pcf", "shiftlaw_spi.v"})
    EXPECT_FALSE(fs::exists(dir / "u" / file)) << file << ": nothing written for a refused design";
}

} // namespace
