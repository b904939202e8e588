// Plots' labels: every plot the project writes, generated through sim/plot.h (cosim --plot,
// train's curves.png) or taken from scripts/quant-sweep.sh, is read back as gnuplot would see
// it: names print literally (noenhanced), every plot has an x and a y label, labels of plant
// quantities carry their unit (the units of reference/environments.md and delfly.md), the
// key sits outside the data, and the y column drawn is the one the label names. Then gnuplot
// draws a tiny figure, and a broken one fails naming the PNG and leaving nothing behind.
// The report's figures (histogram, coefficients, categories, bars) are checked against data
// rows, ranges and bin edges worked out by hand, against the points gnuplot itself computes
// (`set table`), and drawn for real.
#include "sim/plot.h"
#include "support/diagnostics.h"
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

// The report's figures (histograms, coefficients, categories, bars) and the drawing styles
// they add. Expected data rows and ranges are worked out by hand in the comments.

/// The rows of inline data block `name` of a script (header included).
std::vector<std::string> dataRows(const std::string& script, const std::string& name) {
  std::vector<std::string> rows;
  size_t a = script.find(name + " << EOD\n");
  if (a == std::string::npos) return rows;
  std::istringstream in(script.substr(a + name.size() + 8));
  for (std::string line; std::getline(in, line) && line != "EOD";)
    rows.push_back(line);
  return rows;
}

/// The points gnuplot itself computes for each curve of `fig` (`set table`), by the curve's
/// title: (x, y) of every in-range point. Everything gnuplot writes stays in `dir`.
std::map<std::string, std::vector<std::pair<double, double>>> gnuplotPoints(const sim::Figure& fig,
                                                                            const fs::path& dir) {
  fs::path table = dir / "points.txt", gp = dir / "points.gp";
  std::string s = sim::gnuplotScript(fig, (dir / "points.png").string());
  size_t plot = s.find("\nplot ");
  s.insert(plot + 1, "set table '" + table.string() + "'\n");
  std::ofstream(gp) << s << "unset table\n";
  RunResult r = run("gnuplot " + gp.string());
  EXPECT_EQ(r.status, 0) << r.out;
  std::map<std::string, std::vector<std::pair<double, double>>> points;
  std::istringstream in(shiftlaw::testing::readFile(table));
  std::string title;
  for (std::string line; std::getline(in, line);) {
    if (line.starts_with("# Curve title: \"")) title = line.substr(16, line.size() - 17);
    std::istringstream f(line);
    std::vector<std::string> tok;
    for (std::string t; f >> t;)
      tok.push_back(t);
    if (line.starts_with("#") || tok.size() < 3 || tok.back() != "i") continue;
    points[title].push_back({std::stod(tok[0]), std::stod(tok[1])});
  }
  return points;
}

/// Draws `fig` with gnuplot for real and checks the file is a PNG.
void expectRendersPng(const sim::Figure& fig, const fs::path& png) {
  sim::renderFigure(fig, png.string());
  std::string bytes = shiftlaw::testing::readFile(png);
  ASSERT_GT(bytes.size(), 1000u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n"));
}

TEST(PlotStyles, EachStyleItsOwnWithClause) {
  sim::Figure fig;
  fig.title = "styles";
  fig.xlabel = "x [m]";
  fig.data["$d"] = "x,y,t\n0,1,one\n1,2,two\n";
  sim::PlotPanel p{"y [m]", {}};
  for (sim::PlotStyle st : {sim::PlotStyle::Points, sim::PlotStyle::LinesPoints,
                            sim::PlotStyle::Steps, sim::PlotStyle::Boxes, sim::PlotStyle::Labels}) {
    sim::PlotCurve c{"$d", "1", "2", "c", "", "#009E73"};
    c.style = st;
    p.curves.push_back(c);
  }
  p.curves[0].pointType = 6;
  p.curves[0].pointSize = 2;
  p.curves[3].z = "0.5";
  p.curves[4].z = "strcol(3)";
  fig.panels.push_back(p);
  auto calls = plotCalls(sim::gnuplotScript(fig, "s.png"));
  expectPaperRules(calls);
  const std::string& cmd = calls[0].command;
  for (const char* piece :
       {"using ($1):($2) with points pt 6 ps 2 lc rgb '#009E73' title 'c'",
        "using ($1):($2) with linespoints lw 2 pt 7 ps 1.4 lc rgb '#009E73' title 'c'",
        "using ($1):($2) with steps lw 2 lc rgb '#009E73' title 'c'",
        "using ($1):($2):(0.5) with boxes fs solid", // filled, width 0.5
        "using ($1):($2):(strcol(3)) with labels center offset 0,0.8 font ',10' tc rgb "
        "'#009E73' notitle"})
    EXPECT_NE(cmd.find(piece), std::string::npos) << piece << "\nin: " << cmd;
  expectRendersPng(fig, scratchDir("plots-styles") / "styles.png");
}

TEST(PlotStyles, CategoricalXAndLogYOnlyWhenAsked) {
  sim::Figure fig = sim::learningCurvesFigure("pendulum", {{"r", "/d/curve.csv"}});
  std::string plain = sim::gnuplotScript(fig, "p.png");
  for (const char* absent : {"set xtics", "logscale", "set yrange", "set ytics"})
    EXPECT_EQ(plain.find(absent), std::string::npos) << absent;
  EXPECT_NE(plain.find("set offsets 0, 0, graph 0.05, graph 0.05\n"), std::string::npos);
  fig.xticLabels = {"a", "b's"};
  fig.xrange.clear(); // a given x range would win over the categories' own
  fig.logY = true;
  fig.yrange = "[1:100]";
  fig.ytics = 2;
  std::string s = sim::gnuplotScript(fig, "p.png");
  EXPECT_NE(s.find("set xtics ('a' 0, 'b''s' 1)\n"), std::string::npos) << s;
  EXPECT_NE(s.find("set xrange [-0.5:1.5]\n"), std::string::npos) << s;
  EXPECT_NE(s.find("set logscale y\n"), std::string::npos);
  EXPECT_NE(s.find("set yrange [1:100]\n"), std::string::npos);
  EXPECT_NE(s.find("set ytics 2\n"), std::string::npos);
  // A given y range starts where it says: room above only (gnuplot: top, then bottom).
  EXPECT_NE(s.find("set offsets 0, 0, graph 0.05, 0\n"), std::string::npos);
}

TEST(PlotFigures, HistogramBinEdgesByHand) {
  // Pooled {0, 5, 10}: Q1 2.5, Q3 7.5, IQR 5; n = 2 (the larger series), width
  // 2 * 5 / 2^(1/3) = 7.9, ceil(10 / 7.9) = 2 bins, clipped to 10: edges 0, 1, ..., 10.
  // 0 falls in bin 0, 5 in bin 5, the maximum 10 in the last bin (9).
  sim::Figure fig = sim::histogramFigure("returns", "return [-]", {{"a", {0, 10}}, {"b", {5}}});
  std::string script = sim::gnuplotScript(fig, "h.png");
  EXPECT_EQ(
      dataRows(script, "$histogram"),
      (std::vector<std::string>{"edge,a,b", "0,0,0", "0,1,0", "1,0,0", "2,0,0", "3,0,0", "4,0,0",
                                "5,0,1", "6,0,0", "7,0,0", "8,0,0", "9,1,0", "10,0,0"}));
  auto calls = plotCalls(script);
  expectPaperRules(calls);
  ASSERT_EQ(calls.size(), 1u);
  EXPECT_EQ(calls[0].xlabel, "return [-]");
  EXPECT_EQ(calls[0].ylabel, "episodes [-]");
  EXPECT_EQ(yColumns(calls[0].command), (std::vector<int>{2, 3}));
  EXPECT_NE(calls[0].command.find("with steps lw 2 lc rgb '#0072B2' title 'a'"), std::string::npos);
  EXPECT_NE(calls[0].command.find("with steps lw 2 lc rgb '#D55E00' title 'b'"), std::string::npos);
  EXPECT_NE(script.find("set yrange [0:*]\n"), std::string::npos);
  expectRendersPng(fig, scratchDir("plots-histogram") / "histogram.png");
}

/// `n` evenly spread samples of [0, 1]: i / (n - 1).
std::vector<double> uniform(int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i)
    v.push_back(i / static_cast<double>(n - 1));
  return v;
}

TEST(PlotFigures, HistogramBinCountFreedmanDiaconisClipped) {
  // Evenly spread on [0, 1]: IQR 0.5, so range / width = n^(1/3).
  auto bins = [](const std::vector<sim::Series>& s) {
    return dataRows(sim::gnuplotScript(sim::histogramFigure("t", "x [-]", s), "h.png"),
                    "$histogram")
               .size() -
           3; // the header and the two closing zero rows
  };
  EXPECT_EQ(bins({{"a", uniform(5000)}}), 18u);                      // 5000^(1/3) = 17.1
  EXPECT_EQ(bins({{"a", uniform(100)}}), 10u);                       // 4.6, clipped up
  EXPECT_EQ(bins({{"a", uniform(300000)}}), 60u);                    // 66.9, clipped down
  EXPECT_EQ(bins({{"a", uniform(5000)}, {"b", uniform(100)}}), 18u); // n of the larger
  // One value: a unit-wide range around it; non-finite samples are left out.
  auto rows =
      dataRows(sim::gnuplotScript(
                   sim::histogramFigure("t", "x [-]", {{"a", {3, 3, NAN, INFINITY}}}), "h.png"),
               "$histogram");
  ASSERT_EQ(rows.size(), 13u);
  EXPECT_EQ(rows[1], "2.5,0");
  EXPECT_EQ(rows[6], "2.9,0");
  EXPECT_EQ(rows[7], "3,2"); // 3 = 2.5 + 5 * 0.1: bin 5
  EXPECT_EQ(rows[12], "3.5,0");
}

TEST(PlotFigures, CoefficientsAsLog2BySignAndKind) {
  std::vector<sim::CoefficientTerm> terms = {{"1", 0.25, 0.25}, {"x*y", -3, -4}, {"x^2", 0.1, 0}};
  sim::Figure fig = sim::coefficientFigure("law", terms);
  std::string script = sim::gnuplotScript(fig, "c.png");
  EXPECT_EQ(
      dataRows(script, "$coefficients"),
      (std::vector<std::string>{"term,value,implemented", "0,0.25,0.25", "1,-3,-4", "2,0.1,0"}));
  auto calls = plotCalls(script);
  expectPaperRules(calls);
  EXPECT_EQ(calls[0].ylabel, "log2 |coefficient| [-]");
  EXPECT_EQ(calls[0].xlabel, "monomial");
  EXPECT_NE(script.find("set xtics ('1' 0, 'x*y' 1, 'x^2' 2)\n"), std::string::npos) << script;
  EXPECT_NE(script.find("set ytics 1\n"), std::string::npos); // a grid line per power of two
  const std::string& cmd = calls[0].command;
  EXPECT_NE(cmd.find("with points pt 6 ps 2 lc rgb '#0072B2' title 'float, c > 0'"), cmd.npos);
  EXPECT_NE(cmd.find("with points pt 6 ps 2 lc rgb '#D55E00' title 'float, c < 0'"), cmd.npos);
  EXPECT_NE(cmd.find("pt 7 ps 1.1 lc rgb '#0072B2' title 'implemented, c > 0'"), cmd.npos);
  EXPECT_NE(cmd.find("pt 7 ps 1.1 lc rgb '#D55E00' title 'implemented, c < 0'"), cmd.npos);
  // What gnuplot draws: log2 0.25 = -2, log2 3 = 1.585, log2 4 = 2, log2 0.1 = -3.32; the
  // implemented zero nowhere.
  fs::path dir = scratchDir("plots-coefficients");
  auto pts = gnuplotPoints(fig, dir);
  using P = std::vector<std::pair<double, double>>;
  auto near = [](const P& got, const P& want) {
    if (got.size() != want.size()) return false;
    for (size_t i = 0; i < got.size(); ++i)
      if (got[i].first != want[i].first || std::abs(got[i].second - want[i].second) > 1e-3)
        return false;
    return true;
  };
  EXPECT_TRUE(near(pts["float, c > 0"], P{{0, -2}, {2, -3.3219}}));
  EXPECT_TRUE(near(pts["float, c < 0"], P{{1, 1.585}}));
  EXPECT_TRUE(near(pts["implemented, c > 0"], P{{0, -2}}));
  EXPECT_TRUE(near(pts["implemented, c < 0"], P{{1, 2}}));
  expectRendersPng(fig, dir / "coefficients.png");
}

TEST(PlotFigures, CoefficientsAllZeroStillAFigure) {
  sim::Figure fig = sim::coefficientFigure("law", {{"x", 0, 0}, {"y", 0, 0}});
  EXPECT_EQ(fig.panelHeight, 420);
  EXPECT_EQ(fig.ytics, 1);
  EXPECT_EQ(plotCalls(sim::gnuplotScript(fig, "z.png")).size(), 1u);
}

TEST(PlotFigures, LongCategoryLabelsRotate) {
  // 0.7 * 1200 / 10 = 84 pixels a label; 11 characters take about 88.
  std::vector<sim::CoefficientTerm> terms(10, {"e_theta^2*q", 1, 1});
  EXPECT_NE(sim::gnuplotScript(sim::coefficientFigure("law", terms), "c.png")
                .find(") rotate by 30 right\n"),
            std::string::npos);
  terms.assign(10, {"e_theta*q", 1, 1}); // 72 pixels: fits
  EXPECT_EQ(sim::gnuplotScript(sim::coefficientFigure("law", terms), "c.png").find("rotate"),
            std::string::npos);
}

TEST(PlotFigures, CategoryLinesWithMissingValues) {
  sim::Figure fig = sim::categoryFigure("sweep", "exponent range [-]", "mean return [-]",
                                        {"[-4,0]", "[-8,0]", "[-12,0]"},
                                        {{"PTQ", {-900, -160, -155}}, {"QAT", {NAN, -150}}});
  std::string script = sim::gnuplotScript(fig, "k.png");
  // QAT has no value for the second and (a short vector) the third category.
  EXPECT_EQ(
      dataRows(script, "$categories"),
      (std::vector<std::string>{"category,PTQ,QAT", "0,-900,NaN", "1,-160,-150", "2,-155,NaN"}));
  auto calls = plotCalls(script);
  expectPaperRules(calls);
  EXPECT_EQ(calls[0].xlabel, "exponent range [-]");
  EXPECT_EQ(calls[0].ylabel, "mean return [-]");
  EXPECT_NE(script.find("set xtics ('[-4,0]' 0, '[-8,0]' 1, '[-12,0]' 2)\n"), std::string::npos);
  EXPECT_EQ(yColumns(calls[0].command), (std::vector<int>{2, 3}));
  EXPECT_NE(calls[0].command.find("with linespoints lw 2 pt 7"), std::string::npos);
  EXPECT_NE(calls[0].command.find("with linespoints lw 2 pt 5"), std::string::npos);
  fs::path dir = scratchDir("plots-categories");
  auto pts = gnuplotPoints(fig, dir);
  EXPECT_EQ(pts["QAT"], (std::vector<std::pair<double, double>>{{1, -150}})); // NaN: not drawn
  EXPECT_EQ(pts["PTQ"].size(), 3u);
  expectRendersPng(fig, dir / "categories.png");
}

TEST(PlotFigures, GroupedBarsWithTheirValues) {
  std::vector<sim::Series> series = {{"this design", {2, 1234, 310}},
                                     {"naive baseline", {8, 5280, 902.5}}};
  std::vector<std::string> categories = {"DSPs", "logic cells", "flip-flops"};
  sim::Figure fig = sim::barFigure("resources", "count [-]", categories, series, false);
  std::string script = sim::gnuplotScript(fig, "b.png");
  // Values, then the printed text: integers whole.
  EXPECT_EQ(dataRows(script, "$bars"),
            (std::vector<std::string>{
                "category,this design,naive baseline,this design text,naive baseline text",
                "0,2,8,2,8", "1,1234,5280,1234,5280", "2,310,902.5,310,902.5"}));
  auto calls = plotCalls(script);
  ASSERT_EQ(calls.size(), 1u);
  EXPECT_TRUE(calls[0].noenhanced);
  EXPECT_TRUE(keyOutside(calls[0])) << calls[0].key;
  EXPECT_EQ(calls[0].ylabel, "count [-]");
  EXPECT_NE(script.find("set xtics ('DSPs' 0, 'logic cells' 1, 'flip-flops' 2)\n"),
            std::string::npos);
  // Two bars a group, each 0.8 / 2 = 0.4 wide, centred at -0.2 and +0.2; y from 0 to
  // 1.15 * 5280 = 6072 (room for the text).
  EXPECT_NE(script.find("set yrange [0:6072]\n"), std::string::npos) << script;
  const std::string& cmd = calls[0].command;
  for (const char* piece :
       {"using ($1-0.2):($2):(0.4) with boxes", "using ($1+0.2):($3):(0.4) with boxes",
        "using ($1-0.2):($2):(strcol(4)) with labels",
        "using ($1+0.2):($3):(strcol(5)) with labels", "title 'this design'",
        "title 'naive baseline'"})
    EXPECT_NE(cmd.find(piece), std::string::npos) << piece << "\nin: " << cmd;
  fs::path dir = scratchDir("plots-bars");
  expectRendersPng(fig, dir / "bars.png");

  // Log scale: from the decade below half the smallest drawn value (8 / 2 = 4: 10^0 = 1) to four
  // times the largest (21120); a value <= 0 has neither bar nor text.
  series[0].values[0] = 0;
  sim::Figure logFig = sim::barFigure("resources", "count [-]", categories, series, true);
  std::string logScript = sim::gnuplotScript(logFig, "b.png");
  EXPECT_NE(logScript.find("set logscale y\n"), std::string::npos);
  EXPECT_NE(logScript.find("set yrange [1:21120]\n"), std::string::npos) << logScript;
  EXPECT_EQ(dataRows(logScript, "$bars")[1], "0,NaN,8,,8");
  expectRendersPng(logFig, dir / "bars-log.png");
}

} // namespace
