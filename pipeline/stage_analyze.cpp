// The analyze stage: the student's closed loop about the plant's operating point
// (sim/analysis), as written and as the hardware implements it (with the proven rounding
// bound), beside the teacher's, on the plant every reported number is on.
#include "compiler/driver/compile.h"
#include "pipeline/stages.h"
#include "sim/analysis/loop_analysis.h"
#include "sim/analysis/population_stability.h"
#include "sim/rtl/design_dir.h"
#include "support/atomic_file.h"
#include "trainer/rl/evaluate.h"

#include <fmt/format.h>

#include <filesystem>

namespace shiftlaw::pipeline {

namespace fs = std::filesystem;

namespace {

/// The recipe's population on the report seeds' vehicles (those its scenarios fly), for the
/// student as the hardware holds it and for the baseline; null without a population.
Json populationRecord(const Recipe& r, const runtime::ExpandedLaw& student) {
  sim::StabilityPopulation p = r.population();
  if (!p.enabled()) return Json();
  p.seeds = r.reportSeeds.seeds();
  sim::PopulationStability s =
      sim::populationStability(r.env, p, sim::FloatLaw::fromLawImpl(student, true));
  Json j;
  j["seeds"] = r.reportSeeds.text();
  j["perturb"] = p.setup.delflyScenario.perturb;
  j["delay_steps"] = p.setup.delflyScenario.delay;
  j["delay_ms"] = 1000.0 * p.setup.delflyScenario.delay / p.setup.delflyControlHz;
  j["vehicles"] = s.vehicles;
  j["unstable"] = s.unstable;
  j["worst_spectral_radius"] = s.worstRadius;
  if (!r.baselineLaw.empty()) {
    sim::PopulationStability b = sim::populationStability(
        r.env, p,
        sim::FloatLaw::fromLawImpl(exactLaw("baseline.law", r.baselineLaw, CompileOptions{}),
                                   false));
    j["baseline"] = r.baselineName;
    j["baseline_unstable"] = b.unstable;
    j["baseline_worst_spectral_radius"] = b.worstRadius;
  }
  return j;
}

} // namespace

Facts runAnalyze(const StageContext& c) {
  const Recipe& r = c.recipe;
  sim::DesignFiles design = sim::readDesignDir(c.input("compile"));
  std::vector<double> bound = design.report.value("error_bound_per_output", std::vector<double>{});
  sim::LoopAnalysis a = sim::analyzeLoop(r.env, r.plant, design.law, bound);
  rl::Policy teacher = rl::Policy::load(c.input("train", "best"));
  a.teacher = sim::withPlant(r.env, r.plant, [&](auto p) {
    return sim::controllerFigures(p, rl::observationController(teacher));
  });
  Json analysis = sim::loopAnalysisJson(a);
  Json population = a.none.empty() ? populationRecord(r, design.law) : Json();
  if (!population.is_null()) analysis["population"] = population;
  writeFileAtomic((fs::path(c.work) / "analysis.json").string(), analysis.dump(2) + "\n");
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
  if (!population.is_null()) {
    f["population_unstable"] = population["unstable"];
    f["population_vehicles"] = population["vehicles"];
  }
  return f;
}

namespace {

Json analyzeOptions(const Recipe& r) {
  Json j = plantOptions(r);
  if (sim::StabilityPopulation p = r.population(); p.enabled()) {
    j["population"] = plantJson(p.setup);
    j["report_seeds"] = r.reportSeeds.text();
    j["baseline"] = r.baselineLaw;
  }
  return j;
}

std::string analyzeSummary(const Facts& f) {
  if (f.contains("none")) return "no linear analysis: " + f.value("none", "");
  std::string teacher =
      f.contains("teacher_spectral_radius")
          ? fmt::format(" (teacher {:.4f})", f.value("teacher_spectral_radius", 0.0))
          : "";
  std::string population =
      f.contains("population_unstable")
          ? fmt::format("; linearly unstable on {} of {} perturbed vehicles",
                        f.value("population_unstable", 0), f.value("population_vehicles", 0))
          : "";
  return fmt::format("about {}: spectral radius {:.4f} fixed point{}, delay margin {} steps{}",
                     f.value("point", ""), f.value("fixed_spectral_radius", 0.0), teacher,
                     f.value("delay_margin_steps", -1), population);
}

} // namespace

const StageSpec& analyzeStage() {
  static const StageSpec s{
      "analyze",      {"train", "compile"}, "linearising the loop about the operating point",
      analyzeOptions, runAnalyze,           analyzeSummary};
  return s;
}

} // namespace shiftlaw::pipeline
