// The report's "At the operating point" section (pipeline/report.h): what a control engineer
// reads before flying the student. The linearised loop where each controller rests (analyze
// stage), beside the teacher's, and the hold over the last half of every reported episode.
#include "pipeline/report.h"
#include "pipeline/report_format.h"
#include "sim/plants/registry.h"

#include <fmt/format.h>

#include <cmath>

namespace shiftlaw::pipeline {

namespace {

std::string gainMarginText(const LoopResult::Loop& l) {
  if (!l.stable) return "-";
  std::string down = l.gainMarginDown ? fmt::format("x{:.3g}", *l.gainMarginDown) : "x0";
  std::string up = l.gainMarginUp ? fmt::format("x{:.3g}", *l.gainMarginUp) : "beyond x1000";
  return down + " .. " + up;
}

std::string delayMarginText(const LoopResult::Loop& l) {
  if (l.delayMarginSteps < 0) return "-";
  std::string steps = fmt::format("{}{}", l.delayMarginUnbounded ? ">= " : "", l.delayMarginSteps);
  return l.delayMarginMs ? fmt::format("{} ({:g} ms)", steps, *l.delayMarginMs) : steps;
}

std::string gainText(const LoopResult& r, const LoopResult::Loop& l) {
  std::string s;
  for (size_t a = 0; a < l.gain.size(); ++a)
    for (size_t i = 0; i < l.gain[a].size(); ++i)
      if (std::abs(l.gain[a][i]) > 1e-9)
        s += fmt::format("{}d {}/d {} {:.4g}", s.empty() ? "" : ", ", r.actions[a], r.states[i],
                         l.gain[a][i]);
  return s.empty() ? "0" : s;
}

void loopTable(Document& doc, const ReportInputs& in) {
  const LoopResult& r = in.loop;
  Table t;
  t.header = {"controller",      "rests at",    "local gains",
              "spectral radius", "gain margin", "delay margin [steps]"};
  t.numeric = {false, false, false, true, false, true};
  auto row = [&](const std::string& name, const std::optional<LoopResult::Loop>& l) {
    if (!l) return;
    std::string rest = l->restsAtPoint   ? r.point
                       : l->rest.empty() ? "nowhere near (figures at the point itself)"
                                         : l->rest;
    t.rows.push_back({name, rest, gainText(r, *l),
                      fmt::format("{:.4f}{}", l->spectralRadius, l->stable ? "" : " (not stable)"),
                      gainMarginText(*l), delayMarginText(*l)});
  };
  row("teacher (" + in.train.teacher + ")", r.teacher);
  row("student as written", r.written);
  row("student in fixed point (as the hardware holds it)", r.implemented);
  t.caption = fmt::format(
      "The loop linearised where each controller comes to rest near {} (the plant's step in "
      "double, the law through the plant's observation; docs/analysis.md). Spectral radius: "
      "the factor a deviation shrinks by each control step ({} s); below 1 the loop settles. "
      "Gain margin: the factors on the law's output between which it stays stable. Delay margin: "
      "the longest command delay it stays stable with{}.",
      r.point, r.controlPeriod,
      r.commandDelay ? fmt::format(", the plant's own {} steps included", r.commandDelay) : "");
  doc.table(t);
  if (r.implemented && !r.implemented->roundingBound.empty()) {
    std::string moves;
    for (size_t i = 0; i < r.states.size() && i < r.implemented->roundingBound.size(); ++i) {
      const Number& b = r.implemented->roundingBound[i];
      moves +=
          fmt::format("{}{} by {}", moves.empty() ? "" : ", ", r.states[i],
                      b ? fmt::format("{:.3g} {}", *b, r.stateUnits[i]) : "an unbounded amount");
    }
    doc.paragraph(fmt::format(
        "What the hardware's rounding alone can do: with the proven error bound on the output at "
        "every step, forever, and signed the worst way, the loop moves {} at most from where it "
        "rests (the l1 norm of its impulse response times the bound).",
        moves));
  }
  if (const std::optional<LoopResult::Population>& p = r.population) {
    std::string baseline =
        p->baselineUnstable ? fmt::format(" ({}: {}, worst radius {:.4f})", in.recipe.baselineName,
                                          *p->baselineUnstable, p->baselineWorstRadius.value_or(0))
                            : "";
    doc.paragraph(fmt::format(
        "Beyond the nominal vehicle: each of the {} vehicles of seeds {} perturbed by {:g} "
        "(every physical parameter its own U(1 - {:g}, 1 + {:g})), with {} steps ({:g} ms) of "
        "command delay, linearised at its own {}. The fixed-point student's loop is not stable "
        "on {} of them, worst spectral radius {:.4f}{}. Such a vehicle is one a perturbed "
        "scenario's episode loses to a limit cycle or a fall; the search scores each as a fall "
        "(docs/analysis.md, \"Perturbed vehicles\").",
        p->vehicles, p->seeds, p->perturb, p->perturb, p->perturb, p->delaySteps, p->delayMs,
        r.point, p->unstable, p->worstRadius, baseline));
  }
}

void holdTable(Document& doc, const ReportInputs& in) {
  const std::optional<EpisodesResult::Hold>& spec = in.cosim.hold;
  if (!spec) return;
  // Angles read better in degrees.
  const bool angle = spec->unit == "rad";
  const double scale = angle ? 180 / M_PI : 1;
  const std::string unit = angle ? "deg" : spec->unit;
  std::vector<std::string> actions = sim::actionNames(in.recipe.env),
                           actionUnits = sim::actionUnits(in.recipe.env);
  Table t;
  t.header = {"controller", "holds", "limit cycles",
              fmt::format("{} peak to peak, median [{}]", spec->signal, unit)};
  for (size_t a = 0; a < spec->medianActionStep.size() && a < actions.size(); ++a)
    t.header.push_back(fmt::format("mean |d {}| a step, median [{}]", actions[a], actionUnits[a]));
  t.numeric = std::vector<bool>(t.header.size(), true);
  t.numeric[0] = false;
  auto row = [&](const std::string& name, const EpisodesResult& e) {
    if (!e.hold) return;
    Number p2p = e.hold->medianPeakToPeak;
    if (p2p) *p2p *= scale;
    std::vector<Text> r{name, percent(e.hold->fraction), std::to_string(e.hold->limitCycles),
                        scientific(p2p)};
    for (size_t a = 0; a < e.hold->medianActionStep.size() && 4 + a < t.header.size(); ++a)
      r.push_back(scientific(e.hold->medianActionStep[a]));
    t.rows.push_back(r);
  };
  row("teacher (" + in.train.teacher + ")", in.teacher);
  row("student, floating point", in.studentFloat);
  row("student, fixed point", in.fixed);
  row("student, RTL", in.cosim);
  std::string steps;
  for (size_t a = 0; a < spec->toleranceActionStep.size() && a < actions.size(); ++a)
    if (spec->toleranceActionStep[a] > 0)
      steps += fmt::format(" and {} moving at most {:.3g} {} a step on average", actions[a],
                           spec->toleranceActionStep[a], actionUnits[a]);
  t.caption = fmt::format(
      "Over the last half of each episode on seeds {}: an episode holds when it runs its full "
      "length with {} within {:.3g} {} peak to peak{}. A limit cycle is a sustained oscillation "
      "(above that tolerance, not decaying, two periods or more, repeating itself); rounding's "
      "own dither below the tolerance is not one.",
      in.recipe.reportSeeds.text(), spec->signal, spec->tolerancePeakToPeak * scale, unit, steps);
  doc.table(t);
}

} // namespace

void operatingPointSection(Document& doc, const ReportInputs& in,
                           const std::map<std::string, ReportFigure>& figs) {
  doc.heading(2, "At the operating point");
  if (!in.loop.whyNone.empty()) {
    doc.paragraph(fmt::format("No linear analysis for {}: {}.", in.loop.plant, in.loop.whyNone));
    return;
  }
  loopTable(doc, in);
  holdTable(doc, in);
  for (const char* key : {"eigenvalues", "hold"})
    if (figs.count(key)) doc.image(figs.at(key).file, figs.at(key).caption);
}

} // namespace shiftlaw::pipeline
