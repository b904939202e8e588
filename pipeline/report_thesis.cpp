// The report's thesis section (preset thesis): its Tables 3, 5 and 6 by its own method beside
// the corrected method's, from thesis/thesis.json (pipeline/stage_thesis.cpp).
#include "pipeline/report.h"
#include "pipeline/report_format.h"

#include <fmt/format.h>

#include <cmath>

namespace shiftlaw::pipeline {

namespace {

std::string optimizerName(const std::string& v) {
  return v == "csr3" ? "ConstrainedSR3" : "STLSQ";
}

std::string libraryName(const std::string& v) {
  return v.rfind("poly", 0) == 0 ? "Poly" : "HW";
}

void table3(Document& doc, const ThesisResult::Table3& t3) {
  doc.heading(3, "Table 3: choosing the teacher");
  Table t;
  t.header = {"algorithm",      "its pick",        "on its 10 episodes",  "on " + t3.reportSeeds,
              "corrected pick", "on 200 episodes", "on " + t3.reportSeeds};
  t.numeric = {false, false, true, true, false, true, true};
  for (const ThesisResult::TeacherRow& a : t3.thesis) {
    const ThesisResult::TeacherRow* c = nullptr;
    for (const ThesisResult::TeacherRow& b : t3.corrected)
      if (b.algo == a.algo) c = &b;
    t.rows.push_back({a.algo, a.run, plusMinus(a.mean, a.std), plusMinus(a.reportMean, a.reportStd),
                      c ? c->run : "-", c ? plusMinus(c->mean, c->std) : "-",
                      c ? plusMinus(c->reportMean, c->reportStd) : "-"});
  }
  t.caption = fmt::format(
      "Each algorithm's best run of its grid (mean ± std), then the teacher: by the mean of 10 "
      "episodes (seeds {}, the thesis's Algorithm 1) the teacher is **{}**; by 200 selection "
      "episodes (seeds {}), kept apart from the evaluation seeds, it is **{}**. The thesis's "
      "own Table 3: PPO -119.46 ± 74.52, SAC -155.84 ± 50.14, TD3 -155.39 ± 50.22.",
      t3.trials, t3.thesisTeacher, t3.selectSeeds, t3.correctedTeacher);
  doc.table(t);
}

void table5(Document& doc, const ThesisResult::Table5& t5) {
  doc.heading(3, "Table 5: the eight SINDy variants");
  Table t;
  t.header = {"library", "QAT", "optimizer", "MSE", "PTQ-MSE", "nonzero", "params (lowest MSE)"};
  t.numeric = {false, false, false, true, true, true, false};
  for (const ThesisResult::FitRow& r : t5.thesis)
    t.rows.push_back(
        {libraryName(r.library), yesNo(r.qat), optimizerName(r.optimizer), general(r.mse),
         general(r.ptqMse), std::to_string(r.nonzeros),
         r.mse ? r.params : fmt::format("no point fitted ({} of {} failed)", r.failed, r.points)});
  t.caption = fmt::format(
      "The thesis's method: fitted on the teacher's normalised observations, every row of the "
      "data (no held-out episodes), each variant the lowest MSE over its Table 4 grid; PTQ-MSE "
      "rounds that fit to SBQ `{}` (4 integer, 6 fraction bits). Its QAT never ran, so its QAT "
      "rows are its PTQ rows, as in its own table.",
      t5.quant);
  doc.table(t);

  Table c;
  c.header = {"library",
              "QAT",
              "optimizer",
              "terms",
              "multiplies",
              "quantised MSE",
              "closed-loop return (fixed point)",
              "params (best return)"};
  c.numeric = {false, false, false, true, true, true, true, false};
  for (const ThesisResult::PickRow& r : t5.corrected)
    c.rows.push_back({libraryName(r.library), yesNo(r.qat), optimizerName(r.optimizer),
                      std::to_string(r.terms), r.ok ? std::to_string(r.multiplies) : "-",
                      general(r.quantizedMse), fixedDigits(r.rankReturn, 1),
                      r.ok ? r.params : r.error.substr(0, 60)});
  c.caption = fmt::format(
      "The corrected method on the same grids: fitted on the raw observations the hardware "
      "sees, episodes held out, QAT that runs, and each variant's pick the best closed-loop "
      "return of its quantised law in bit-exact fixed point over seeds {}, with no limit on "
      "terms (the thesis had none). ConstrainedSR3 reads Table 4's constraint as a bound on "
      "every coefficient and alpha as its l0 penalty.",
      t5.rankSeeds);
  doc.table(c);
}

void table6(Document& doc, const ThesisResult::Table6& t6, const ThesisResult::Table3& t3,
            const RunSummary& summary) {
  doc.heading(3, "Table 6: the students in closed loop");
  Table t;
  t.header = {"policy",
              "its: float",
              "its: state MSE",
              "its: PTQ",
              "corrected: fixed point",
              "corrected: state MSE"};
  t.numeric = {false, true, true, true, true, true};
  const auto &a = t6.thesis, &b = t6.corrected;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) {
    bool teacher = i == 0;
    auto mse = [&](const ThesisResult::LoopRow& r) {
      return teacher ? std::string("-") : plusMinus(r.stateMse, r.stateMseStd);
    };
    t.rows.push_back({teacher
                          ? fmt::format("teacher ({} / {})", t3.thesisTeacher, t3.correctedTeacher)
                          : thesisVariantLabel(a[i].policy),
                      plusMinus(a[i].mean, a[i].std), mse(a[i]),
                      teacher ? std::string("-") : plusMinus(a[i].ptqMean, a[i].ptqStd),
                      plusMinus(b[i].mean, b[i].std), mse(b[i])});
  }
  t.caption = fmt::format(
      "Its method: its teacher and its picks, unquantised (as its code ran them), over the "
      "rollouts of seeds {}; the PTQ column is the same pick rounded to SBQ, which its "
      "hardware would have run and it never measured. Corrected: the corrected teacher and "
      "picks, quantised, in bit-exact fixed point over seeds {}. State MSE: the mean squared "
      "difference of the observations from the teacher's on the same seed. +QAT marks the "
      "thesis's \"hardware\" variants (poly_hardware_STLSQ is poly STLSQ+QAT). The thesis's own "
      "Table 6: teacher -168.62 ± 109.42; poly -212.42 (STLSQ) and -182.40 (ConstrainedSR3); "
      "HW -1071.93 and -1117.74.",
      t6.trials, t6.reportSeeds);
  doc.table(t);
  doc.paragraph(fmt::format(
      "The student this run compiled (this project's search with closed-loop refinement, "
      "within the part's DSPs) returns {:.1f} as RTL in Verilator co-simulation over the "
      "report's seeds, bit for bit its fixed-point return (see Closed loop).",
      summary.studentRtlMean));
}

/// The best student of each method and what its own method would not have shown: the same
/// pick quantised.
void findings(Document& doc, const ThesisResult::Table6& t6) {
  const auto &a = t6.thesis, &b = t6.corrected;
  auto best = [](const std::vector<ThesisResult::LoopRow>& rows) {
    const ThesisResult::LoopRow* top = nullptr;
    for (size_t i = 1; i < rows.size(); ++i)
      if (rows[i].mean && (!top || *rows[i].mean > *top->mean)) top = &rows[i];
    return top;
  };
  const ThesisResult::LoopRow *its = best(a), *ours = best(b);
  if (!its || !ours) return;
  doc.paragraph(fmt::format(
      "By its method the best student is {} ({}): {:.1f} unquantised over seeds {}, but {} once "
      "its coefficients are rounded to SBQ as its hardware would run them. By the corrected "
      "method the best is {} ({}): {:.1f} quantised, in fixed point, over seeds {} (the teacher: "
      "{:.1f}).",
      thesisVariantLabel(its->policy), its->policy, *its->mean, t6.trials,
      fixedDigits(its->ptqMean, 1), thesisVariantLabel(ours->policy), ours->policy, *ours->mean,
      t6.reportSeeds, b[0].mean.value_or(NAN)));
}

} // namespace

std::string thesisVariantLabel(const std::string& variant) {
  std::string lib = variant.substr(0, variant.find('_'));
  bool qat = variant.find("_hardware_") != std::string::npos;
  bool csr3 = variant.find("ConstrainedSR3") != std::string::npos;
  return fmt::format("{} {}{}", lib, csr3 ? "CSR3" : "STLSQ", qat ? "+QAT" : "");
}

void thesisSection(Document& doc, const ThesisResult& thesis, const RunSummary& summary,
                   const std::map<std::string, ReportFigure>& figs) {
  if (!thesis.tables) return;
  doc.heading(2, "The thesis, side by side");
  doc.paragraph(
      "The seed thesis's Tables 3, 5 and 6 made again from this run's trained grid: first by its "
      "own method (10-episode selection, lowest fit MSE on normalised observations, QAT that "
      "never ran, unquantised closed loop), then by the corrected one (200-episode selection, "
      "held-out episodes, QAT that runs, closed-loop selection of the quantised law, fixed point "
      "equal to the RTL).");
  findings(doc, thesis.table6);
  table3(doc, thesis.table3);
  table5(doc, thesis.table5);
  table6(doc, thesis.table6, thesis.table3, summary);
  if (figs.count("thesis")) doc.image(figs.at("thesis").file, figs.at("thesis").caption);
}

} // namespace shiftlaw::pipeline
