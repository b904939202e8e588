// The report stage: summary.json (DESIGN 1.1's keys and more), report.md and report.html (one
// Document, pipeline/document.h) with the figures of pipeline/report_figures.cpp. Everything is
// read from the finished stages' files (pipeline/stages.h lists them), never recomputed.
#pragma once

#include "pipeline/document.h"
#include "pipeline/recipe.h"
#include "pipeline/stage_results.h"

#include <map>
#include <string>
#include <vector>

namespace shiftlaw::pipeline {

/// The stages' results, as the report reads them.
struct ReportInputs {
  Recipe recipe;
  std::string runDir;
  TrainResult train;
  CandidatesResult candidates;
  DesignResult design;
  VerifyRecord verify;
  SynthResult synth;
  EpisodesResult cosim, fixed, teacher, studentFloat;
  SweepRecord sweep;
  ThesisResult thesis;       ///< no tables unless preset thesis
  ScenariosResult scenarios; ///< no scenarios for most plants
  LoopResult loop;           ///< the analyze stage's (whyNone for plants without an analysis)
  std::string law;           ///< the student's .law text
  std::string trajectoryCsv; ///< teacher, float and RTL, seed reportSeeds.first
  double controlPeriod = 0;  ///< seconds; 0 when the plant has no time scale
  StageSeconds stageSeconds; ///< each finished stage's wall time when it ran
};

ReportInputs loadReportInputs(const Recipe& recipe, const std::string& runDir);

/// A figure of the report: its file under figures/, its caption.
struct ReportFigure {
  std::string file, caption;
};

/// Draws every figure into `figuresDir` (pipeline/report_figures.cpp); keyed by name.
std::map<std::string, ReportFigure> renderReportFigures(const ReportInputs& in,
                                                        const std::string& figuresDir);

/// summary.json's numbers (all but the verdict).
RunSummary buildSummary(const ReportInputs& in);
Document buildReport(const ReportInputs& in, const RunSummary& summary,
                     const std::map<std::string, ReportFigure>& figures);

/// The loop about the operating point beside the teacher's, and the hold quality
/// (pipeline/report_loop.cpp); a sentence for a plant without an analysis.
void operatingPointSection(Document& doc, const ReportInputs& in,
                           const std::map<std::string, ReportFigure>& figures);

/// The thesis's Tables 3, 5 and 6 both ways (pipeline/report_thesis.cpp); nothing unless
/// `thesis` has them.
void thesisSection(Document& doc, const ThesisResult& thesis, const RunSummary& summary,
                   const std::map<std::string, ReportFigure>& figures);

/// Every controller on every scenario, and success against the start (pipeline/
/// report_scenarios.cpp); nothing when the run has no scenarios.
void scenariosSection(Document& doc, const ScenariosResult& scenarios,
                      const std::map<std::string, ReportFigure>& figures);

/// A thesis variant's short label: poly_regular_STLSQ -> "poly STLSQ",
/// hw_hardware_ConstrainedSR3 -> "hw CSR3+QAT" (its "hardware" variants are the QAT ones).
std::string thesisVariantLabel(const std::string& variant);

/// The one-paragraph verdict (also the end of `shiftlaw run`'s output).
std::string verdictText(const RunSummary& summary);

/// "2^7 - 2^3": a dyadic value as its signed powers of two (canonical signed digits).
std::string signedDigitForm(double value);

} // namespace shiftlaw::pipeline
