// The report's figures, drawn with sim/plot.h from the stages' files (pipeline/report.h).
#include "pipeline/report.h"
#include "sim/plants/registry.h"
#include "sim/plot.h"
#include "support/diagnostics.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

namespace shiftlaw::pipeline {

namespace fs = std::filesystem;

namespace {

/// The trajectory tables' quantities after mode and step: the observations, then the actions.
struct Quantities {
  std::vector<std::string> names, units;
};

Quantities trajectoryQuantities(sim::EnvId env) {
  Quantities q{sim::observationNames(env), sim::observationUnits(env)};
  for (const auto& n : sim::actionNames(env))
    q.names.push_back(n);
  for (const auto& u : sim::actionUnits(env))
    q.units.push_back(u);
  return q;
}

/// Quantity `c` of `table` (a trajectory table: mode, step, quantities) against `x`, for the
/// teacher and the student in float and as RTL.
sim::PlotPanel controllersPanel(const std::string& table, const std::string& x, const Quantities& q,
                                size_t c) {
  std::string y = std::to_string(c + 3);
  sim::PlotPanel panel{sim::quantityLabel(q.names[c], q.units[c]), {}};
  panel.curves.push_back({table, x, y, "teacher", "teacher", "#000000", false});
  panel.curves.push_back({table, x, y, "student, float", "float", "#D55E00", true});
  panel.curves.push_back({table, x, y, "student, RTL", "rtl", "#0072B2", false});
  return panel;
}

/// One episode of the teacher, the float student and the RTL student: a panel per observation
/// and action, from the joined trajectory table (mode, step, observations, actions, reward).
sim::Figure trajectoryFigure(const ReportInputs& in) {
  sim::EnvId env = in.recipe.env;
  Quantities q = trajectoryQuantities(env);
  sim::Figure fig;
  fig.title = fmt::format("{}: one episode (reset seed {})", sim::envName(env),
                          in.recipe.reportSeeds.first);
  fig.xlabel = in.controlPeriod > 0 ? "time [s]" : "control step [-]";
  fig.data["$trajectory"] = in.trajectoryCsv;
  std::string x = in.controlPeriod > 0 ? fmt::format("$2*{}", in.controlPeriod) : "2";
  for (size_t c = 0; c < q.names.size(); ++c)
    fig.panels.push_back(controllersPanel("$trajectory", x, q, c));
  return fig;
}

/// The scenarios stage's hard recovery: pitch, rate, altitude and both actuators for the
/// teacher, the student (float and RTL) and the baseline, from one start.
sim::Figure recoveryFigure(const ReportInputs& in, const ScenariosResult::Recovery& rec,
                           const std::string& csv) {
  Quantities q = trajectoryQuantities(in.recipe.env);
  sim::Figure fig;
  fig.title = fmt::format(
      "a hard recovery, {} (seed {}): theta0 {:.1f} deg, q0 {:.2f} rad/s, u0 {:.2f}, w0 {:.2f} m/s",
      rec.scenario, rec.seed, rec.theta0Deg, rec.q0, rec.u0, rec.w0);
  fig.xlabel = "time [s]";
  fig.data["$recovery"] = csv;
  std::string x = fmt::format("$2*{}", in.controlPeriod);
  const std::string& baseline = in.scenarios.baseline;
  // Pitch error, rate, altitude error, dihedral, flapping-frequency offset (the velocities are
  // in the episode table; they are not what the recovery is about).
  for (size_t c : {size_t{0}, size_t{1}, size_t{4}, size_t{5}, size_t{6}}) {
    sim::PlotPanel panel = controllersPanel("$recovery", x, q, c);
    panel.curves.push_back(
        {"$recovery", x, std::to_string(c + 3), baseline, "baseline", "#009E73", false});
    fig.panels.push_back(panel);
  }
  return fig;
}

double orNan(Number v) {
  return v.value_or(std::numeric_limits<double>::quiet_NaN());
}

sim::Figure histogram(const ReportInputs& in) {
  return sim::histogramFigure(fmt::format("{}: returns over reset seeds {}",
                                          sim::envName(in.recipe.env),
                                          in.recipe.reportSeeds.text()),
                              "episode return [-]",
                              {{"teacher", in.teacher.returns},
                               {"student, float", in.studentFloat.returns},
                               {"student, fixed point", in.fixed.returns},
                               {"student, RTL", in.cosim.returns}});
}

sim::Figure coefficients(const ReportInputs& in) {
  // The winner's fit before quantisation is not kept; the law's coefficients are the
  // implemented ones, and report.json's "coefficient" is the law as written.
  std::vector<sim::CoefficientTerm> terms;
  for (const DesignResult::Term& t : in.design.terms)
    terms.push_back({t.monomial, t.coefficient, t.implemented});
  return sim::coefficientFigure("the student's coefficients on the SBQ grid", terms);
}

sim::Figure sweepSbq(const ReportInputs& in) {
  std::vector<std::string> ranges;
  sim::Series ptq{"post-training (PTQ)", {}}, qat{"quantisation-aware (QAT)", {}},
      plain{"unquantised, float", {}};
  for (const SweepRecord::Range& row : in.sweep.sbqRanges) {
    ranges.push_back("[" + row.range + "]");
    ptq.values.push_back(orNan(row.ptq.ret));
    qat.values.push_back(orNan(row.qat.ret));
    plain.values.push_back(orNan(in.sweep.floatReturn));
  }
  return sim::categoryFigure("closed-loop return against the SBQ exponent range",
                             "SBQ exponents [min, max]", "mean return, fixed point [-]", ranges,
                             {ptq, qat, plain});
}

sim::Figure sweepBits(const ReportInputs& in) {
  std::vector<std::string> bits;
  sim::Series ret{"the student", {}};
  for (const SweepRecord::Bits& row : in.sweep.portBits) {
    bits.push_back(std::to_string(row.fracBits));
    ret.values.push_back(orNan(row.ret));
  }
  return sim::categoryFigure("closed-loop return against the port precision",
                             "fraction bits of every port [-]", "mean return, fixed point [-]",
                             bits, {ret});
}

sim::Figure resources(const ReportInputs& in) {
  // Synthesis counts, not placement: the baseline may be too large to place at all.
  auto counts = [](const SynthResult::Counts& c) {
    return std::vector<double>{static_cast<double>(c.dsps), static_cast<double>(c.luts),
                               static_cast<double>(c.ffs), static_cast<double>(c.carries)};
  };
  return sim::barFigure(
      fmt::format("resources after synthesis for {} (log scale)", in.recipe.target), "cells [-]",
      {"DSP blocks", "LUTs", "flip-flops", "carry cells"},
      {{"this design", counts(in.synth.design)}, {"naive baseline", counts(in.synth.baseline)}},
      true);
}

/// Table 6 both ways: each variant's return by the thesis's method (float, its PTQ) and by the
/// corrected one (fixed point).
sim::Figure thesisReturns(const ReportInputs& in) {
  const auto &a = in.thesis.table6.thesis, &b = in.thesis.table6.corrected;
  std::vector<std::string> names;
  sim::Series fl{"its pick, float, seeds " + in.thesis.table6.trials, {}}, ptq{"its pick, PTQ", {}},
      fx{"corrected pick, fixed point, seeds " + in.thesis.table6.reportSeeds, {}};
  for (size_t i = 1; i < a.size() && i < b.size(); ++i) {
    names.push_back(thesisVariantLabel(a[i].policy));
    fl.values.push_back(orNan(a[i].mean));
    ptq.values.push_back(orNan(a[i].ptqMean));
    fx.values.push_back(orNan(b[i].mean));
  }
  return sim::categoryFigure("Table 6: closed-loop return of each variant's pick, both methods",
                             "variant (library, optimizer, QAT)", "mean return [-]", names,
                             {fl, ptq, fx});
}

/// The loop's eigenvalues against the unit circle: the law as written, as implemented and the
/// teacher (where it rests), each a marker.
sim::Figure eigenvalueFigure(const ReportInputs& in) {
  const LoopResult& l = in.loop;
  sim::Figure fig;
  fig.title = fmt::format("{}: the closed loop's eigenvalues about {}", sim::envName(in.recipe.env),
                          l.point);
  fig.xlabel = "Re z [-]";
  fig.width = 1100, fig.panelHeight = 620, fig.equalAxes = true;
  fig.xrange = "[-1.25:1.25]", fig.yrange = "[-1.25:1.25]";
  std::string circle = "x,y\n";
  for (int k = 0; k <= 360; k += 3)
    circle += fmt::format("{:.6f},{:.6f}\n", std::cos(k * M_PI / 180), std::sin(k * M_PI / 180));
  fig.data["$circle"] = circle;
  sim::PlotPanel panel{"Im z [-]", {}};
  panel.curves.push_back({"$circle", "1", "2", "unit circle (|z| = 1)", "", "#999999", true});
  auto add = [&](const std::optional<LoopResult::Loop>& loop, const std::string& name,
                 const char* color, int pointType, double size) {
    if (!loop) return;
    std::string table = "re,im\n";
    for (const auto& z : loop->eigenvalues)
      table += fmt::format("{:.9g},{:.9g}\n", z.re, z.im);
    std::string key = "$eigenvalues" + std::to_string(fig.data.size());
    fig.data[key] = table;
    sim::PlotCurve c{
        key, "1",   "2",   fmt::format("{} (radius {:.4f})", name, loop->spectralRadius),
        "",  color, false, sim::PlotStyle::Points};
    c.pointType = pointType, c.pointSize = size;
    panel.curves.push_back(c);
  };
  add(l.teacher, "teacher", "#000000", 6, 2.4);
  add(l.written, "student as written", "#D55E00", 7, 1.6);
  add(l.implemented, "student in fixed point", "#0072B2", 2, 1.6);
  fig.panels.push_back(panel);
  return fig;
}

/// The hold phase (the last half) of one episode, each controller's signals as deviations from
/// their own mean there: an offset (the teacher's few degrees) would hide a small oscillation.
/// Also returns each controller's means, for the caption.
sim::Figure holdFigure(const ReportInputs& in, std::string& means) {
  sim::EnvId env = in.recipe.env;
  Quantities q = trajectoryQuantities(env);
  std::map<std::string, std::vector<std::vector<double>>> rows; // mode -> rows (step, values)
  std::istringstream text(in.trajectoryCsv);
  std::string line;
  std::getline(text, line); // header
  while (std::getline(text, line)) {
    std::istringstream cells(line);
    std::string mode, cell;
    std::getline(cells, mode, ',');
    std::vector<double> row;
    while (std::getline(cells, cell, ','))
      row.push_back(std::stod(cell));
    rows[mode].push_back(std::move(row));
  }
  std::string table = "mode,t";
  for (const auto& n : q.names)
    table += "," + n;
  table += "\n";
  std::vector<double> largest(q.names.size(), 0.0); // each quantity's largest |deviation|
  for (const char* mode : {"teacher", "rtl"}) {
    auto& r = rows[mode];
    size_t from = r.size() / 2;
    std::vector<double> mean(q.names.size(), 0.0);
    for (size_t i = from; i < r.size(); ++i)
      for (size_t c = 0; c < q.names.size(); ++c)
        mean[c] += r[i][c + 1] / static_cast<double>(r.size() - from);
    means += fmt::format("{}{}: ", means.empty() ? "" : "; ",
                         mode == std::string("rtl") ? "the RTL student" : "the teacher");
    for (size_t c = 0; c < q.names.size(); ++c)
      means += fmt::format("{}{} {:.4g}", c ? ", " : "", q.names[c], mean[c]);
    for (size_t i = from; i < r.size(); ++i) {
      double t = in.controlPeriod > 0 ? r[i][0] * in.controlPeriod : r[i][0];
      table += fmt::format("{},{:.9g}", mode, t);
      for (size_t c = 0; c < q.names.size(); ++c) {
        table += fmt::format(",{:.9g}", r[i][c + 1] - mean[c]);
        largest[c] = std::max(largest[c], std::abs(r[i][c + 1] - mean[c]));
      }
      table += "\n";
    }
  }
  sim::Figure fig;
  fig.title = fmt::format("{}: the hold phase of reset seed {}, about each controller's own mean",
                          sim::envName(env), in.recipe.reportSeeds.first);
  fig.xlabel = in.controlPeriod > 0 ? "time [s]" : "control step [-]";
  fig.data["$hold"] = table;
  std::vector<std::string> still;
  for (size_t c = 0; c < q.names.size(); ++c) {
    if (largest[c] < 1e-9) { // both hold it to rounding: a panel of nothing
      still.push_back(q.names[c]);
      continue;
    }
    sim::PlotPanel panel{sim::quantityLabel(q.names[c] + " - mean", q.units[c]), {}};
    std::string y = std::to_string(c + 3);
    panel.curves.push_back({"$hold", "2", y, "teacher", "teacher", "#000000", false});
    panel.curves.push_back({"$hold", "2", y, "student, RTL", "rtl", "#0072B2", false});
    fig.panels.push_back(panel);
  }
  if (!still.empty())
    means += fmt::format("; not drawn, constant to 1e-9 for both: {}", fmt::join(still, ", "));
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
  draw("histogram", histogram(in),
       "How the returns spread: the four controllers over the same reset seeds.");
  draw("coefficients", coefficients(in),
       "Each coefficient as log2 of its magnitude: integer lines are the powers of two of the SBQ "
       "grid; the colour gives the sign.");
  draw("sweep_sbq", sweepSbq(in),
       "Where quantisation breaks the student: the winner's recipe at other SBQ exponent "
       "ranges.");
  draw("sweep_bits", sweepBits(in),
       "The winner at other port precisions (fraction bits of the inputs and the output).");
  draw("resources", resources(in), "The design's resources beside the naive baseline's.");
  draw("trajectory", trajectoryFigure(in),
       "One episode from the same reset: the teacher, the student in floating point (dashed) and "
       "the student's Verilog (RTL), states and actions.");
  if (in.loop.written) {
    draw("eigenvalues", eigenvalueFigure(in),
         fmt::format("The linearised closed loop's eigenvalues about {}, where each controller "
                     "rests: inside the unit circle the loop settles, on it the loop never does.",
                     in.loop.point));
    std::string means;
    sim::Figure hold = holdFigure(in, means);
    draw("hold", hold,
         fmt::format("The last half of one episode, the teacher beside the student's Verilog, each "
                     "signal less its own mean over that half ({}).",
                     means));
  }
  fs::path recovery = fs::path(in.runDir) / "scenarios" / "recovery.csv";
  if (const auto& rec = in.scenarios.recovery; rec && fs::exists(recovery) && in.controlPeriod > 0)
    draw("recovery", recoveryFigure(in, *rec, readFile(recovery)),
         fmt::format("A hard start of {}: the teacher, the student as written (dashed) and as "
                     "Verilog (RTL), and the {}{}.",
                     rec->scenario, in.scenarios.baseline,
                     rec->baselineSuccess ? "" : ", which loses the vehicle from this start"));
  if (in.thesis.tables)
    draw("thesis", thesisReturns(in),
         "The thesis's Table 6 both ways: its picks as it ran them (unquantised) and rounded to "
         "SBQ, and the corrected picks in fixed point (the RTL's numbers).");
  return figs;
}

} // namespace shiftlaw::pipeline
