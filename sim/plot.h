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

/// How a curve is drawn.
enum class PlotStyle {
  Lines,       ///< a line
  Points,      ///< markers only
  LinesPoints, ///< a line through markers
  Steps,       ///< a staircase: from each point across to the next x, then up or down to it
  Boxes,       ///< a filled bar from the axis's bottom to y, `z` wide
  Labels,      ///< the text `z` just above (x, y), in no key
};

/// One curve: the rows of a CSV (header line skipped), drawn as a line unless `style` says.
/// A row whose x or y is undefined (NaN, 1/0) is left out, and a line breaks there.
struct PlotCurve {
  std::string source; ///< a file path, or "$name" for one of Figure::data
  std::string x, y;   ///< gnuplot `using` expressions: "1", "($2*0.05)"
  std::string title;  ///< the key entry, printed literally
  std::string mode;   ///< keep only rows whose first column is this; empty: every row
  std::string color;  ///< "#0072B2"; empty: gnuplot's cycle
  bool dashed = false;
  PlotStyle style = PlotStyle::Lines;
  int pointType = 7;      ///< gnuplot's pt for markers: 7 filled circle, 6 open circle
  double pointSize = 1.4; ///< markers' size, relative to gnuplot's default
  std::string z = {};     ///< a third `using` expression: Boxes' width, Labels' text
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
  /// Categorical x: label i at x = i (rotated when they would collide), the x range
  /// [-0.5, n - 0.5] unless `xrange` says; empty: a numeric x axis.
  std::vector<std::string> xticLabels;
  bool logY = false;      ///< a log-scale y axis (rows with y <= 0 are left out)
  std::string yrange;     ///< "[0:*]"; empty: the data's extent
  double ytics = 0;       ///< the step between y tics (and grid lines); 0: gnuplot's choice
  bool equalAxes = false; ///< one unit as long on both axes (a complex plane, a circle round)
};

/// The i-th colour every figure draws from: Okabe-Ito (readable in colour-blind vision),
/// cycling.
const char* paletteColor(size_t i);

/// "name [unit]"; "[-]" marks a dimensionless quantity.
std::string quantityLabel(const std::string& name, const std::string& unit);

/// The gnuplot script that draws `fig` into the PNG `png`.
std::string gnuplotScript(const Figure& fig, const std::string& png);

/// Draws `fig` into `png`. The script and gnuplot's messages go to temporary files that are
/// removed; gnuplot writes a temporary PNG renamed over `png` only on success. Throws a
/// UserError (E-io) naming `png`, with gnuplot's own message, otherwise.
void renderFigure(const Figure& fig, const std::string& png);

/// The --csv table of cosim: mode, step, the plant's observation and action names
/// (`quantities`, signalNames), reward; one block of rows per (mode, log).
std::string trajectoryCsv(const std::vector<std::string>& quantities,
                          const std::vector<std::pair<std::string, const TrajectoryLog*>>& logs);
/// The same for a registry plant: its own signal names.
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

/// One set of values to draw against others: a histogram's samples, or one value per
/// category (NaN: missing) for categoryFigure and barFigure.
struct Series {
  std::string name;
  std::vector<double> values;
};

/// Overlaid step-outline histograms with common bin edges (x = `xlabel`, y = "episodes [-]",
/// one sample per episode). The bin count is Freedman-Diaconis's (width 2 IQR / n^(1/3), IQR
/// of all samples, n of the largest series) clipped to 10..60, over [min, max] of all
/// samples; non-finite samples are left out.
Figure histogramFigure(const std::string& title, const std::string& xlabel,
                       const std::vector<Series>& series);

/// One term of a polynomial law: its float coefficient and the one the hardware implements.
struct CoefficientTerm {
  std::string monomial; ///< "x1*x2^2", printed literally as the tic label
  double value = 0, implemented = 0;
};

/// The coefficients of a law per monomial as log2 |c| (the SBQ grid's powers of two are
/// the integer grid lines): float as open circles, implemented as filled ones, positive in
/// blue, negative in vermillion. A zero coefficient has no logarithm and is not drawn.
Figure coefficientFigure(const std::string& title, const std::vector<CoefficientTerm>& terms);

/// One line with markers per series over categorical x (e.g. closed-loop return against the
/// SBQ exponent range, PTQ against QAT); a missing value breaks its line.
Figure categoryFigure(const std::string& title, const std::string& xlabel,
                      const std::string& ylabel, const std::vector<std::string>& categories,
                      const std::vector<Series>& series);

/// Grouped bars, one group per category and one bar per series, each value printed above
/// its bar; y from 0, or on a log scale (`logScale`, where values <= 0 are not drawn).
Figure barFigure(const std::string& title, const std::string& ylabel,
                 const std::vector<std::string>& categories, const std::vector<Series>& series,
                 bool logScale);

} // namespace shiftlaw::sim
