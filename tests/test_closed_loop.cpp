// eval and cosim end to end: float laws reproduce Gymnasium returns derived from
// reference/environments.md; fixed and RTL agree bit for bit in closed loop; the DelFly PD
// recovers every seeded task-B start.
#include "support/run.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

using namespace shiftlaw::testing;
namespace fs = std::filesystem;

namespace {

nlohmann::json evalJson(const std::string& args, const fs::path& json) {
  RunResult r = run(binary() + " eval " + args + " --json " + json.string());
  EXPECT_EQ(r.status, 0) << r.out;
  return nlohmann::json::parse(readFile(json));
}

fs::path writeLaw(const fs::path& dir, const std::string& name, const std::string& text) {
  fs::path p = dir / name;
  std::ofstream(p) << text;
  return p;
}

const char* kPendulumPorts =
    "input c in [-1, 1]\ninput s in [-1, 1]\ninput w in [-8, 8]\noutput u in [-2, 2]\n";

TEST(Eval, FloatLawsReproduceGymnasiumReturns) {
  fs::path dir = scratchDir("eval-float");
  fs::path zero = writeLaw(dir, "zero.law", std::string(kPendulumPorts) + "u = 0\n");
  fs::path two = writeLaw(dir, "two.law", std::string(kPendulumPorts) + "u = 2\n");
  auto z = evalJson("--env pendulum --mode float --law " + zero.string() + " --seeds 0..999",
                    dir / "z.json");
  EXPECT_NEAR(z["episodes"][0]["return"].get<double>(), -978.8000472468749, 1e-9);
  EXPECT_NEAR(z["mean"].get<double>(), -1210.1, 0.05);
  EXPECT_EQ(z["count"], 1000);
  auto t = evalJson("--env pendulum --mode float --law " + two.string() + " --seeds 0..999",
                    dir / "t.json");
  EXPECT_NEAR(t["mean"].get<double>(), -1442.3, 0.05);
  // Zero and +2 are exactly representable: the fixed-point law gives the very same returns.
  auto zf = evalJson("--env pendulum --mode fixed --law " + zero.string() + " --seeds 0..999",
                     dir / "zf.json");
  EXPECT_EQ(zf["mean"], z["mean"]);
  for (const char* key : {"mean", "std", "median", "min", "max", "episodes"})
    EXPECT_TRUE(z.contains(key)) << key;
}

TEST(Eval, EnergyPumpingLawSolvesMountainCar) {
  // A smooth version of "push along the velocity": saturates at +-1 for |v| > 0.001.
  fs::path dir = scratchDir("eval-mc");
  fs::path law = writeLaw(
      dir, "pump.law",
      "input x in [-1.2, 0.6]\ninput v in [-0.07, 0.07]\noutput a in [-1, 1]\na = 1000*v\n");
  auto r = evalJson("--env mountaincar --mode fixed --law " + law.string() + " --seeds 0..99",
                    dir / "r.json");
  EXPECT_EQ(r["success_rate"], 1.0);
  EXPECT_GT(r["mean"].get<double>(), 80);
}

TEST(Eval, LinearLawBalancesCartPole) {
  // A hand-derived stabilising state feedback: push right when the pole leans or falls right.
  fs::path dir = scratchDir("eval-cp");
  fs::path law = writeLaw(
      dir, "lqr.law",
      "input x in [-4.8, 4.8]\ninput xd in [-10, 10]\ninput th in [-0.5, 0.5]\n"
      "input thd in [-10, 10]\noutput a in [-100, 100]\na = 0.1*x + 0.5*xd + 10*th + 2*thd\n");
  auto r = evalJson("--env cartpole --mode fixed --law " + law.string() + " --seeds 0..99",
                    dir / "r.json");
  EXPECT_EQ(r["min"], 500.0);
}

TEST(Eval, DelFlyPdRecoversEveryTaskBStart) {
  fs::path dir = scratchDir("eval-delfly");
  std::string law = examplePath("delfly_pd.law");
  auto r = evalJson("--env delfly --task B --mode fixed --law " + law + " --seeds 0..999",
                    dir / "b.json");
  EXPECT_EQ(r["success_rate"], 1.0);
  EXPECT_LT(r["settling_time_median"].get<double>(), 1.0);
  EXPECT_LT(r["rms_altitude_error_mean"].get<double>(), 0.1);
  for (const auto& e : r["episodes"])
    ASSERT_FALSE(e["terminated"].get<bool>()) << e["seed"];
  auto a = evalJson("--env delfly --task A --mode float --law " + law + " --seeds 0..99",
                    dir / "a.json");
  EXPECT_EQ(a["success_rate"], 1.0);
}

TEST(Eval, NativeEngineMatchesTheTapeExactly) {
  fs::path dir = scratchDir("eval-native");
  std::string law = examplePath("thesis_raw.law");
  auto tape = evalJson("--env pendulum --mode fixed --engine tape --law " + law + " --seeds 0..199",
                       dir / "t.json");
  auto native =
      evalJson("--env pendulum --mode fixed --engine native --law " + law + " --seeds 0..199",
               dir / "n.json");
  EXPECT_EQ(tape["episodes"], native["episodes"]);
}

TEST(Eval, ShapeMismatchIsAUsageError) {
  RunResult r = run(binary() + " eval --env cartpole --mode float --law " +
                    examplePath("thesis_raw.law") + " --seeds 0..1");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("cartpole observes 4 values"), std::string::npos) << r.out;
  EXPECT_EQ(run(binary() + " eval --env moon --law x --seeds 0..1").status, 2);
  EXPECT_EQ(run(binary() + " eval --env pendulum --law " + examplePath("thesis_raw.law") +
                " --seeds 5..1")
                .status,
            2);
}

TEST(Cosim, ThesisLawOverRawObservationsMatchesBitForBit) {
  fs::path dir = scratchDir("cosim");
  ASSERT_EQ(
      run(binary() + " compile " + examplePath("thesis_raw.law") + " --out " + (dir / "d").string())
          .status,
      0);
  fs::path json = dir / "c.json", csv = dir / "c.csv", png = dir / "c.png", vcd = dir / "c.vcd";
  RunResult r = run(binary() + " cosim " + (dir / "d").string() +
                    " --env pendulum --seeds 0..999 --json " + json.string() + " --csv " +
                    csv.string() + " --plot " + png.string() + " --vcd " + vcd.string());
  ASSERT_EQ(r.status, 0) << r.out;
  auto j = nlohmann::json::parse(readFile(json));
  EXPECT_EQ(j["count"], 1000);
  EXPECT_TRUE(j["rtl_equals_fixed"].get<bool>());
  EXPECT_EQ(j["mean"], j["fixed_mean"]);
  EXPECT_NEAR(j["mean"].get<double>(), j["float_mean"].get<double>(), 1.0);
  EXPECT_GT(fs::file_size(png), 1000u);
  EXPECT_NE(readFile(vcd).find("$enddefinitions"), std::string::npos);
  EXPECT_NE(readFile(csv).find("rtl,0,"), std::string::npos);
  std::string text = readFile(csv);
  EXPECT_EQ(text.substr(0, text.find('\n')), "mode,step,cos_th,sin_th,thdot,torque,reward");
  // The plot's helpers (script, log, temporary PNG) are gone.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 5);
}

/// Compiles a DelFly law with `flags` and runs it in closed-loop cosim on seeds 0..49.
nlohmann::json delflyCosim(const std::string& law, const std::string& name,
                           const std::string& flags = "") {
  fs::path dir = scratchDir("cosim-" + name);
  RunResult c = run(binary() + " compile " + examplePath(law) + " --out " + (dir / "d").string() +
                    " " + flags);
  EXPECT_EQ(c.status, 0) << c.out;
  RunResult r = run(binary() + " cosim " + (dir / "d").string() +
                    " --env delfly --seeds 0..49 --json " + (dir / "c.json").string());
  EXPECT_EQ(r.status, 0) << r.out;
  return nlohmann::json::parse(readFile(dir / "c.json"));
}

// A law over the raw pitch error with sin and cos: its tables, then its CORDIC, run in the
// loop, RTL equal to the bit-exact model on every step.
TEST(Cosim, DelFlyLawWithSinAndCosInTheLoop) {
  for (const char* functions : {"table", "cordic"}) {
    SCOPED_TRACE(functions);
    auto j = delflyCosim("delfly_trig.law", std::string("delfly-trig-") + functions,
                         std::string("--functions ") + functions);
    EXPECT_TRUE(j["rtl_equals_fixed"].get<bool>());
    EXPECT_EQ(j["mean"], j["fixed_mean"]);
    EXPECT_EQ(j["success_rate"], 1.0);
    EXPECT_NEAR(j["mean"].get<double>(), j["float_mean"].get<double>(), 1e-3);
  }
}

TEST(Cosim, DelFlyPdInTheLoop) {
  auto j = delflyCosim("delfly_pd.law", "delfly");
  EXPECT_EQ(j["success_rate"], 1.0);
  EXPECT_EQ(j["mean"], j["fixed_mean"]);
}

// The SPI controller in the loop: every control step one transaction by the harness's master,
// the command read back from MISO; the returns equal the fixed-point model's on every seed.
TEST(Cosim, OverSpiTheStudentEqualsTheFixedPointOnPendulumSeeds0To999) {
  fs::path dir = scratchDir("cosim-spi");
  RunResult c = run(binary() + " compile " + examplePath("pendulum_student.law") + " --out " +
                    (dir / "d").string() + " --target ice40up5k");
  ASSERT_EQ(c.status, 0) << c.out;
  RunResult r =
      run(binary() + " cosim " + (dir / "d").string() +
          " --env pendulum --seeds 0..999 --interface spi --json " + (dir / "c.json").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("from the first sclk edge to the command read back"), std::string::npos)
      << r.out;
  auto j = nlohmann::json::parse(readFile(dir / "c.json"));
  EXPECT_EQ(j["count"], 1000);
  EXPECT_EQ(j["interface"], "spi");
  EXPECT_TRUE(j["rtl_equals_fixed"].get<bool>());
  EXPECT_EQ(j["mean"], j["fixed_mean"]);
  // Three 16-bit inputs, one gap byte, the status and a 16-bit output: 10 bytes, 80 sclk
  // periods of 8 core cycles; first to last sampling edge is 79 periods.
  EXPECT_EQ(j["spi"]["frame_bytes"], 10);
  EXPECT_EQ(j["latency_cycles"], 79 * 8);
  EXPECT_NEAR(j["latency_us"].get<double>(), 79 * 8 / 48.0, 1e-9);
  EXPECT_LT(j["latency_fraction_of_control_period"].get<double>(), 0.001);
}

} // namespace
