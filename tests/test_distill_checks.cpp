// What distill refuses or flags (docs/distill.md, "Checks"): a repeated CSV column, a target
// that is also an input, columns that are not --env's, and data with nothing held out, both
// through the library (trainer/sindy) and the command line (exit 2, the message names it).
#include "sim/rollout_csv.h"
#include "support/diagnostics.h"
#include "support/run.h"
#include "trainer/sindy/distill.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace {

namespace fs = std::filesystem;
using namespace shiftlaw;
using shiftlaw::testing::binary;
using shiftlaw::testing::run;
using shiftlaw::testing::RunResult;
using shiftlaw::testing::scratchDir;

const char* kPendulumHeader =
    "episode,step,cos_th,sin_th,thdot,norm_cos_th,norm_sin_th,norm_thdot,torque";

/// A rollout-shaped pendulum CSV (the layout of sim/rollout_csv.h) of `episodes` x 30 rows.
std::string pendulumCsv(int episodes) {
  std::string out = std::string(kPendulumHeader) + "\n";
  for (int e = 0; e < episodes; ++e)
    for (int k = 0; k < 30; ++k) {
      double th = 2.5 * std::sin(0.3 * k + e), w = 3 * std::cos(0.13 * k * (e + 1));
      double c = std::cos(th), s = std::sin(th), u = std::clamp(-10 * s - 2 * w, -2.0, 2.0);
      out += fmt::format("{},{},{},{},{},{},{},{},{}\n", e, k, c, s, w, c / 2, s / 2, w / 3, u);
    }
  return out;
}

sindy::Dataset dataset(int episodes) {
  return sindy::parseCsv(SourceFile("data.csv", pendulumCsv(episodes)));
}

sindy::DistillOptions options(const sindy::Dataset& data) {
  sindy::DistillOptions o;
  o.data = "data.csv";
  o.dataset = &data;
  o.inputs = {"cos_th", "sin_th", "thdot"};
  o.targets = {"torque"};
  return o;
}

/// The message of the UserError `f` throws ("" when it throws none).
template <typename F> std::string userErrorOf(F&& f) {
  try {
    f();
  } catch (const UserError& e) {
    return e.what();
  }
  return "";
}

/// `shiftlaw distill --data DIR/data.csv ARGS`.
RunResult distill(const fs::path& dir, const std::string& args) {
  return run(binary() + " distill --data " + (dir / "data.csv").string() + " " + args);
}

// A repeated header name would make --inputs pick one of two columns silently.
// The rollout CSV's writer (shiftlaw rollout) and its reader (the distiller's data set, and
// DAgger's rows in the data's columns) agree on every column.
TEST(RolloutCsv, WriterAndReaderAgree) {
  for (sim::EnvId env : {sim::EnvId::Pendulum, sim::EnvId::DelFly}) {
    sim::RolloutCsv layout(env);
    size_t nObs = sim::observationNames(env).size(), nAct = sim::actionNames(env).size();
    std::vector<sim::RolloutStep> steps;
    for (int k = 0; k < 3; ++k) {
      sim::RolloutStep s;
      s.episode = 100000 + k / 2;
      s.step = k;
      for (size_t i = 0; i < nObs; ++i) {
        s.observation.push_back(0.1f * static_cast<float>(i + 1) - 0.37f * static_cast<float>(k));
        s.normalized.push_back(s.observation.back() / 3);
      }
      for (size_t i = 0; i < nAct; ++i)
        s.action.push_back(-1.0 / 3 + 0.25 * static_cast<double>(i + k));
      steps.push_back(s);
    }
    std::string text = layout.header();
    for (const auto& s : steps)
      text += layout.line(s);
    sindy::Dataset data = sindy::parseCsv(SourceFile("roll.csv", text));
    ASSERT_EQ(data.columns, layout.columns());
    ASSERT_EQ(data.values.rows(), 3);
    for (size_t k = 0; k < steps.size(); ++k) {
      std::vector<double> row = layout.values(data.columns, steps[k]);
      for (size_t c = 0; c < row.size(); ++c) // floats print as the shortest text that reads back
        EXPECT_EQ(static_cast<float>(data.values(static_cast<long>(k), static_cast<long>(c))),
                  static_cast<float>(row[c]))
            << data.columns[c];
    }
    // A data set with some of the columns, reordered, and one of its own: 0 there.
    std::vector<std::string> some = {"custom", layout.columns().back(), "episode"};
    std::vector<double> row = layout.values(some, steps[2]);
    EXPECT_EQ(row, (std::vector<double>{0, steps[2].action.back(), 100001}));
  }
  EXPECT_EQ(sim::RolloutCsv(sim::EnvId::Pendulum).header(), std::string(kPendulumHeader) + "\n");
}

// Library callers get the command line's defaults: they live in FitOptions, not in the CLI.
TEST(DistillDefaults, FollowTheOptimizer) {
  sindy::FitOptions o;
  EXPECT_EQ(o.alphaValue(), 0.05);
  EXPECT_EQ(o.tolValue(), 1e-5);
  o.optimizer = "lasso";
  EXPECT_EQ(o.alphaValue(), 1.0);
  EXPECT_EQ(o.tolValue(), 1e-4);
  o.alpha = 0.3;
  EXPECT_EQ(o.alphaValue(), 0.3);
}

TEST(DistillChecks, RepeatedColumnIsAnErrorAtItsSecondOccurrence) {
  fs::path dir = scratchDir("checks-duplicate");
  std::ofstream(dir / "data.csv") << "episode,x,u,x\n0,1,2,3\n1,4,5,6\n";
  RunResult r = distill(dir, "--inputs x --targets u");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("data.csv:1:13: error: duplicate column 'x' (first at 1:9)"),
            std::string::npos)
      << r.out;
}

TEST(DistillChecks, TargetThatIsAlsoAnInputIsAnError) {
  sindy::Dataset data = dataset(5);
  sindy::DistillOptions o = options(data);
  o.inputs = {"cos_th", "torque"};
  EXPECT_NE(userErrorOf([&] { sindy::distill(o); }).find("'torque' is both an input and a target"),
            std::string::npos);
  fs::path dir = scratchDir("checks-target-input");
  std::ofstream(dir / "data.csv") << pendulumCsv(5);
  RunResult r = distill(dir, "--inputs sin_th,thdot --targets thdot");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("'thdot' is both an input and a target"), std::string::npos) << r.out;
  RunResult twice = distill(dir, "--inputs sin_th,thdot,sin_th --targets torque");
  EXPECT_EQ(twice.status, 2) << twice.out;
  EXPECT_NE(twice.out.find("--inputs names 'sin_th' twice"), std::string::npos) << twice.out;
}

// --env sets the law's ranges and the closed loop, so its names must be the data's.
TEST(DistillChecks, EnvMustOwnTheInputsAndTargets) {
  sindy::Dataset data = dataset(5);
  sindy::DistillOptions o = options(data);
  o.env = sim::EnvId::CartPole;
  EXPECT_NE(
      userErrorOf([&] { sindy::distill(o); }).find("input 'cos_th' is not a cartpole observation"),
      std::string::npos);
  o.env = sim::EnvId::Pendulum;
  o.inputs = {"norm_cos_th", "sin_th", "norm_thdot"}; // raw or normalised observations
  EXPECT_EQ(userErrorOf([&] { sindy::distill(o); }), "");

  fs::path dir = scratchDir("checks-env");
  std::ofstream(dir / "data.csv") << pendulumCsv(5);
  RunResult wrongEnv = distill(dir, "--inputs cos_th,sin_th,thdot --targets torque --env cartpole");
  EXPECT_EQ(wrongEnv.status, 2) << wrongEnv.out;
  EXPECT_NE(wrongEnv.out.find("input 'cos_th' is not a cartpole observation"), std::string::npos)
      << wrongEnv.out;
  RunResult notAction = distill(dir, "--inputs cos_th,sin_th --targets thdot --env pendulum");
  EXPECT_EQ(notAction.status, 2) << notAction.out;
  EXPECT_NE(notAction.out.find("target 'thdot' is not a pendulum action"), std::string::npos)
      << notAction.out;
  RunResult step = distill(dir, "--inputs step,thdot --targets torque --env pendulum");
  EXPECT_EQ(step.status, 2) << step.out;
  EXPECT_NE(step.out.find("input 'step' is not a pendulum observation"), std::string::npos)
      << step.out;
  // A search says so once, before its grid, instead of failing every candidate.
  RunResult search = distill(dir, "--inputs cos_th,sin_th,thdot --targets torque --env cartpole "
                                  "--quant sbq --grid students --eval-seeds 0..1");
  EXPECT_EQ(search.status, 2) << search.out;
  EXPECT_NE(search.out.find("input 'cos_th' is not a cartpole observation"), std::string::npos)
      << search.out;
  EXPECT_EQ(search.out.find("candidate"), std::string::npos) << search.out;
}

// One episode: nothing is held out, so there is no held-out MSE (not a perfect 0).
TEST(DistillChecks, OneEpisodeReportsNoHeldOutMse) {
  sindy::Dataset one = dataset(1);
  sindy::DistillResult r = sindy::distill(options(one));
  EXPECT_EQ(r.noHeldOut, "the data has 1 episode");
  EXPECT_NE(r.lawText.find("no held-out episodes (the data has 1 episode)"), std::string::npos)
      << r.lawText;
  sindy::Dataset ten = dataset(10);
  EXPECT_EQ(sindy::distill(options(ten)).noHeldOut, ""); // 2 of 10 held out

  fs::path dir = scratchDir("checks-one-episode");
  std::ofstream(dir / "data.csv") << pendulumCsv(1);
  RunResult cli =
      distill(dir, "--inputs cos_th,sin_th,thdot --targets torque --quant sbq --out " +
                       (dir / "s.law").string() + " --json " + (dir / "s.json").string());
  ASSERT_EQ(cli.status, 0) << cli.out;
  EXPECT_NE(cli.out.find("distill: warning: no held-out episodes (the data has 1 episode)"),
            std::string::npos)
      << cli.out;
  EXPECT_EQ(cli.out.find("held-out MSE 0"), std::string::npos) << cli.out;
  auto j = nlohmann::json::parse(shiftlaw::testing::readFile(dir / "s.json"));
  EXPECT_TRUE(j["test_mse"].is_null()) << j["test_mse"];
  EXPECT_TRUE(j["quantized_test_mse"].is_null()) << j["quantized_test_mse"];
  EXPECT_EQ(j["samples"]["test"], 0);
  // The quantised law's own figures, then the float fit's (issue 32: the header set the fit's MSE
  // beside the quantised law's held-out one).
  std::string header = shiftlaw::testing::readFile(dir / "s.law");
  EXPECT_NE(header.find("the law as written: fit MSE "), std::string::npos) << header;
  EXPECT_NE(header.find("no held-out episodes (the data has 1 episode); the unquantised fit: fit "
                        "MSE "),
            std::string::npos)
      << header;
}

} // namespace
