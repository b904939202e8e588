// The report's text: sections, tables and where the figures go (pipeline/report.h).
#include "pipeline/report.h"
#include "pipeline/report_format.h"

#include <fmt/format.h>

#include <cmath>
#include <sstream>

namespace shiftlaw::pipeline {

namespace {

/// The law's equations: the lines that assign an output, without comments.
std::string equations(const std::string& law) {
  std::istringstream in(law);
  std::string line, out;
  while (std::getline(in, line)) {
    std::string body = line.substr(0, line.find('#'));
    if (body.find('=') != std::string::npos && body.rfind("let", 0) != 0) out += body + "\n";
  }
  return out;
}

void controllers(Document& doc, const ReportInputs& in) {
  Table t;
  t.header = {"controller", "mean", "std", "median", "worst", "best"};
  bool delfly = in.cosim.successRate.has_value();
  if (delfly) t.header.insert(t.header.end(), {"success", "settling (median) [s]"});
  t.numeric = std::vector<bool>(t.header.size(), true);
  t.numeric[0] = false;
  const EpisodesResult* all[] = {&in.teacher, &in.studentFloat, &in.fixed, &in.cosim};
  std::vector<int> digits;
  for (double EpisodesResult::*field :
       {&EpisodesResult::mean, &EpisodesResult::std, &EpisodesResult::median, &EpisodesResult::min,
        &EpisodesResult::max}) {
    std::vector<Number> column;
    for (const EpisodesResult* e : all)
      column.push_back(Number(e->*field));
    digits.push_back(columnDigits(column));
  }
  auto row = [&](const std::string& name, const EpisodesResult& e) {
    std::vector<Text> r{name,
                        cell(e.mean, digits[0]),
                        cell(e.std, digits[1]),
                        cell(e.median, digits[2]),
                        cell(e.min, digits[3]),
                        cell(e.max, digits[4])};
    if (delfly) {
      r.push_back(percent(e.successRate));
      r.push_back(cell(e.settlingTimeMedian, 3));
    }
    t.rows.push_back(r);
  };
  row("teacher (" + in.train.teacher + ", neural network)", in.teacher);
  row("student, floating point (the law as written)", in.studentFloat);
  row("student, fixed point (bit-exact model)", in.fixed);
  row("student, RTL (Verilator co-simulation)", in.cosim);
  t.caption =
      fmt::format("Return over reset seeds {} (one episode each). The RTL column is the "
                  "Verilog itself in the loop; its returns {} the fixed-point model's, "
                  "episode by episode.",
                  in.recipe.reportSeeds.text(), in.cosim.rtlEqualsFixed ? "equal" : "DIFFER from");
  doc.table(t);
}

void lawSection(Document& doc, const ReportInputs& in) {
  doc.heading(2, "The student law");
  doc.paragraph(fmt::format("Distilled from the teacher's episodes by the candidate search "
                            "(below), with coefficients quantised to `{}` (sparse bit "
                            "quantisation: each a sum of at most two signed powers of two, so "
                            "every constant multiply is shifts and an add).",
                            in.recipe.quant));
  doc.code(equations(in.law));
  Table t;
  t.header = {"output", "term", "coefficient", "as signed powers of two", "shift-adds"};
  t.numeric = {false, false, true, false, true};
  for (const DesignResult::Term& term : in.design.terms) {
    double v = term.implemented;
    if (v == 0) continue;
    t.rows.push_back({term.output, "`" + term.monomial + "`", fmt::format("{:g}", v),
                      "`" + signedDigitForm(v) + "`", std::to_string(term.signedDigits)});
  }
  t.caption = "Each coefficient as the compiler implements it (report.json's terms).";
  doc.table(t);
}

void distillSection(Document& doc, const ReportInputs& in,
                    const std::map<std::string, ReportFigure>& figs) {
  doc.heading(2, "Distillation");
  const std::vector<CandidatesResult::Candidate>& cs = in.candidates.candidates;
  int failed = 0;
  for (const auto& c : cs)
    failed += !c.ok;
  int rejected = 0;
  for (const auto& c : cs)
    rejected += !c.ok && c.ret.has_value();
  std::string limits;
  if (in.recipe.stability.maxSpectralRadius > 0)
    limits += fmt::format(" a linearised spectral radius above {:g}",
                          in.recipe.stability.maxSpectralRadius);
  if (in.recipe.stability.minDelaySteps > 0)
    limits += fmt::format("{} instability with a {}-step delay", limits.empty() ? "" : " or",
                          in.recipe.stability.minDelaySteps);
  std::string score = in.recipe.chatterWeight > 0
                          ? fmt::format("score (the return less {:g} x the mean |du| a step over "
                                        "each episode's last half)",
                                        in.recipe.chatterWeight)
                          : "return";
  doc.paragraph(fmt::format(
      "{} candidates tried ({} grid: libraries x thresholds x normalisation x QAT, the best {} "
      "then refined in closed loop on seeds {}); {} could not be used (too many terms, no "
      "compile{}). Each is ranked by the closed-loop {} of its quantised law in bit-exact fixed "
      "point on seeds {}, which the report seeds never overlap; ties go to fewer terms, then to "
      "fewer DSP multiplies.{}",
      cs.size(), in.recipe.grid, in.recipe.refineTop, in.recipe.refineSeeds.text(), failed,
      limits.empty() ? "" : fmt::format(", or{}: {} of them", limits, rejected), score,
      in.recipe.rankSeeds.text(),
      limits.empty() ? ""
                     : " The refinement never tries a law outside those limits, so a fit that is "
                       "marginal at the operating point is tuned into one that is not."));
  Table t;
  t.header = {"rank",
              "library",
              "threshold",
              "normalised",
              "QAT",
              "refined",
              "terms",
              "multiplies",
              "fit MSE",
              "spectral radius (fixed point)",
              "score (ranking seeds)"};
  t.numeric = {true, false, true, false, false, false, true, true, true, true, true};
  size_t shown = std::min<size_t>(cs.size(), 15);
  for (size_t i = 0; i < shown; ++i) {
    const CandidatesResult::Candidate& c = cs[i];
    std::string result = c.ok    ? cell(c.ret)
                         : c.ret ? cell(c.ret) + "; " + c.error.substr(0, 60)
                                 : c.error.substr(0, 40);
    t.rows.push_back({std::to_string(i + 1), c.library, fmt::format("{:.3g}", c.threshold),
                      yesNo(c.normalizeColumns), yesNo(c.qat), yesNo(c.refined),
                      std::to_string(c.terms), c.ret ? std::to_string(c.multiplies) : "-",
                      fmt::format("{:.4g}", c.mse), fixedDigits(c.fixedSpectralRadius, 4), result});
  }
  t.caption =
      fmt::format("The {} best of {} (all of them: distill/candidates.md).", shown, cs.size());
  doc.table(t);
  const CandidatesResult::Candidate& w = cs.at(0);
  std::string why = fmt::format(
      "The winner ({} terms, {} DSP multiplies{}) has the best quantised closed-loop score, "
      "{:.1f}.",
      w.terms, w.multiplies, w.refined ? ", refined in closed loop" : "", w.ret.value_or(NAN));
  if (cs.size() > 1 && cs[1].ok)
    why += fmt::format(" The runner-up ({} terms{}) scores {:.1f}.", cs[1].terms,
                       cs[1].refined ? ", refined" : "", cs[1].ret.value_or(NAN));
  doc.paragraph(why);
  if (figs.count("coefficients"))
    doc.image(figs.at("coefficients").file, figs.at("coefficients").caption);
}

void sweepSection(Document& doc, const ReportInputs& in,
                  const std::map<std::string, ReportFigure>& figs) {
  doc.heading(2, "Quantisation");
  const SweepRecord& s = in.sweep;
  doc.paragraph(fmt::format(
      "The winner's recipe ({}, threshold {:.3g}{}) fitted again at other SBQ exponent ranges, "
      "post-training (PTQ: fit, then quantise) and quantisation-aware (QAT: quantise, freeze, "
      "refit the rest), and the winner compiled at other port precisions. Returns in bit-exact "
      "fixed point over seeds {}; the same recipe unquantised scores {} in floating point.",
      s.library, s.threshold,
      s.refined ? fmt::format(", refined with {} evaluations", s.refineEvaluations)
      : s.winnerRefined
          ? "; the refits are the fit alone, not refined in closed loop as the winner was"
          : "",
      s.seeds, cell(s.floatReturn)));
  // A plant with a success rate (the DelFly) gets it beside each return.
  bool success = s.floatSuccess.has_value();
  Table t;
  t.header = {"SBQ exponents", "PTQ terms", "PTQ return", "QAT terms", "QAT return"};
  if (success)
    t.header = {"SBQ exponents", "PTQ terms",  "PTQ return", "PTQ success",
                "QAT terms",     "QAT return", "QAT success"};
  t.numeric = std::vector<bool>(t.header.size(), true);
  t.numeric[0] = false;
  for (const SweepRecord::Range& row : s.sbqRanges) {
    std::vector<std::string> cells{"[" + row.range + "]"};
    for (const SweepRecord::Point* p : {&row.ptq, &row.qat}) {
      cells.push_back(cell(p->terms, 0));
      cells.push_back(cell(p->ret));
      if (success) cells.push_back(percent(p->success));
    }
    t.rows.push_back(cells);
  }
  doc.table(t);
  if (figs.count("sweep_sbq")) doc.image(figs.at("sweep_sbq").file, figs.at("sweep_sbq").caption);
  Table b;
  b.header = {"port fraction bits", "return"};
  if (success) b.header.push_back("success");
  b.numeric = std::vector<bool>(b.header.size(), true);
  for (const SweepRecord::Bits& row : s.portBits) {
    b.rows.push_back({std::to_string(row.fracBits), cell(row.ret)});
    if (success) b.rows.back().push_back(percent(row.success));
  }
  b.caption = "'-': the port cannot hold the input range at that precision in 16 bits.";
  doc.table(b);
  if (figs.count("sweep_bits"))
    doc.image(figs.at("sweep_bits").file, figs.at("sweep_bits").caption);
}

void hardwareSection(Document& doc, const ReportInputs& in, const RunSummary& s,
                     const std::map<std::string, ReportFigure>& figs) {
  doc.heading(2, "Hardware");
  const SynthResult::Counts& syn = in.synth.design;
  const SynthResult::Counts& base = in.synth.baseline;
  doc.paragraph(
      syn.placed
          ? fmt::format("The student compiled for `{}` (compile/), synthesised by yosys and "
                        "placed by nextpnr ({} placements, median Fmax), beside a naive "
                        "baseline of the same law: {}.",
                        in.recipe.target, in.recipe.synthSeeds, base.style)
          : fmt::format("The student compiled for `{}` (compile/) and synthesised by yosys, "
                        "not placed (shiftlaw places the iCE40 UltraPlus only, so there is no "
                        "Fmax and the sizes are the synthesised netlist's), beside a naive "
                        "baseline of the same law: {}.",
                        in.recipe.target, base.style));
  Table t;
  t.header = {"", "this design", "naive baseline"};
  t.numeric = {false, true, true};
  t.rows.push_back({"DSP blocks", std::to_string(syn.dsps), std::to_string(base.dsps)});
  auto placedCells = [](const SynthResult::Counts& c) {
    return c.placedLogicCells ? std::to_string(*c.placedLogicCells) : std::string("not placed");
  };
  t.rows.push_back({"logic cells (placed)", placedCells(syn), placedCells(base)});
  t.rows.push_back({"LUTs", std::to_string(syn.luts), std::to_string(base.luts)});
  t.rows.push_back({"flip-flops", std::to_string(syn.ffs), std::to_string(base.ffs)});
  t.rows.push_back({"carry cells", std::to_string(syn.cellsOfType("SB_CARRY")),
                    std::to_string(base.cellsOfType("SB_CARRY"))});
  auto fits = [](const std::optional<bool>& f) {
    return f ? yesNo(*f) : std::string("no part (a family)");
  };
  t.rows.push_back({"fits the device", fits(syn.fits), fits(base.fits)});
  t.rows.push_back({"Fmax [MHz]", cell(s.fmaxMhz), cell(base.fmaxMhz)});
  t.rows.push_back({"latency [cycles]", std::to_string(s.latencyCycles), "-"});
  t.rows.push_back({"latency at Fmax [us]", cell(s.latencyUsAtFmax, 3), "-"});
  if (s.controlPeriodS && s.latencyUsAtFmax) {
    // The run's control rate; the DelFly's flight code also runs at 500 Hz, so both are shown.
    double latency = *s.latencyUsAtFmax * 1e-6;
    double hz = 1 / *s.controlPeriodS;
    std::vector<double> rates{hz};
    if (in.recipe.env == sim::EnvId::DelFly)
      for (double other : {200.0, 500.0})
        if (std::abs(other - hz) > 1e-9) rates.push_back(other);
    for (double rate : rates)
      t.rows.push_back({fmt::format("latency / control period at {:g} Hz", rate),
                        fmt::format("{:.2g} %", 100 * latency * rate), "-"});
  }
  t.rows.push_back({"error_bound (proven)", scientific(s.errorBound), "-"});
  t.rows.push_back({"worst error found by verify", scientific(s.maxObservedError), "-"});
  t.rows.push_back({"coeff_error (proven)", scientific(in.design.coeffError), "-"});
  // Gappa's bound: a proof of the bound that shares no code with the compiler's analysis.
  if (const auto& g = in.verify.certificate)
    t.rows.push_back(
        {"error bound Gappa proves (independent)",
         g->proved ? fmt::format("{} (error_bound proved)", scientific(g->gappaBound))
                   : fmt::format("{} ({:.2f}x error_bound)", scientific(g->gappaBound), g->ratio),
         "-"});
  std::string netlist;
  if (const auto& n = in.verify.netlist; n && n->simulated)
    netlist = fmt::format(" The netlist yosys synthesises for the {} ({}), simulated with "
                          "yosys's own models of its cells, matched on the same vectors.",
                          n->target, n->cells);
  else if (n)
    netlist = fmt::format(" The {} netlist was not simulated: yosys has no model of {}.", n->target,
                          fmt::join(n->unmodelled, ", "));
  t.caption =
      fmt::format("verify checked {} input vectors (box corners and random) bit for bit: "
                  "RTL == C model == interpreter, and every error within error_bound; "
                  "then searched {} more inputs for the worst error{}.{}",
                  in.verify.vectors, in.verify.searchEvaluations,
                  in.verify.witness.empty() ? "" : " (at " + in.verify.witness + ")", netlist);
  doc.table(t);
  if (figs.count("resources")) doc.image(figs.at("resources").file, figs.at("resources").caption);
}

void teacherSection(Document& doc, const ReportInputs& in,
                    const std::map<std::string, ReportFigure>& figs) {
  doc.heading(2, "The teacher");
  Table t;
  t.header = {"run", "algorithm", "steps", "seconds", "selection mean", "selection std"};
  t.numeric = {false, false, true, true, true, true};
  for (const TrainResult::Run& r : in.train.runs)
    t.rows.push_back({r.name, r.algo, std::to_string(r.steps), cell(r.seconds),
                      r.diverged ? "diverged" : cell(r.selectMean), cell(r.selectStd)});
  t.caption = fmt::format("Hyperparameters: the trainer's `{}` preset (the run's preset is `{}`); "
                          "runs ranked on seeds {} (the thesis used 10 episodes).",
                          in.train.preset, in.recipe.preset, in.train.selectSeeds);
  doc.table(t);
  if (figs.count("curves")) doc.image(figs.at("curves").file, figs.at("curves").caption);
}

void timingSection(Document& doc, const ReportInputs& in) {
  doc.heading(2, "How it was made");
  double total = 0;
  for (const auto& [stage, seconds] : in.stageSeconds)
    total += seconds;
  Table t;
  t.header = {"stage", "seconds", "share"};
  t.numeric = {false, true, true};
  for (const auto& [stage, seconds] : in.stageSeconds)
    t.rows.push_back({stage, seconds < 0.005 ? "< 0.01" : cell(seconds, seconds < 1 ? 2 : 1),
                      fmt::format("{:.0f} %", 100 * seconds / std::max(total, 1e-9))});
  t.caption = "Wall time of each stage when it last ran (this machine); cached stages keep "
              "their time.";
  doc.table(t);
  doc.paragraph("The same results again, or any stage redone (docs/tutorial.md):");
  doc.code(fmt::format("shiftlaw run --env {} --preset {} --target {} --out {}\n"
                       "shiftlaw run ... --force distill    # redo one stage and what follows\n",
                       sim::envName(in.recipe.env), in.recipe.preset, in.recipe.target, in.runDir));
}

} // namespace

Document buildReport(const ReportInputs& in, const RunSummary& s,
                     const std::map<std::string, ReportFigure>& figs) {
  Document doc;
  doc.heading(1, fmt::format("shiftlaw run: {}, preset {}, {}", sim::envName(in.recipe.env),
                             in.recipe.preset, in.recipe.target));
  doc.paragraph(s.verdict);
  doc.heading(2, "Closed loop");
  controllers(doc, in);
  for (const char* key : {"histogram", "trajectory"})
    if (figs.count(key)) doc.image(figs.at(key).file, figs.at(key).caption);
  operatingPointSection(doc, in, figs);
  scenariosSection(doc, in.scenarios, figs);
  lawSection(doc, in);
  distillSection(doc, in, figs);
  sweepSection(doc, in, figs);
  hardwareSection(doc, in, s, figs);
  teacherSection(doc, in, figs);
  thesisSection(doc, in.thesis, s, figs);
  timingSection(doc, in);
  return doc;
}

} // namespace shiftlaw::pipeline
