// The report's figures, drawn with sim/plot.h from the stages' files (pipeline/report.h).
#include "pipeline/report.h"
#include "sim/plot.h"
#include "sim/plants/registry.h"

#include <fmt/format.h>

#include <filesystem>

namespace shiftlaw::pipeline {

namespace fs = std::filesystem;

namespace {

/// One episode of the teacher, the float student and the RTL student: a panel per observation
/// and action, from the joined trajectory table (mode, step, observations, actions, reward).
sim::Figure trajectoryFigure(const ReportInputs& in) {
  sim::EnvId env = in.recipe.env;
  std::vector<std::string> names = sim::observationNames(env), units = sim::observationUnits(env);
  for (const auto& n : sim::actionNames(env))
    names.push_back(n);
  for (const auto& u : sim::actionUnits(env))
    units.push_back(u);
  sim::Figure fig;
  fig.title = fmt::format("{}: one episode (reset seed {})", sim::envName(env),
                          in.recipe.reportSeeds.first);
  fig.xlabel = in.controlPeriod > 0 ? "time [s]" : "control step [-]";
  fig.data["$trajectory"] = in.trajectoryCsv;
  std::string x = in.controlPeriod > 0 ? fmt::format("$2*{}", in.controlPeriod) : "2";
  for (size_t c = 0; c < names.size(); ++c) {
    std::string y = std::to_string(c + 3);
    sim::PlotPanel panel{sim::quantityLabel(names[c], units[c]), {}};
    panel.curves.push_back({"$trajectory", x, y, "teacher", "teacher", "#000000", false});
    panel.curves.push_back({"$trajectory", x, y, "student, float", "float", "#D55E00", true});
    panel.curves.push_back({"$trajectory", x, y, "student, RTL", "rtl", "#0072B2", false});
    fig.panels.push_back(panel);
  }
  return fig;
}

} // namespace

std::map<std::string, ReportFigure> renderReportFigures(const ReportInputs& in,
                                                        const std::string& dir) {
  std::map<std::string, ReportFigure> figs;
  auto path = [&](const std::string& name) { return (fs::path(dir) / (name + ".png")).string(); };
  auto rel = [](const std::string& name) { return "report/figures/" + name + ".png"; };
  auto draw = [&](const std::string& name, const sim::Figure& fig, const std::string& caption) {
    sim::renderFigure(fig, path(name));
    figs[name] = {rel(name), caption};
  };
  fs::path curves = fs::path(in.runDir) / "train" / "curves.png";
  if (fs::exists(curves)) {
    fs::copy_file(curves, path("curves"), fs::copy_options::overwrite_existing);
    figs["curves"] = {rel("curves"), "The teacher's learning curves: the mean return of the "
                                     "last 10 training episodes against environment steps."};
  }
  draw("trajectory", trajectoryFigure(in),
       "One episode from the same reset: the teacher, the student in floating point (dashed) and "
       "the student's Verilog (RTL), states and actions.");
  return figs;
}

} // namespace shiftlaw::pipeline
