#include "trainer/sindy/search.h"

#include "compiler/driver/compile.h"
#include "runtime/tape.h"
#include "sim/analysis/stability_gate.h"
#include "sim/controllers.h"
#include "sim/episode.h"
#include "support/diagnostics.h"
#include "trainer/sindy/columns.h"
#include "trainer/sindy/refine.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace shiftlaw::sindy {

std::vector<double> logspace(double lo, double hi, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i)
    v.push_back(
        n == 1 ? lo
               : std::pow(10, std::log10(lo) + (std::log10(hi) - std::log10(lo)) * i / (n - 1)));
  return v;
}

namespace {

Candidate point(std::string library, double threshold, double alpha, bool normalize, bool qat) {
  Candidate c;
  c.library = std::move(library);
  c.threshold = threshold;
  c.alpha = alpha;
  c.normalizeColumns = normalize;
  c.qat = qat;
  return c;
}

std::vector<Candidate> gridPoints(const std::string& grid, const DistillOptions& base) {
  std::vector<Candidate> out;
  if (grid == "thesis") {
    // The seed thesis's Table 4 (its STLSQ part): threshold 1e-5..1e2 x alpha 1e-5..1e5.
    for (double t : logspace(1e-5, 1e2, 10))
      for (double a : logspace(1e-5, 1e5, 10))
        out.push_back(point(base.library, t, a, base.fit.normalizeColumns, base.qat));
    return out;
  }
  if (grid == "students") {
    // This project's: cubic to quintic libraries on normalised columns, PTQ and QAT.
    for (const char* lib : {"poly:3", "poly:4", "poly:5"})
      for (double t : logspace(0.05, 20, 12))
        for (bool qat : {false, true})
          out.push_back(point(lib, t, 0.05, true, qat));
    return out;
  }
  if (grid == "quadratic") {
    // For plants with many inputs (the DelFly's five): a cubic has C(n + 3, 3) terms an output.
    for (double t : logspace(0.05, 20, 12))
      for (bool qat : {false, true})
        out.push_back(point("poly:2", t, 0.05, true, qat));
    return out;
  }
  userError(nullptr, {}, "E-usage",
            fmt::format("unknown --grid '{}' (thesis, students or quadratic)", grid));
}

double closedLoop(sim::EnvId env, const std::vector<sim::PlantSetup>& plants,
                  const runtime::Tape& tape, const std::vector<uint64_t>& seeds, unsigned threads,
                  double chatterWeight) {
  return sim::meanScore(
      env, plants, [&] { return std::make_unique<sim::FixedLaw>(tape); }, seeds, threads,
      chatterWeight);
}

} // namespace

std::vector<Candidate> searchStudents(const SearchOptions& o) {
  if (!o.base.env)
    userError(nullptr, {}, "E-usage", "--grid ranks students in closed loop: give --env");
  std::vector<Candidate> candidates = o.points.empty() ? gridPoints(o.grid, o.base) : o.points;
  Dataset data = readCsv(o.base.data); // once for every candidate
  // Bad columns fail every candidate alike: say so once, before the grid.
  checkColumns(data, o.base.data, o.base.inputs, o.base.targets, o.base.env);
  // The population's vehicles are linearised once for every candidate.
  std::optional<sim::PopulationModel> population;
  if (o.base.population.enabled()) population.emplace(*o.base.env, o.base.population);
  auto evaluate = [&](Candidate& c, bool refine) {
    DistillOptions d = o.base;
    d.dataset = &data;
    d.library = c.library;
    d.fit.optimizer = c.optimizer;
    d.fit.threshold = c.threshold;
    d.fit.alpha = c.alpha;
    if (c.bound > 0) d.bounds.push_back({"*", -c.bound, c.bound});
    d.fit.normalizeColumns = c.normalizeColumns;
    d.qat = c.qat && d.quant.enabled();
    if (!refine) d.refineSeeds.clear();
    c.refined = refine;
    c.ok = c.compiled = false;
    c.error.clear();
    try {
      DistillResult r = distill(d);
      c.terms = r.nonzeros;
      c.mse = r.quantizedMse;
      c.law = r.lawText;
      if (o.maxTerms > 0 && c.terms > o.maxTerms) {
        c.error = fmt::format("{} terms > --max-terms {}", c.terms, o.maxTerms);
        return;
      }
      CompileOptions co;
      co.target = o.target;
      CompiledDesign design = compileLawText("student.law", r.lawText, co);
      c.multiplies = design.dspMultiplies;
      if (o.maxDsps > 0 && c.multiplies > o.maxDsps) {
        c.error = fmt::format("{} DSP multiplies > --max-dsps {}", c.multiplies, o.maxDsps);
        return;
      }
      c.ret = closedLoop(*o.base.env, o.base.scoredPlants(), design.tape, o.evalSeeds, o.threads,
                         d.chatterWeight);
      if (population) {
        sim::PopulationStability p =
            population->judge(sim::FloatLaw::fromLawImpl(design.law, true), o.threads);
        c.unstableVehicles = p.unstable;
        c.ret -= p.penalty(d.population.cost);
      }
      c.ok = std::isfinite(c.ret);
      c.compiled = true;
      sim::StabilityVerdict written = sim::checkStability(
          *o.base.env, o.base.plant, sim::FloatLaw::fromLawImpl(design.law, false), d.stability);
      sim::StabilityVerdict fixed = sim::checkStability(
          *o.base.env, o.base.plant, sim::FloatLaw::fromLawImpl(design.law, true), d.stability);
      c.spectralRadius = written.spectralRadius;
      c.fixedSpectralRadius = fixed.spectralRadius;
      if (c.ok && !(written.pass && fixed.pass)) {
        c.ok = false;
        c.error = "rejected: " + (written.pass ? fixed.reason + " (fixed point)" : written.reason);
      }
    } catch (const UserError& e) {
      c.error = e.what();
    }
  };
  // The accepted first, then the rejected that ran (by return: what refinement starts from),
  // then those that did not compile or run.
  auto rank = [](std::vector<Candidate>& cs) {
    std::stable_sort(cs.begin(), cs.end(), [](const Candidate& a, const Candidate& b) {
      if (a.ok != b.ok) return a.ok;
      bool aRan = a.compiled && std::isfinite(a.ret), bRan = b.compiled && std::isfinite(b.ret);
      if (aRan != bRan) return aRan;
      if (a.ret != b.ret) return a.ret > b.ret;
      if (a.terms != b.terms) return a.terms < b.terms;
      return a.multiplies < b.multiplies;
    });
  };
  // Progress counts closed-loop evaluations, so the ETA holds through the refinements: a
  // candidate is one, a refinement its global and local budgets.
  const double refineUnits = o.base.refineEvaluations + RefineOptions{}.localEvaluations;
  double done = 0,
         total = static_cast<double>(candidates.size()) + std::max(0, o.refineTop) * refineUnits;
  double best = -std::numeric_limits<double>::infinity();
  auto bestText = [&] { return std::isfinite(best) ? fmt::format("best {:.1f}", best) : ""; };
  auto report = [&](const Candidate& c, double units) {
    if (c.ok) best = std::max(best, c.ret);
    done += units;
    if (o.onProgress) o.onProgress(done, total, bestText());
  };
  for (Candidate& c : candidates) {
    evaluate(c, false);
    report(c, 1);
  }
  rank(candidates);
  if (o.refineTop > 0) {
    if (o.base.refineSeeds.empty())
      userError(nullptr, {}, "E-usage", "--refine-top needs --refine-seeds (training episodes)");
    // The best returns among those that ran, stable or not: refinement is what can make a
    // marginal fit a controller.
    std::vector<const Candidate*> starts;
    for (const Candidate& c : candidates)
      if (c.compiled && std::isfinite(c.ret)) starts.push_back(&c);
    std::stable_sort(starts.begin(), starts.end(),
                     [](const Candidate* a, const Candidate* b) { return a->ret > b->ret; });
    if (starts.size() > static_cast<size_t>(o.refineTop))
      starts.resize(static_cast<size_t>(o.refineTop));
    std::vector<Candidate> refined;
    for (const Candidate* start : starts) {
      Candidate c = *start;
      if (o.onProgress)
        o.onProgress(
            done, total,
            fmt::format("refining {} of {}; {}", refined.size() + 1, o.refineTop, bestText()));
      evaluate(c, true);
      report(c, refineUnits);
      refined.push_back(std::move(c));
    }
    candidates.insert(candidates.end(), refined.begin(), refined.end());
    rank(candidates);
  }
  return candidates;
}

std::string candidateTable(const std::vector<Candidate>& cs, size_t rows) {
  std::string t = "| rank | library | threshold | alpha | normalised | QAT | refined | terms | "
                  "multiplies | quantised MSE | spectral radius (float, fixed) | unstable "
                  "vehicles | closed-loop score (fixed point) "
                  "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < cs.size() && i < rows; ++i) {
    const Candidate& c = cs[i];
    std::string radius =
        c.compiled && (c.spectralRadius > 0 || c.fixedSpectralRadius > 0)
            ? fmt::format("{:.4f}, {:.4f}", c.spectralRadius, c.fixedSpectralRadius)
            : "-";
    std::string ret = c.ok ? fmt::format("{:.1f}", c.ret)
                      : c.compiled && std::isfinite(c.ret)
                          ? fmt::format("{:.1f}; {}", c.ret, c.error.substr(0, 80))
                          : c.error.substr(0, 60);
    std::string unstable = c.unstableVehicles >= 0 ? std::to_string(c.unstableVehicles) : "-";
    t += fmt::format("| {} | {} | {:.3g} | {:.3g} | {} | {} | {} | {} | {} | {:.4g} | {} | {} | {} "
                     "|\n",
                     i + 1, c.library, c.threshold, c.alpha, c.normalizeColumns ? "yes" : "no",
                     c.qat ? "yes" : "no", c.refined ? "yes" : "no", c.terms,
                     c.compiled ? std::to_string(c.multiplies) : "-", c.mse, radius, unstable, ret);
  }
  return t;
}

} // namespace shiftlaw::sindy
