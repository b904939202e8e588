// The report stage's data: what it reads from the stages, summary.json, the verdict, and the
// stage itself (pipeline/report.h).
#include "pipeline/report.h"

#include "compiler/law/coefficients.h"
#include "pipeline/stage_cache.h"
#include "pipeline/stages.h"
#include "sim/plant_setup.h"
#include "support/atomic_file.h"
#include "support/diagnostics.h"
#include "support/progress.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

namespace shiftlaw::pipeline {

namespace fs = std::filesystem;

namespace {

/// The trajectory CSVs of eval (teacher) and cosim (rtl, float) as one table: same columns.
std::string joinCsv(const std::string& a, const std::string& b) {
  size_t body = b.find('\n');
  return a + (body == std::string::npos ? "" : b.substr(body + 1));
}

} // namespace

ReportInputs loadReportInputs(const Recipe& recipe, const std::string& runDir) {
  ReportInputs in;
  in.recipe = recipe;
  in.runDir = runDir;
  auto file = [&](const char* stage, const char* name) {
    return (fs::path(runDir) / stage / name).string();
  };
  in.train = readStageResult<TrainResult>(file("train", "results.json"));
  in.candidates = readStageResult<CandidatesResult>(file("distill", "candidates.json"));
  in.design = readStageResult<DesignResult>(file("compile", "report.json"));
  in.verify = readStageResult<VerifyRecord>(file("verify", "verify.json"));
  in.synth = readStageResult<SynthResult>(file("synth", "synth.json"));
  in.cosim = readStageResult<EpisodesResult>(file("cosim", "cosim.json"));
  in.fixed = readStageResult<EpisodesResult>(file("cosim", "fixed.json"));
  in.teacher = readStageResult<EpisodesResult>(file("eval", "teacher.json"));
  in.studentFloat = readStageResult<EpisodesResult>(file("eval", "student_float.json"));
  in.sweep = readStageResult<SweepRecord>(file("sweep", "sweep.json"));
  in.thesis = readStageResult<ThesisResult>(file("thesis", "thesis.json"));
  in.scenarios = readStageResult<ScenariosResult>(file("scenarios", "scenarios.json"));
  in.loop = readStageResult<LoopResult>(file("analyze", "analysis.json"));
  in.law = readFile(file("distill", "student.law"));
  in.trajectoryCsv = joinCsv(readFile(file("eval", "teacher_trajectory.csv")),
                             readFile(file("cosim", "trajectory.csv")));
  in.controlPeriod = sim::withPlant(recipe.env, recipe.plant,
                                    [](auto plant) { return sim::controlPeriod(plant); });
  for (const std::string& stage : stageNames()) {
    if (stage == "report") continue; // still running
    if (auto seconds = recordedSeconds(runDir, stage))
      in.stageSeconds.emplace_back(stage, *seconds);
  }
  return in;
}

std::string signedDigitForm(double value) {
  if (value == 0) return "0";
  mpq_class q(value); // a dyadic double converts exactly
  std::string out;
  for (const SignedDigit& digit : csdDigits(q)) {
    std::string power = fmt::format("2^{}", digit.exponent);
    if (out.empty())
      out = (digit.sign < 0 ? "-" : "") + power;
    else
      out += (digit.sign < 0 ? " - " : " + ") + power;
  }
  return out;
}

RunSummary buildSummary(const ReportInputs& in) {
  const Recipe& r = in.recipe;
  RunSummary s;
  s.env = sim::envName(r.env);
  s.preset = r.preset;
  s.target = r.target;
  s.reportSeeds = r.reportSeeds.text();
  s.teacherAlgo = in.train.teacherAlgo();
  s.teacherMean = in.teacher.mean;
  s.teacherStd = in.teacher.std;
  s.studentFloatMean = in.studentFloat.mean;
  s.studentFloatStd = in.studentFloat.std;
  s.studentFixedMean = in.fixed.mean;
  s.studentRtlMean = in.cosim.mean;
  s.studentRtlStd = in.cosim.std;
  s.rtlEqualsFixed = in.cosim.rtlEqualsFixed;
  s.rtlMinusTeacher = in.cosim.mean - in.teacher.mean;
  s.terms = in.design.implementedTerms();
  s.coefficients = r.quant;
  const SynthResult::Counts& syn = in.synth.design;
  s.dsp = syn.dsps;
  s.dspAvailable = syn.dspAvailable;
  s.logicCells = syn.logicCells();
  s.luts = syn.luts;
  s.placed = syn.placed;
  s.fits = syn.fits;
  s.ffs = syn.ffs;
  s.fmaxMhz = syn.fmaxMhz;
  s.latencyCycles = in.design.latencyCycles;
  if (syn.fmaxMhz) s.latencyUsAtFmax = in.design.latencyCycles / *syn.fmaxMhz;
  if (in.controlPeriod > 0) s.controlPeriodS = in.controlPeriod;
  s.errorBound = in.design.errorBound;
  s.maxObservedError = in.verify.worstError();
  s.verifiedVectors = in.verify.vectors;
  const SynthResult::Counts& base = in.synth.baseline;
  s.baseline = {base.dsps, base.ffs, base.logicCells(), base.fits};
  if (in.loop.written && in.loop.implemented) {
    const LoopResult::Loop& fixed = *in.loop.implemented;
    RunSummary::Loop l;
    l.point = in.loop.point;
    l.spectralRadius = in.loop.written->spectralRadius;
    l.fixedSpectralRadius = fixed.spectralRadius;
    if (in.loop.teacher) l.teacherSpectralRadius = in.loop.teacher->spectralRadius;
    l.gainMarginDown = fixed.gainMarginDown, l.gainMarginUp = fixed.gainMarginUp;
    l.delayMarginSteps = fixed.delayMarginSteps, l.delayMarginMs = fixed.delayMarginMs;
    if (const auto& p = in.loop.population) {
      l.populationVehicles = p->vehicles, l.populationUnstable = p->unstable;
      l.baselinePopulationUnstable = p->baselineUnstable;
    }
    s.loop = l;
  }
  auto hold = [](const EpisodesResult& e) -> std::optional<RunSummary::Hold> {
    if (!e.hold) return std::nullopt;
    return RunSummary::Hold{e.hold->fraction, e.hold->limitCycles, e.hold->medianPeakToPeak,
                            e.hold->medianActionStep};
  };
  s.rtlHold = hold(in.cosim);
  s.teacherHold = hold(in.teacher);
  s.studentRtlSuccessRate = in.cosim.successRate;
  s.studentRtlSettlingTimeMedian = in.cosim.settlingTimeMedian;
  // The acceptance scenarios (the DelFly's): each one's success for the RTL student and the
  // baseline law, the numbers the verdict quotes.
  if (!in.scenarios.scenarios.empty()) {
    RunSummary::Scenarios table{in.scenarios.baseline, {}};
    for (const ScenariosResult::Scenario& sc : in.scenarios.scenarios) {
      const ScenariosResult::Controller& rtl = sc.controllers.at("rtl");
      const ScenariosResult::Controller& b = sc.controllers.at("baseline");
      table.rows.push_back({sc.name, rtl.successRate, rtl.settlingTimeMedian, b.successRate,
                            b.settlingTimeMedian, rtl.limitCycles, b.limitCycles,
                            sc.rtlEqualsFixed});
    }
    s.scenarios = table;
  }
  if (in.thesis.tables)
    s.thesis =
        RunSummary::Thesis{in.thesis.table3.thesisTeacher, in.thesis.table3.correctedTeacher};
  s.stageSeconds = in.stageSeconds;
  for (const auto& [stage, seconds] : in.stageSeconds)
    s.wallSeconds += seconds;
  return s;
}

std::string verdictText(const RunSummary& s) {
  std::string algo = s.teacherAlgo;
  std::transform(algo.begin(), algo.end(), algo.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::toupper(ch)); });
  std::string run = fmt::format("{} ({} preset, {})", s.env, s.preset, s.target);
  std::string fmax =
      s.fmaxMhz ? fmt::format("Fmax {:.1f} MHz", *s.fmaxMhz) : "no Fmax (not placed)";
  std::string dsp = s.dspAvailable ? fmt::format("{} of {} DSPs", s.dsp, *s.dspAvailable)
                                   : fmt::format("{} DSPs", s.dsp);
  // What every verdict ends with: the hardware.
  std::string size = s.logicCells ? fmt::format("{} logic cells", *s.logicCells)
                                  : fmt::format("{} LUTs (synthesised, not placed)", s.luts);
  std::string hardware =
      fmt::format("on {}, {}, {}, {} cycles of latency.", dsp, size, fmax, s.latencyCycles);
  if (s.scenarios) {
    // A success-rate task (the DelFly): its returns are tiny and say little; quote the success
    // on each acceptance scenario against the baseline's.
    std::string rows;
    bool exact = s.rtlEqualsFixed;
    for (const RunSummary::ScenarioRow& row : s.scenarios->rows) {
      rows += fmt::format("{}{:.1f} % of {} ({} {:.1f} %)", rows.empty() ? "" : ", ",
                          100 * row.rtlSuccessRate.value_or(0), row.name, s.scenarios->baseline,
                          100 * row.baselineSuccessRate.value_or(0));
      exact = exact && row.rtlEqualsFixed;
    }
    return fmt::format("{}: the {}-term {} student of the {} teacher, as RTL, succeeds in {} over "
                       "seeds {}; the RTL equals the fixed-point model {}, {}",
                       run, s.terms, s.coefficients, algo, rows, s.reportSeeds,
                       exact ? "on every step" : "NOT on every step", hardware);
  }
  return fmt::format(
      "{}: the {} teacher scores {:.1f} over seeds {}; its {}-term {} student scores {:.1f} in "
      "floating point and {:.1f} as RTL ({:+.1f} against the teacher; the RTL returns equal the "
      "fixed-point model's {}), {}",
      run, algo, s.teacherMean, s.reportSeeds, s.terms, s.coefficients, s.studentFloatMean,
      s.studentRtlMean, s.rtlMinusTeacher, s.rtlEqualsFixed ? "exactly" : "NOT exactly", hardware);
}

Facts runReport(const StageContext& c) {
  ReportInputs in = loadReportInputs(c.recipe, c.runDir);
  fs::path figures = fs::path(c.work) / "figures";
  fs::create_directories(figures);
  std::map<std::string, ReportFigure> figs = renderReportFigures(in, figures.string());
  RunSummary summary = buildSummary(in);
  summary.verdict = verdictText(summary);
  Document doc = buildReport(in, summary, figs);
  writeFileAtomic((fs::path(c.work) / "summary.json").string(), summary.json().dump(2) + "\n");
  writeFileAtomic((fs::path(c.work) / "report.md").string(), renderMarkdown(doc));
  // Image paths are relative to DIR (where report.md is published), and the work directory
  // is DIR/.work/report: its parent holds "report/figures/..." under the same relative path.
  writeFileAtomic((fs::path(c.work) / "report.html").string(),
                  renderHtml(doc, fs::path(c.work).parent_path().string()));
  Facts f;
  f["figures"] = figs.size();
  f["verdict"] = summary.verdict;
  return f;
}

namespace {

Json reportOptions(const Recipe& r) {
  Json j = plantOptions(r);
  j["preset"] = r.preset;
  j["target"] = r.target;
  j["report_seeds"] = r.reportSeeds.text();
  return j;
}

std::string reportSummary(const Facts& f) {
  return fmt::format("{} figures", f.value("figures", 0));
}

} // namespace

const StageSpec& reportStage() {
  static const StageSpec s{"report",
                           {"train", "distill", "compile", "verify", "synth", "cosim", "eval",
                            "analyze", "scenarios", "sweep", "thesis"},
                           "writing the report",
                           reportOptions,
                           runReport,
                           reportSummary};
  return s;
}

} // namespace shiftlaw::pipeline
