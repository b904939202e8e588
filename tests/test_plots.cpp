// Plots' labels: every plot the project writes, generated through sim/plot.h (cosim --plot,
// train's curves.png) or taken from scripts/quant-sweep.sh, is read back as gnuplot would see
// it: names print literally (noenhanced), every plot has an x and a y label, labels of plant
// quantities carry their unit (the units of reference/environments.md and delfly.md), the
// key sits outside the data, and the y column drawn is the one the label names. Then gnuplot
// draws a tiny figure, and a broken one fails naming the PNG and leaving nothing behind.
#include "support/diagnostics.h"
#include "sim/plot.h"
#include "support/run.h"

#include <gtest/gtest.h>

#include <regex>
#include <set>

using namespace shiftlaw;
using namespace shiftlaw::testing;
namespace fs = std::filesystem;

namespace {

/// What gnuplot's state is at one `plot` command.
struct PlotCall {
  std::string xlabel, ylabel, key, command;
  bool noenhanced = false;
  double rightMargin = -1; ///< of `set multiplot ... margins l,r,b,t`, a screen fraction
};

/// The first gnuplot single-quoted string of `s` ('' is a quote inside).
std::string firstQuoted(const std::string& s) {
  size_t i = s.find('\'');
  std::string out;
  while (i != std::string::npos && ++i < s.size()) {
    if (s[i] == '\'') {
      if (i + 1 < s.size() && s[i + 1] == '\'') {
        out += '\'';
        ++i;
        continue;
      }
      return out;
    }
    out += s[i];
  }
  return out;
}

/// Walks the script line by line (inline data blocks skipped, continuations joined).
std::vector<PlotCall> plotCalls(const std::string& script) {
  std::istringstream in(script);
  std::vector<PlotCall> calls;
  PlotCall state;
  std::string line;
  bool inData = false;
  while (std::getline(in, line)) {
    if (inData) {
      inData = line != "EOD";
      continue;
    }
    if (line.find("<< EOD") != std::string::npos) {
      inData = true;
      continue;
    }
    while (!line.empty() && line.back() == '\\') {
      std::string next;
      std::getline(in, next);
      line = line.substr(0, line.size() - 1) + next;
    }
    if (line.find("noenhanced") != std::string::npos) state.noenhanced = true;
    if (line.starts_with("set xlabel")) state.xlabel = firstQuoted(line);
    if (line == "unset xlabel") state.xlabel.clear();
    if (line.starts_with("set ylabel")) state.ylabel = firstQuoted(line);
    if (line.starts_with("set key")) state.key = line;
    if (size_t m = line.find(" margins "); line.starts_with("set multiplot") && m != line.npos)
      state.rightMargin = std::stod(line.substr(line.find(',', m) + 1));
    if (line == "unset key") state.key = "off";
    if (line.starts_with("plot ")) {
      state.command = line;
      calls.push_back(state);
    }
  }
  return calls;
}

/// The y column of every `using X:(... $N)` curve of a plot command.
std::vector<int> yColumns(const std::string& command) {
  std::vector<int> cols;
  std::regex using_R(R"(using \(.*?\):\(\$(\d+)\))");
  for (std::sregex_iterator i(command.begin(), command.end(), using_R), end; i != end; ++i)
    cols.push_back(std::stoi((*i)[1]));
  return cols;
}

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream s(line);
  for (std::string f; std::getline(s, f, ',');)
    out.push_back(f);
  return out;
}

const std::regex kUnit(R"(.+ \[[^\]]+\]$)");

/// Whether a key sits outside the data area: gnuplot's `outside` (which reserves its room)
/// when the margins are automatic, else placed at a screen x right of the fixed right margin.
bool keyOutside(const PlotCall& c) {
  if (c.rightMargin < 0) return c.key.find("outside") != std::string::npos;
  size_t at = c.key.find("at screen ");
  return at != std::string::npos && std::stod(c.key.substr(at + 10)) > c.rightMargin;
}

/// The common rules: noenhanced before every plot, y labels everywhere, the x label on the
/// bottom panel, a key outside the data area (and only there).
void expectPaperRules(const std::vector<PlotCall>& calls) {
  ASSERT_FALSE(calls.empty());
  bool keyShown = false;
  for (const auto& c : calls) {
    EXPECT_TRUE(c.noenhanced) << c.command;
    EXPECT_FALSE(c.ylabel.empty()) << c.command;
    EXPECT_TRUE(c.key == "off" || keyOutside(c)) << c.key;
    keyShown |= c.key != "off";
  }
  EXPECT_TRUE(keyShown);
  EXPECT_FALSE(calls.back().xlabel.empty());
}

/// A trajectory of `steps` rows of an env's shape, values 0.1 * step.
sim::TrajectoryLog fakeLog(sim::EnvId env, int steps) {
  sim::TrajectoryLog log;
  log.obsSize = static_cast<int>(sim::observationNames(env).size());
  log.actSize = static_cast<int>(sim::actionNames(env).size());
  for (int t = 0; t < steps; ++t) {
    log.obs.insert(log.obs.end(), static_cast<size_t>(log.obsSize), 0.1f * static_cast<float>(t));
    log.act.insert(log.act.end(), static_cast<size_t>(log.actSize), 0.1 * t);
    log.reward.push_back(-1);
  }
  return log;
}

// Units as the references state them (environments.md, delfly.md), "-" for none.
const std::map<std::string, std::string> kReferenceUnits = {
    {"thdot", "rad/s"}, {"torque", "N m"},      {"x", "m"},         {"x_dot", "m/s"},
    {"theta", "rad"},   {"theta_dot", "rad/s"}, {"e_theta", "rad"}, {"q", "rad/s"},
    {"u", "m/s"},       {"w", "m/s"},           {"e_z", "m"},       {"gamma_cmd", "rad"},
    {"delta_f", "Hz"},  {"cos_th", "-"},        {"sin_th", "-"}};

TEST(PlotLabels, CosimPanelsCarryUnitsAndDrawTheNamedColumn) {
  for (sim::EnvId env :
       {sim::EnvId::Pendulum, sim::EnvId::MountainCar, sim::EnvId::CartPole, sim::EnvId::DelFly}) {
    SCOPED_TRACE(sim::envName(env));
    std::vector<std::string> names = sim::observationNames(env);
    for (const auto& a : sim::actionNames(env))
      names.push_back(a);
    sim::TrajectoryLog log = fakeLog(env, 3);
    std::string csv = sim::trajectoryCsv(env, {{"rtl", &log}, {"float", &log}});
    std::vector<std::string> header = splitCsvLine(csv.substr(0, csv.find('\n')));
    double dt = env == sim::EnvId::MountainCar ? 0 : 0.02;
    std::string script = sim::gnuplotScript(sim::trajectoryFigure(env, {}, csv, dt, 7), "x.png");
    std::vector<PlotCall> calls = plotCalls(script);
    expectPaperRules(calls);
    ASSERT_EQ(calls.size(), names.size());
    EXPECT_TRUE(std::regex_match(calls.back().xlabel, kUnit)) << calls.back().xlabel;
    for (size_t c = 0; c < calls.size(); ++c) {
      EXPECT_TRUE(std::regex_match(calls[c].ylabel, kUnit)) << calls[c].ylabel;
      EXPECT_EQ(calls[c].ylabel.substr(0, names[c].size() + 1), names[c] + " ");
      if (auto u = kReferenceUnits.find(names[c]); u != kReferenceUnits.end())
        EXPECT_EQ(calls[c].ylabel, names[c] + " [" + u->second + "]");
      std::vector<int> cols = yColumns(calls[c].command);
      ASSERT_EQ(cols.size(), 2u) << calls[c].command; // RTL and the float law
      for (int col : cols) {
        ASSERT_LE(static_cast<size_t>(col), header.size());
        EXPECT_EQ(header[static_cast<size_t>(col) - 1], names[c]);
      }
    }
  }
}

TEST(PlotLabels, CosimCsvHeaderNamesTheQuantities) {
  sim::TrajectoryLog log = fakeLog(sim::EnvId::DelFly, 2);
  std::string csv = sim::trajectoryCsv(sim::EnvId::DelFly, {{"rtl", &log}});
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "mode,step,e_theta,q,u,w,e_z,gamma_cmd,delta_f,reward");
  EXPECT_NE(csv.find("\nrtl,1,0.100000001,"), std::string::npos) << csv; // float32 0.1
}

// The DelFly PD's own port names (examples/delfly_pd.law), literal underscores and all.
TEST(PlotLabels, LawPortNamesPrintLiterallyWithThePlantsUnits) {
  sim::TrajectoryLog log = fakeLog(sim::EnvId::DelFly, 2);
  std::string csv = sim::trajectoryCsv(sim::EnvId::DelFly, {{"rtl", &log}});
  std::vector<std::string> ports = {"e_theta", "q", "u", "w", "e_z", "gamma"}; // one output
  auto calls = plotCalls(
      sim::gnuplotScript(sim::trajectoryFigure(sim::EnvId::DelFly, ports, csv, 0.005, 0), "d.png"));
  expectPaperRules(calls);
  ASSERT_EQ(calls.size(), 7u);
  EXPECT_EQ(calls[0].ylabel, "e_theta [rad]");
  EXPECT_EQ(calls[4].ylabel, "e_z [m]");
  EXPECT_EQ(calls[5].ylabel, "gamma (gamma_cmd) [rad]");
  EXPECT_EQ(calls[6].ylabel, "delta_f [Hz]"); // no port: the plant's name
  EXPECT_EQ(calls[6].xlabel, "time [s]");
  EXPECT_NE(calls[0].command.find("$2*0.005"), std::string::npos) << calls[0].command;
}

TEST(PlotLabels, LearningCurvesOneCurvePerRunKeyOutside) {
  std::vector<sim::RunCurve> runs = {{"ppo-s0", "/d/runs/ppo-s0/curve.csv"},
                                     {"sac_g1_s2", "/d/runs/sac_g1_s2/curve.csv"}};
  std::string script = sim::gnuplotScript(sim::learningCurvesFigure("pendulum", runs), "c.png");
  auto calls = plotCalls(script);
  expectPaperRules(calls);
  ASSERT_EQ(calls.size(), 1u);
  EXPECT_EQ(calls[0].xlabel, "environment steps");
  EXPECT_NE(calls[0].ylabel.find("return"), std::string::npos);
  for (const auto& r : runs) {
    EXPECT_NE(calls[0].command.find("'" + r.file + "'"), std::string::npos);
    EXPECT_NE(calls[0].command.find("title '" + r.name + "'"), std::string::npos);
  }
  // curve.csv is step,episodes,mean_return,...: x the steps, y the mean return.
  EXPECT_EQ(yColumns(calls[0].command), (std::vector<int>{3, 3}));
  EXPECT_NE(calls[0].command.find("using ($1):"), std::string::npos);
}

TEST(PlotLabels, QuantSweepScriptFollowsTheRules) {
  std::string sh =
      shiftlaw::testing::readFile(std::string(SHIFTLAW_SOURCE_DIR) + "/scripts/quant-sweep.sh");
  size_t a = sh.find("<<GP\n"), b = sh.find("\nGP\n", a);
  ASSERT_NE(a, std::string::npos);
  ASSERT_NE(b, std::string::npos);
  // The shell expands the heredoc as the script would, with its variables set to a tiny sweep.
  fs::path dir = scratchDir("plots-quant-sweep");
  std::ofstream(dir / "bits.dat") << "2 -900.5\n4 -300.25\n8 -160\n";
  std::ofstream(dir / "expand.sh")
      << "out='" << dir.string() << "'; float=-150.5; bits_quant=sbq; bit_list='2 4 8'\n"
      << "cat <<GP\n"
      << sh.substr(a + 5, b + 1 - a - 5) << "GP\n";
  RunResult expanded = run("bash " + (dir / "expand.sh").string());
  ASSERT_EQ(expanded.status, 0) << expanded.out;
  auto calls = plotCalls(expanded.out);
  expectPaperRules(calls);
  EXPECT_TRUE(std::regex_match(calls[0].xlabel, kUnit)) << calls[0].xlabel;
  // It draws for real.
  std::ofstream(dir / "sweep.gp") << expanded.out;
  RunResult r = run("gnuplot " + (dir / "sweep.gp").string());
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_GT(fs::file_size(dir / "bits.png"), 1000u);
}

// train draws curves.png through the module, and only the PNG and its data remain.
TEST(PlotRender, TrainWritesCurvesPngAndNoHelpers) {
  fs::path dir = scratchDir("plots-train");
  RunResult r = run(binary() +
                    " train --env pendulum --algo ppo --preset fast --steps 4096 --seeds 0 "
                    "--report-seeds 0..1 --select-seeds 1000..1001 --threads 1 --out " +
                    dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_GT(fs::file_size(dir / "curves.png"), 1000u);
  std::set<std::string> top;
  for (const auto& e : fs::directory_iterator(dir))
    top.insert(e.path().filename().string());
  EXPECT_EQ(top,
            (std::set<std::string>{"best", "curves.csv", "curves.png", "results.json", "runs"}));
}

/// Files this process left in the temporary directory under the plot module's prefix.
int plotLeftovers() {
  std::string prefix = "shiftlaw-plot-" + std::to_string(::getpid()) + "-";
  int n = 0;
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))
    n += e.path().filename().string().starts_with(prefix);
  return n;
}

TEST(PlotRender, GnuplotDrawsATinyFigure) {
  fs::path dir = scratchDir("plots-render");
  std::ofstream(dir / "run's curve.csv") << "step,episodes,mean_return\n0,1,-1200\n100,5,-800\n";
  sim::Figure fig = sim::learningCurvesFigure(
      "pendulum", {{"e_theta's run", (dir / "run's curve.csv").string()}});
  fs::path png = dir / "curves.png";
  sim::renderFigure(fig, png.string());
  std::string bytes = shiftlaw::testing::readFile(png);
  ASSERT_GT(bytes.size(), 1000u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 2); // csv, png
  EXPECT_EQ(plotLeftovers(), 0);
}

TEST(PlotRender, FailureNamesThePngAndLeavesNothing) {
  fs::path dir = scratchDir("plots-fail");
  fs::path png = dir / "broken.png";
  sim::Figure fig = sim::learningCurvesFigure("pendulum", {{"r", (dir / "missing.csv").string()}});
  try {
    sim::renderFigure(fig, png.string());
    FAIL() << "a figure without data rendered";
  } catch (const UserError& e) {
    std::string what = e.what();
    EXPECT_NE(what.find(png.string()), std::string::npos) << what;
    EXPECT_EQ(what.find(".gp"), std::string::npos) << what;
    EXPECT_EQ(what.find(".tmp-"), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(png));
  EXPECT_TRUE(fs::is_empty(dir));
  EXPECT_EQ(plotLeftovers(), 0);
  EXPECT_THROW(sim::renderFigure(fig, (dir / "no" / "such.png").string()), UserError);
}

} // namespace
