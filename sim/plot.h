// Figures as gnuplot scripts: the one place that decides how shiftlaw's plots look, so every
// plot the project writes follows the same rules, those of a figure in a paper:
//   - names print literally (`set termoption noenhanced`: e_theta stays e_theta, never e with
//     a subscript t);
//   - the key sits outside the data area, so it never covers a curve;
//   - every axis is labelled, a plant quantity with its unit in brackets ("q [rad/s]");
//   - a readable font, a title, a light grid; stacked panels share one x axis.
// Requires: gnuplot (gnuplot-nox) on PATH for renderFigure; nothing for gnuplotScript.
// Guarantees: renderFigure leaves no helper file behind, and the PNG appears only complete.
#pragma once

#include "sim/episode.h"

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace shiftlaw::sim {

/// One curve: the rows of a CSV (header line skipped) drawn as a line.
struct PlotCurve {
  std::string source; ///< a file path, or "$name" for one of Figure::data
  std::string x, y;   ///< gnuplot `using` expressions: "1", "($2*0.05)"
  std::string title;  ///< the key entry, printed literally
  std::string mode;   ///< keep only rows whose first column is this; empty: every row
  std::string color;  ///< "#0072B2"; empty: gnuplot's cycle
  bool dashed = false;
};

/// One panel: a y axis and its curves.
struct PlotPanel {
  std::string ylabel;
  std::vector<PlotCurve> curves;
};

/// A figure: panels stacked over one shared x axis (its label and tic labels on the bottom
/// panel only); the key once, outside the first panel.
struct Figure {
  std::string title, xlabel;
  std::string xformat = "% h"; ///< tic labels; "%.0s%c" prints 20000 as 20k
  std::string xrange;          ///< "[0:*]"; empty: the data's extent
  std::vector<PlotPanel> panels;
  std::map<std::string, std::string> data; ///< inline CSV tables, "$name" -> text
  int width = 1200, panelHeight = 260;
};

/// "name [unit]"; "[-]" marks a dimensionless quantity.
std::string quantityLabel(const std::string& name, const std::string& unit);

/// The gnuplot script that draws `fig` into the PNG `png`.
std::string gnuplotScript(const Figure& fig, const std::string& png);

/// Draws `fig` into `png`. The script and gnuplot's messages go to temporary files that are
/// removed; gnuplot writes a temporary PNG renamed over `png` only on success. Throws a
/// UserError (E-io) naming `png`, with gnuplot's own message, otherwise.
void renderFigure(const Figure& fig, const std::string& png);

/// The --csv table of cosim: mode, step, the plant's observation and action names, reward;
/// one block of rows per (mode, log).
std::string trajectoryCsv(EnvId env,
                          const std::vector<std::pair<std::string, const TrajectoryLog*>>& logs);

/// cosim --plot: one panel per observation, then per action, RTL (solid) against the float
/// law (dashed), from trajectoryCsv's table. Labels use the law's port names where given
/// (`ports`, inputs then outputs; the plant's name follows when it differs) with the
/// plant's units; x is time when `controlDt` > 0, the control step otherwise.
Figure trajectoryFigure(EnvId env, const std::vector<std::string>& ports, const std::string& csv,
                        double controlDt, uint64_t seed);

/// One training run's curve.csv (step, episodes, mean_return, ...), for the key by its name.
struct RunCurve {
  std::string name, file;
};

/// shiftlaw train's curves.png: return (mean of the last 10 episodes) against environment
/// steps, one curve per run.
Figure learningCurvesFigure(const std::string& env, const std::vector<RunCurve>& runs);

} // namespace shiftlaw::sim
