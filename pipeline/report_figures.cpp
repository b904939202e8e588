// The report's figures, drawn with sim/plot.h from the stages' files (pipeline/report.h).
#include "pipeline/report.h"
#include "sim/plants/registry.h"
#include "sim/plot.h"
#include "support/diagnostics.h"

#include <fmt/format.h>

#include <filesystem>
#include <limits>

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
