// The analyze stage: the student's closed loop about the plant's operating point
// (sim/analysis), as written and as the hardware implements it (with the proven rounding
// bound), beside the teacher's, on the plant every reported number is on.
#include "pipeline/stages.h"
#include "sim/analysis/loop_analysis.h"
#include "sim/rtl/design_dir.h"
#include "support/atomic_file.h"
#include "trainer/rl/evaluate.h"

#include <fmt/format.h>

#include <filesystem>

namespace shiftlaw::pipeline {

namespace fs = std::filesystem;

Facts runAnalyze(const StageContext& c) {
  const Recipe& r = c.recipe;
  sim::DesignFiles design = sim::readDesignDir(c.input("compile"));
  std::vector<double> bound = design.report.value("error_bound_per_output", std::vector<double>{});
  sim::LoopAnalysis a = sim::analyzeLoop(r.env, r.plant, design.law, bound);
  rl::Policy teacher = rl::Policy::load(c.input("train", "best"));
  a.teacher = sim::withPlant(r.env, r.plant, [&](auto p) {
    return sim::controllerFigures(p, rl::observationController(teacher));
  });
  writeFileAtomic((fs::path(c.work) / "analysis.json").string(),
                  sim::loopAnalysisJson(a).dump(2) + "\n");
  writeFileAtomic((fs::path(c.work) / "analysis.txt").string(), sim::loopAnalysisText(a));
  Facts f;
  if (!a.none.empty()) {
    f["none"] = a.none;
    return f;
  }
  f["spectral_radius"] = a.written.spectralRadius;
  f["fixed_spectral_radius"] = a.implemented.spectralRadius;
  if (a.teacher) f["teacher_spectral_radius"] = a.teacher->spectralRadius;
  f["delay_margin_steps"] = a.implemented.margins.delaySteps;
  f["point"] = a.point;
  return f;
}

namespace {

Json analyzeOptions(const Recipe& r) {
  return plantOptions(r);
}

std::string analyzeSummary(const Facts& f) {
  if (f.contains("none")) return "no linear analysis: " + f.value("none", "");
  std::string teacher =
      f.contains("teacher_spectral_radius")
          ? fmt::format(" (teacher {:.4f})", f.value("teacher_spectral_radius", 0.0))
          : "";
  return fmt::format("about {}: spectral radius {:.4f} fixed point{}, delay margin {} steps",
                     f.value("point", ""), f.value("fixed_spectral_radius", 0.0), teacher,
                     f.value("delay_margin_steps", -1));
}

} // namespace

const StageSpec& analyzeStage() {
  static const StageSpec s{
      "analyze",      {"train", "compile"}, "linearising the loop about the operating point",
      analyzeOptions, runAnalyze,           analyzeSummary};
  return s;
}

} // namespace shiftlaw::pipeline
