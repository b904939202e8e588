// The student's stages: distill (the candidate search) and sweep (the winner's recipe at other
// SBQ ranges, PTQ against QAT, and at other port precisions).
#include "compiler/driver/compile.h"
#include "pipeline/stage_results.h"
#include "pipeline/stages.h"
#include "sim/controllers.h"
#include "sim/episode.h"
#include "support/atomic_file.h"
#include "support/diagnostics.h"
#include "trainer/rl/policy.h"
#include "trainer/sindy/distill.h"
#include "trainer/sindy/search.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <limits>

namespace shiftlaw::pipeline {

namespace fs = std::filesystem;

namespace {

/// What the student should do at the operating point (sindy::teacherTarget), when the recipe
/// holds students to a stability limit.
std::optional<sindy::LocalTarget> teacherTarget(const StageContext& c) {
  const Recipe& r = c.recipe;
  if (r.stability.maxSpectralRadius <= 0) return std::nullopt;
  rl::Policy teacher = rl::Policy::load(c.input("train", "best"));
  std::string why;
  std::optional<sindy::LocalTarget> target =
      sindy::teacherTarget(teacher, r.env, r.learningPlant(), r.stability.maxSpectralRadius, why);
  c.log << "distill: " << (target ? "" : "no local target: ") << why << "\n";
  return target;
}

/// The distiller's settings every candidate shares.
sindy::DistillOptions baseOptions(const StageContext& c) {
  const Recipe& r = c.recipe;
  sindy::DistillOptions d;
  d.data = c.input("rollout", "rollout.csv");
  d.inputs = sim::observationNames(r.env);
  d.targets = sim::actionNames(r.env);
  d.quant = Quantizer::parse(r.quant, Quantizer::Flag::Quant);
  d.env = r.env;
  d.plant = r.learningPlant(); // refinement, ranking; the sweep's returns are on r.plant
  d.marginPlants = r.marginPlants();
  d.saturationAware = r.saturationAware;
  d.refineSeeds = r.refineSeeds.seeds();
  d.refineEvaluations = r.refineEvaluations;
  d.stability = r.stability;
  d.population = r.population();
  d.chatterWeight = r.chatterWeight;
  d.localTarget = teacherTarget(c);
  d.threads = c.threads;
  return d;
}

CandidatesResult::Candidate candidateRecord(const sindy::Candidate& k) {
  bool ran = k.compiled && std::isfinite(k.ret), analysed = ran && k.spectralRadius > 0;
  CandidatesResult::Candidate c;
  c.library = k.library, c.threshold = k.threshold, c.alpha = k.alpha;
  c.normalizeColumns = k.normalizeColumns, c.qat = k.qat, c.refined = k.refined;
  c.terms = k.terms, c.multiplies = k.multiplies, c.mse = k.mse;
  if (ran) c.ret = k.ret;
  if (analysed) c.spectralRadius = k.spectralRadius, c.fixedSpectralRadius = k.fixedSpectralRadius;
  if (ran && k.unstableVehicles >= 0) c.unstableVehicles = k.unstableVehicles;
  c.ok = k.ok, c.error = k.error, c.law = k.law;
  return c;
}

/// The run's target: every fixed-point number of a run is the one its hardware computes.
CompileOptions targetOptions(const Recipe& r) {
  CompileOptions co;
  co.target = r.target;
  return co;
}

/// A law text in bit-exact fixed point on `r.plant` over `seeds`; NaN mean and success when it
/// does not compile (a port too narrow for its range).
sim::Summary fixedResult(const Recipe& r, const std::string& law, const CompileOptions& co,
                         const std::vector<uint64_t>& seeds, unsigned threads) {
  try {
    CompiledDesign d = compileLawText("sweep.law", law, co);
    return sim::summarize(sim::evaluateOn(
        r.env, r.plant, [&] { return std::make_unique<sim::FixedLaw>(d.tape); }, seeds, threads));
  } catch (const UserError&) {
    sim::Summary none;
    none.mean = std::numeric_limits<double>::quiet_NaN();
    return none;
  }
}

Number number(double v) {
  return std::isfinite(v) ? Number(v) : std::nullopt;
}

} // namespace

Facts runDistill(const StageContext& c) {
  const Recipe& r = c.recipe;
  sindy::SearchOptions so;
  so.base = baseOptions(c);
  so.grid = r.grid;
  so.evalSeeds = r.rankSeeds.seeds();
  so.maxTerms = r.maxTerms;
  so.maxDsps = r.maxDsps;
  so.target = r.target; // ranked in the fixed point the hardware will run
  so.refineTop = r.refineTop;
  so.threads = c.threads;
  so.onProgress = c.progress;
  std::vector<sindy::Candidate> cs = sindy::searchStudents(so);
  CandidatesResult record{r.rankSeeds.text(), r.quant, {}};
  for (const auto& k : cs)
    record.candidates.push_back(candidateRecord(k));
  writeFileAtomic((fs::path(c.work) / "candidates.json").string(), record.json().dump(2) + "\n");
  writeFileAtomic((fs::path(c.work) / "candidates.md").string(),
                  sindy::candidateTable(cs, cs.size()));
  if (cs.empty() || !cs.front().ok)
    throw CheckFailed(
        "distill: no candidate compiled, ran and kept within the stability limits (see " +
        (fs::path(c.work) / "candidates.md").string() + ")");
  writeFileAtomic((fs::path(c.work) / "student.law").string(), cs.front().law);
  const sindy::Candidate& w = cs.front();
  Facts f;
  f["candidates"] = cs.size();
  f["terms"] = w.terms;
  f["multiplies"] = w.multiplies;
  f["rank_return"] = w.ret;
  f["library"] = w.library;
  f["refined"] = w.refined;
  return f;
}

Facts runSweep(const StageContext& c) {
  const Recipe& r = c.recipe;
  auto candidates = readStageResult<CandidatesResult>(c.input("distill", "candidates.json"));
  if (candidates.candidates.empty())
    throw CheckFailed("sweep: distill/candidates.json lists no candidate");
  const CandidatesResult::Candidate& w = candidates.candidates.front();
  std::vector<uint64_t> seeds = r.reportSeeds.seeds();
  sindy::DistillOptions d = baseOptions(c);
  d.library = w.library;
  d.fit.threshold = w.threshold;
  d.fit.alpha = w.alpha;
  d.fit.normalizeColumns = w.normalizeColumns;
  bool winnerRefined = w.refined;
  if (!winnerRefined || !r.sweepRefines) d.refineSeeds.clear();
  double total = static_cast<double>(2 * r.sweepRanges.size() + r.sweepFracBits.size() + 1);
  double done = 0;
  auto tick = [&](const std::string& what) {
    if (c.progress) c.progress(++done, total, what);
  };
  SweepRecord sweep;
  for (const std::string& range : r.sweepRanges) {
    SweepRecord::Range row{range, {}, {}};
    for (bool qat : {false, true}) {
      sindy::DistillOptions q = d;
      q.quant = Quantizer::parse("sbq:" + range, Quantizer::Flag::Quant);
      q.qat = qat;
      // A point that cannot be fitted or compiled is a gap in the sweep, not a failed run.
      SweepRecord::Point& point = qat ? row.qat : row.ptq;
      try {
        sindy::DistillResult fit = sindy::distill(q);
        point.terms = fit.nonzeros;
        sim::Summary loop = fixedResult(r, fit.lawText, targetOptions(r), seeds, c.threads);
        point.ret = number(loop.mean);
        point.success = number(loop.successRate);
      } catch (const UserError& e) {
        c.log << fmt::format("sweep: sbq:{} {}: {}\n", range, qat ? "QAT" : "PTQ", e.what());
      }
      tick(fmt::format("sbq:{} {}", range, qat ? "QAT" : "PTQ"));
    }
    sweep.sbqRanges.push_back(row);
  }
  std::string law = readFile(c.input("distill", "student.law"));
  for (int f : r.sweepFracBits) {
    CompileOptions co = targetOptions(r);
    co.fracBits = f;
    sim::Summary loop = fixedResult(r, law, co, seeds, c.threads);
    sweep.portBits.push_back({f, number(loop.mean), number(loop.successRate)});
    tick(fmt::format("{} fraction bits", f));
  }
  // The same recipe unquantised, in floating point: what quantisation is measured against.
  sindy::DistillOptions plain = d;
  plain.quant = Quantizer{};
  sim::Summary floatLoop;
  floatLoop.mean = std::numeric_limits<double>::quiet_NaN();
  int floatTerms = 0;
  try {
    sindy::DistillResult fit = sindy::distill(plain);
    floatTerms = fit.nonzeros;
    // Only the exact law is needed (the float controller): any error target will do.
    CompileOptions loose;
    loose.maxError = 1e6;
    runtime::ExpandedLaw floatLaw = exactLaw("float.law", fit.lawText, loose);
    floatLoop = sim::summarize(sim::evaluateOn(
        r.env, r.plant,
        [&] {
          return std::make_unique<sim::FloatLaw>(sim::FloatLaw::fromLawImpl(floatLaw, false));
        },
        seeds, c.threads));
  } catch (const UserError& e) {
    c.log << "sweep: unquantised: " << e.what() << "\n";
  }
  tick("unquantised");
  sweep.seeds = r.reportSeeds.text();
  sweep.library = d.library;
  sweep.threshold = d.fit.threshold;
  sweep.refined = !d.refineSeeds.empty();
  sweep.winnerRefined = winnerRefined;
  sweep.refineEvaluations = d.refineEvaluations;
  sweep.floatReturn = number(floatLoop.mean);
  sweep.floatSuccess = number(floatLoop.successRate);
  sweep.floatTerms = floatTerms;
  writeFileAtomic((fs::path(c.work) / "sweep.json").string(), sweep.json().dump(2) + "\n");
  Facts f;
  f["points"] = static_cast<int>(total);
  f["float_return"] = sweep.floatReturn ? Facts(*sweep.floatReturn) : Facts();
  return f;
}

namespace {

/// The recipe's population as the student's stages key on it (nothing without one).
void addPopulation(const Recipe& r, Json& j) {
  if (sim::StabilityPopulation p = r.population(); p.enabled())
    j["population"] = {
        {"plant", plantJson(p.setup)}, {"seeds", r.populationSeeds.text()}, {"cost", p.cost}};
}

Json distillOptions(const Recipe& r) {
  Json j = plantOptions(r, {.learning = true, .margins = true});
  j["grid"] = r.grid;
  j["quant"] = r.quant;
  j["max_terms"] = r.maxTerms;
  j["target"] = r.target;
  if (r.maxDsps > 0) j["max_dsps"] = r.maxDsps;
  j["saturation_aware"] = r.saturationAware;
  j["rank_seeds"] = r.rankSeeds.text();
  j["refine_seeds"] = r.refineSeeds.text();
  j["refine_top"] = r.refineTop;
  j["refine_evaluations"] = r.refineEvaluations;
  j["max_spectral_radius"] = r.stability.maxSpectralRadius;
  j["min_delay_steps"] = r.stability.minDelaySteps;
  j["chatter_weight"] = r.chatterWeight;
  addPopulation(r, j);
  return j;
}

std::string distillSummary(const Facts& f) {
  return fmt::format("{} candidates; the best has {} terms, return {}", f.value("candidates", 0),
                     f.value("terms", 0), returnText(f.value("rank_return", 0.0)));
}

Json sweepOptions(const Recipe& r) {
  Json j = plantOptions(r, {.learning = true, .margins = true});
  j["target"] = r.target;
  j["ranges"] = r.sweepRanges;
  j["frac_bits"] = r.sweepFracBits;
  j["quant"] = r.quant;
  j["saturation_aware"] = r.saturationAware;
  j["refine_seeds"] = r.refineSeeds.text();
  j["refine_evaluations"] = r.refineEvaluations;
  j["refines"] = r.sweepRefines;
  addPopulation(r, j);
  j["report_seeds"] = r.reportSeeds.text();
  return j;
}

std::string sweepSummary(const Facts& f) {
  return fmt::format("{} points; unquantised {}", f.value("points", 0),
                     f.value("float_return", Facts()).is_number()
                         ? returnText(f.value("float_return", 0.0))
                         : std::string("n/a"));
}

} // namespace

const StageSpec& distillStage() {
  static const StageSpec s{
      "distill",      {"train", "rollout"}, "searching students (fit, quantise, closed-loop rank)",
      distillOptions, runDistill,           distillSummary};
  return s;
}

const StageSpec& sweepStage() {
  static const StageSpec s{"sweep",
                           {"train", "rollout", "distill"},
                           "sweeping the SBQ range and the port precision",
                           sweepOptions,
                           runSweep,
                           sweepSummary};
  return s;
}

} // namespace shiftlaw::pipeline
