// Figures as gnuplot scripts (sim/plot.h).
#include "sim/plot.h"

#include "support/diagnostics.h"
#include "support/subprocess.h"

#include <fmt/format.h>

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace shiftlaw::sim {

namespace fs = std::filesystem;

namespace {

// Okabe-Ito (yellow left out: too faint on white): distinguishable in colour-blind vision.
constexpr const char* kPalette[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                    "#E69F00", "#56B4E9", "#000000"};
constexpr const char* kBlue = kPalette[0];
constexpr const char* kOrange = kPalette[1];

/// A gnuplot single-quoted string: '' is a literal quote inside.
std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s)
    q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}

/// A `using` expression: a bare column number becomes $N so it can sit inside a ternary.
std::string expr(const std::string& s) {
  bool digits = !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
  return digits ? "$" + s : s;
}

/// gnuplot's `with` clause for a style.
std::string styleSpec(const PlotCurve& c) {
  switch (c.style) {
  case PlotStyle::Lines:
    return "lines lw 2";
  case PlotStyle::Points:
    return fmt::format("points pt {} ps {:g}", c.pointType, c.pointSize);
  case PlotStyle::LinesPoints:
    return fmt::format("linespoints lw 2 pt {} ps {:g}", c.pointType, c.pointSize);
  case PlotStyle::Steps:
    return "steps lw 2";
  // A dark outline keeps adjacent bars of light colours apart.
  case PlotStyle::Boxes:
    return "boxes fs solid 0.85 border lc rgb '#404040'";
  case PlotStyle::Labels:
    return "labels center offset 0,0.8 font ',10'";
  }
  return "lines lw 2";
}

std::string curveSpec(const PlotCurve& c) {
  std::string x = expr(c.x);
  if (!c.mode.empty()) x = fmt::format("strcol(1) eq {} ? {} : 1/0", quote(c.mode), x);
  std::string columns = fmt::format("({}):({})", x, expr(c.y));
  if (!c.z.empty()) columns += fmt::format(":({})", expr(c.z));
  std::string spec =
      fmt::format("{} every ::1 using {} with {}",
                  c.source.starts_with("$") ? c.source : quote(c.source), columns, styleSpec(c));
  if (c.dashed) spec += " dt 2";
  bool text = c.style == PlotStyle::Labels;
  if (!c.color.empty()) spec += fmt::format(" {} rgb {}", text ? "tc" : "lc", quote(c.color));
  return spec + (text ? " notitle" : " title " + quote(c.title));
}

/// Categorical x tics; blank on a panel above the bottom one (explicit labels ignore
/// `set format`). Rotated when the longest label is wider than its share of the axis
/// (about 8 pixels a character at this font).
std::string categoryTics(const Figure& fig, bool bottom) {
  std::string tics;
  size_t longest = 0;
  for (size_t i = 0; i < fig.xticLabels.size(); ++i) {
    tics += fmt::format("{}{} {}", i ? ", " : "", quote(bottom ? fig.xticLabels[i] : ""), i);
    longest = std::max(longest, fig.xticLabels[i].size());
  }
  double share = 0.7 * fig.width / static_cast<double>(fig.xticLabels.size());
  bool rotate = 8.0 * static_cast<double>(longest) > share;
  return fmt::format("set xtics ({}){}\n", tics, rotate ? " rotate by 30 right" : "");
}

/// gnuplot's messages without the helper script's "path" line N: prefix, the temporary PNG
/// named as the real one.
std::string gnuplotMessage(const std::string& log, const std::string& script,
                           const std::string& tmpPng, const std::string& png) {
  std::istringstream in(log);
  std::string line, out;
  std::string prefix = fmt::format("\"{}\"", script);
  while (std::getline(in, line)) {
    size_t p = line.find(prefix);
    if (p == std::string::npos) continue;
    line = line.substr(p + prefix.size());
    if (size_t colon = line.find(": "); colon != std::string::npos) line = line.substr(colon + 2);
    for (size_t t; (t = line.find(tmpPng)) != std::string::npos;)
      line.replace(t, tmpPng.size(), png);
    out += (out.empty() ? "" : "; ") + line;
  }
  if (out.empty()) out = log.substr(0, log.find_last_not_of(" \n") + 1);
  return out;
}

} // namespace

const char* paletteColor(size_t i) {
  return kPalette[i % std::size(kPalette)];
}

std::string quantityLabel(const std::string& name, const std::string& unit) {
  return fmt::format("{} [{}]", name, unit.empty() ? "-" : unit);
}

std::string gnuplotScript(const Figure& fig, const std::string& png) {
  size_t n = fig.panels.size();
  int height = fig.panelHeight * static_cast<int>(std::max<size_t>(n, 1)) + 110;
  std::string s = fmt::format("set terminal pngcairo size {},{} font 'sans,12'\n"
                              "set termoption noenhanced\nset output {}\n"
                              "set datafile separator ','\n",
                              fig.width, height, quote(png));
  for (const auto& [name, text] : fig.data)
    s += fmt::format("{} << EOD\n{}{}EOD\n", name, text,
                     text.empty() || text.back() == '\n' ? "" : "\n");
  // Curves end where the data do; a little room above and below so none runs along a border.
  // A given y range starts where it says (a histogram or a bar at 0), with room above only.
  s += fmt::format("set grid\nset autoscale xfix\nset offsets 0, 0, graph 0.05, {}\n",
                   fig.yrange.empty() ? "graph 0.05" : "0");
  if (!fig.xrange.empty())
    s += fmt::format("set xrange {}\n", fig.xrange);
  else if (!fig.xticLabels.empty())
    s += fmt::format("set xrange [-0.5:{}]\n", static_cast<double>(fig.xticLabels.size()) - 0.5);
  if (!fig.yrange.empty()) s += fmt::format("set yrange {}\n", fig.yrange);
  if (fig.logY) s += "set logscale y\n";
  if (fig.equalAxes) s += "set size ratio -1\n";
  if (fig.ytics > 0) s += fmt::format("set ytics {:g}\n", fig.ytics);
  for (size_t i = 0; i < std::size(kPalette); ++i)
    s += fmt::format("set linetype {} lc rgb {} lw 2\n", i + 1, quote(kPalette[i]));
  s += fmt::format("set linetype cycle {}\n", std::size(kPalette));
  // A single panel reserves room for its key itself; stacked panels get fixed margins
  // (screen fractions) so they align, and the key goes explicitly into the right margin
  // (gnuplot's `outside` would put it over the data once the margins are fixed).
  std::string key = "set key outside right top vertical Left reverse\n";
  if (n > 1) {
    constexpr double kLeft = 0.1, kRight = 0.8;
    double bottom = 75.0 / height, top = 1 - 55.0 / height, gap = 32.0 / height;
    s += fmt::format("set multiplot layout {},1 title {} margins {},{},{:.4f},{:.4f} spacing "
                     "0,{:.4f}\n",
                     n, quote(fig.title), kLeft, kRight, bottom, top, gap);
    key = fmt::format("set key at screen {}, graph 1 left top vertical Left reverse\n",
                      kRight + 0.015);
  } else {
    s += fmt::format("set title {}\n", quote(fig.title));
  }
  for (size_t i = 0; i < n; ++i) {
    const PlotPanel& p = fig.panels[i];
    bool last = i + 1 == n;
    s += i == 0 ? key : "unset key\n";
    s += last ? fmt::format("set format x {}\nset xlabel {}\n", quote(fig.xformat),
                            quote(fig.xlabel))
              : "set format x ''\nunset xlabel\n";
    if (!fig.xticLabels.empty()) s += categoryTics(fig, last);
    s += fmt::format("set ylabel {}\nplot ", quote(p.ylabel));
    for (size_t c = 0; c < p.curves.size(); ++c)
      s += (c ? ", \\\n     " : "") + curveSpec(p.curves[c]);
    s += "\n";
  }
  if (n > 1) s += "unset multiplot\n";
  return s;
}

void renderFigure(const Figure& fig, const std::string& png) {
  static std::atomic<unsigned> counter{0};
  std::string tag = fmt::format("{}-{}", ::getpid(), counter++);
  fs::path parent = fs::path(png).parent_path();
  if (!parent.empty() && !fs::is_directory(parent))
    userError(nullptr, {}, "E-io",
              fmt::format("cannot write '{}': no directory '{}'", png, parent.string()));
  std::string tmpPng = png + ".tmp-" + tag;
  fs::path tmpDir = fs::temp_directory_path();
  std::string script = (tmpDir / ("shiftlaw-plot-" + tag + ".gp")).string();
  std::string log = (tmpDir / ("shiftlaw-plot-" + tag + ".log")).string();
  std::ofstream(script) << gnuplotScript(fig, tmpPng);
  int rc = runCommand({"gnuplot", script}, log);
  std::string messages;
  {
    std::ifstream in(log);
    messages.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  fs::remove(script);
  fs::remove(log);
  std::error_code ec;
  if (rc == 0 && fs::exists(tmpPng) && fs::file_size(tmpPng) > 0) {
    fs::rename(tmpPng, png, ec);
    if (!ec) return;
  }
  fs::remove(tmpPng);
  std::string why = ec                              ? ec.message()
                    : rc == 127 && messages.empty() ? "gnuplot is not on PATH (install gnuplot-nox)"
                    : rc == 0                       ? "gnuplot wrote no image"
                                                    : gnuplotMessage(messages, script, tmpPng, png);
  userError(nullptr, {}, "E-io", fmt::format("gnuplot could not draw '{}': {}", png, why));
}

std::string trajectoryCsv(const std::vector<std::string>& quantities,
                          const std::vector<std::pair<std::string, const TrajectoryLog*>>& logs) {
  std::string csv = "mode,step";
  for (const auto& n : quantities)
    csv += "," + n;
  csv += ",reward\n";
  for (const auto& [mode, log] : logs)
    for (size_t t = 0; t < log->reward.size(); ++t) {
      csv += fmt::format("{},{}", mode, t);
      for (int i = 0; i < log->obsSize; ++i)
        csv += fmt::format(",{:.9g}", log->obs[t * log->obsSize + i]);
      for (int i = 0; i < log->actSize; ++i)
        csv += fmt::format(",{:.9g}", log->act[t * log->actSize + i]);
      csv += fmt::format(",{:.9g}\n", log->reward[t]);
    }
  return csv;
}

std::string trajectoryCsv(EnvId env,
                          const std::vector<std::pair<std::string, const TrajectoryLog*>>& logs) {
  return trajectoryCsv(withPlant(env, [](auto p) { return signalNames<decltype(p)>(); }), logs);
}

Figure trajectoryFigure(EnvId env, const std::vector<std::string>& ports, const std::string& csv,
                        double controlDt, uint64_t seed) {
  std::vector<std::string> names = observationNames(env), units = observationUnits(env);
  for (const auto& n : actionNames(env))
    names.push_back(n);
  for (const auto& u : actionUnits(env))
    units.push_back(u);
  Figure fig;
  fig.title = fmt::format("shiftlaw cosim: {}, reset seed {}", envName(env), seed);
  fig.xlabel = controlDt > 0 ? "time [s]" : "control step [-]";
  fig.data["$trajectory"] = csv;
  std::string x = controlDt > 0 ? fmt::format("$2*{}", controlDt) : "2";
  for (size_t c = 0; c < names.size(); ++c) {
    std::string name = names[c];
    if (c < ports.size() && !ports[c].empty() && ports[c] != names[c])
      name = fmt::format("{} ({})", ports[c], names[c]);
    std::string y = std::to_string(c + 3);
    fig.panels.push_back({quantityLabel(name, units[c]),
                          {{"$trajectory", x, y, "RTL (bit-exact)", "rtl", kBlue, false},
                           {"$trajectory", x, y, "float law", "float", kOrange, true}}});
  }
  return fig;
}

Figure learningCurvesFigure(const std::string& env, const std::vector<RunCurve>& runs) {
  Figure fig;
  fig.title = fmt::format("shiftlaw train: {} learning curves", env);
  fig.xlabel = "environment steps";
  fig.xformat = "%.0s%c";
  fig.xrange = "[0:*]";
  fig.panelHeight = 540;
  PlotPanel p{"return (mean of the last 10 episodes)", {}};
  for (const auto& r : runs)
    p.curves.push_back({r.file, "1", "3", r.name, "", "", false});
  fig.panels.push_back(p);
  return fig;
}

} // namespace shiftlaw::sim
