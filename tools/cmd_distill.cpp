// shiftlaw distill: a SINDy student from teacher data (trainer/sindy/distill.h does the work).
#include "compiler/driver/compile.h"
#include "compiler/targets/targets.h"
#include "sim/episode.h"
#include "support/atomic_file.h"
#include "support/diagnostics.h"
#include "support/text.h"
#include "tools/commands.h"
#include "tools/options.h"
#include "tools/plant_options.h"
#include "trainer/sindy/dagger.h"
#include "trainer/sindy/distill.h"
#include "trainer/sindy/search.h"

#include <fmt/format.h>

#include <algorithm>
#include <functional>

#include <iostream>
#include <sstream>
#include <thread>

namespace shiftlaw::tools {

namespace {

std::vector<std::string> splitNames(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  std::string part;
  while (std::getline(s, part, ','))
    if (!part.empty()) out.push_back(part);
  return out;
}

/// The whole of `text` as a number.
bool parseNumber(const std::string& text, double& value) {
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return !text.empty() && *end == '\0';
}

} // namespace

Command registerDistill(CLI::App& app) {
  struct Flags {
    std::string data, inputs, targets, library = "poly:3", optimizer = "stlsq", thresholder = "l0",
                                       quant = "none", out, json, env, grid, evalSeeds = "0..199",
                                       table, refineSeeds;
    int refineEvals = 2000;
    std::string target = "generic";
    int maxTerms = 0, maxDsps = 0, refineTop = 0, folds = 0, dagger = 0, daggerEpisodes = 50;
    std::string teacher, matchTeacher;
    double maxSpectralRadius = 0, chatterWeight = 0;
    int minDelaySteps = 0;
    double threshold = 0.1, nu = 1, testFraction = 0.2, costWeight = 0, saturationMargin = 0.005;
    std::optional<double> alpha;
    std::optional<int> maxIter;
    bool normalizeColumns = false, unbias = false, noUnbias = false, qat = false,
         keepRedundant = false, saturationAware = false;
    std::vector<std::string> fix, bounds;
    PlantFlags plant; ///< how --env runs in closed loop (refinement, search, DAgger)
  };
  auto f = std::make_shared<Flags>();
  app.add_option("--data", f->data, "teacher data: a CSV with a header (shiftlaw rollout)")
      ->required();
  app.add_option("--inputs", f->inputs, "input columns, comma-separated")->required();
  app.add_option("--targets", f->targets, "target columns, comma-separated")->required();
  app.add_option("--library", f->library,
                 "poly:D, poly:D:nointeraction, terms:\"1,c,s*w,sin(th),cos(2*th)\", fourier:K "
                 "(PySINDy), angles:K (cos_X/sin_X pairs), "
                 "hw:D (the thesis's (A+B)*C+D library), or several joined by +")
      ->capture_default_str();
  addChoice(app, "--optimizer", f->optimizer, "the sparse regression",
            {"stlsq", "sr3", "csr3", "lasso"});
  auto* threshold = addNumber(app, "--threshold", f->threshold, "STLSQ / SR3 threshold", 0.0, 1e6);
  auto* alpha = addNumber(app, "--alpha", f->alpha,
                          "STLSQ ridge (default 0.05), Lasso alpha (default 1)", 0.0, 1e6);
  auto* nu = addNumber(app, "--nu", f->nu, "SR3 relaxation", 1e-12, 1e6);
  auto* thresholder =
      addChoice(app, "--thresholder", f->thresholder, "SR3's proximal operator", {"l0", "l1"});
  addNumber(app, "--max-iter", f->maxIter, "iterations (default: the optimizer's)", 1, 10'000'000);
  app.add_flag("--normalize-columns", f->normalizeColumns, "fit on unit-norm library columns");
  app.add_flag("--unbias", f->unbias, "refit the support by least squares (the default)");
  app.add_flag("--no-unbias", f->noUnbias, "keep the optimizer's coefficients");
  auto* fix =
      app.add_option("--fix", f->fix, "TERM=VALUE: pin a coefficient (ConstrainedSR3 equality)");
  app.add_option("--bound", f->bounds,
                 "TERM=LO:HI (TERM * for all): keep a coefficient in a range, e.g. the SBQ "
                 "range (ConstrainedSR3, NLopt SLSQP)");
  app.add_option("--quant", f->quant, "none | sbq[:MIN:MAX] | csd:K[:MIN:MAX] | fixed:F")
      ->capture_default_str();
  app.add_flag("--qat", f->qat, "quantisation-aware: quantise, freeze and refit the rest");
  addNumber(app, "--cost-weight", f->costWeight,
            "hardware-cost regulariser: scale each term's threshold by 1 + W x its DSP "
            "multiplies (the compiler's cost model)",
            0.0, 100.0);
  auto* saturationAware =
      app.add_flag("--saturation-aware", f->saturationAware,
                   "the output saturates to the action range: teacher actions at a bound are "
                   "censored (any prediction beyond is right), not targets (needs --env)");
  addNumber(app, "--saturation-margin", f->saturationMargin,
            "a teacher action within this fraction of the range of a bound is saturated", 0.0, 0.5)
      ->needs(saturationAware);
  auto* refineSeeds =
      addSeeds(app, "--refine-seeds", f->refineSeeds,
               "tune the fitted terms' coefficients for the closed-loop return on these "
               "training seeds (keep them apart from the report seeds 0..999; needs --env)");
  addNumber(app, "--refine-evals", f->refineEvals, "closed-loop evaluations for --refine-seeds", 1,
            100000)
      ->needs(refineSeeds);
  app.add_flag("--keep-redundant", f->keepRedundant,
               "fit the whole library (PySINDy parity): no identity or collinearity filter");
  addChoice(app, "--env", f->env, "the plant, for the law's input and output ranges", envChoices());
  addPlantFlags(app, f->plant);
  addNumber(app, "--test-fraction", f->testFraction, "episodes held out for the test MSE", 0.0,
            0.9);
  addNumber(app, "--folds", f->folds,
            "K-fold cross-validation over the fitting episodes (MSEs in the JSON)", 2, 1000);
  auto* dagger =
      addNumber(app, "--dagger", f->dagger,
                "DAgger rounds: the student drives the plant, --teacher labels the states it "
                "visits, the rows join the data; the best round's law is kept (needs --env)",
                1, 100);
  app.add_option("--teacher", f->teacher, "--dagger: the teacher policy (train's DIR/best)")
      ->needs(dagger);
  addNumber(app, "--dagger-episodes", f->daggerEpisodes, "--dagger: episodes per round", 1, 100000)
      ->needs(dagger);
  auto* grid =
      addChoice(app, "--grid", f->grid,
                "search: thesis (Table 4 STLSQ grid), students (cubic to quintic) or quadratic; "
                "candidates ranked by the closed-loop return of the quantised law in bit-exact "
                "fixed point (needs --env)",
                {"thesis", "students", "quadratic"});
  // The search's own settings: nothing without --grid.
  addSeeds(app, "--eval-seeds", f->evalSeeds, "--grid: closed-loop episodes")->needs(grid);
  addNumber(app, "--max-terms", f->maxTerms, "--grid: skip laws with more terms (0: no limit)", 0,
            100000)
      ->needs(grid);
  addNumber(app, "--max-dsps", f->maxDsps,
            "--grid: skip laws that need more DSP blocks (0: no limit)", 0, 100000)
      ->needs(grid);
  addChoice(app, "--target", f->target, "--grid: compile the candidates for this FPGA family",
            targetNames())
      ->needs(grid);
  addNumber(app, "--refine-top", f->refineTop,
            "--grid: refine the best K candidates in closed loop (--refine-seeds) and rank "
            "them with the rest",
            0, 1000)
      ->needs(grid);
  addNumber(app, "--max-spectral-radius", f->maxSpectralRadius,
            "a student's loop, linearised where it holds the plant, must decay at least this "
            "fast: refinement never tries a law above it, the search rejects one (0: off)",
            0.0, 1.0);
  addNumber(app, "--min-delay-steps", f->minDelaySteps,
            "and stay stable with this many control steps of command delay (0: off)", 0, 200);
  addNumber(app, "--chatter-weight", f->chatterWeight,
            "the closed-loop score less W x the mean |du| a step over each episode's last half",
            0.0, 1e6);
  app.add_option("--match-teacher", f->matchTeacher,
                 "a policy (train's DIR/best): the fit is moved to its gain where it rests, at "
                 "the plant's operating point (needs --env and --max-spectral-radius)");
  addOutputPath(app, "--table", f->table, "--grid: write the ranked candidates (Markdown) here")
      ->needs(grid);
  addOutputPath(app, "--out", f->out, "write the student law here");
  addOutputPath(app, "--json", f->json, "write features, coefficients and fit statistics here");
  // Each optimizer's own settings: one given to another optimizer would do nothing.
  auto forOptimizers = [f](CLI::Option* option, std::vector<std::string> optimizers) {
    return [f, option, optimizers] {
      if (option->count() &&
          std::find(optimizers.begin(), optimizers.end(), f->optimizer) == optimizers.end())
        userError(nullptr, {}, "E-usage",
                  fmt::format("{} is a setting of {}; --optimizer {} has none", option->get_name(),
                              fmt::join(optimizers, " and "), f->optimizer));
    };
  };
  std::vector<std::function<void()>> optimizerChecks{
      forOptimizers(threshold, {"stlsq", "sr3", "csr3"}), forOptimizers(alpha, {"stlsq", "lasso"}),
      forOptimizers(nu, {"sr3", "csr3"}), forOptimizers(thresholder, {"sr3", "csr3"}),
      forOptimizers(fix, {"csr3"})};
  return [f, optimizerChecks] {
    for (const auto& check : optimizerChecks)
      check();
    sindy::DistillOptions o;
    o.data = f->data;
    o.inputs = splitNames(f->inputs);
    o.targets = splitNames(f->targets);
    o.library = f->library;
    o.fit.optimizer = f->optimizer;
    o.fit.threshold = f->threshold;
    o.fit.alpha = f->alpha; // unset: the optimizer's default (FitOptions)
    o.fit.nu = f->nu;
    o.fit.thresholder = f->thresholder;
    o.fit.maxIter = f->maxIter ? *f->maxIter : -1;
    o.fit.normalizeColumns = f->normalizeColumns;
    if (f->unbias && f->noUnbias)
      userError(nullptr, {}, "E-usage", "--unbias and --no-unbias contradict each other");
    o.fit.unbias = !f->noUnbias;
    for (const auto& pin : f->fix) {
      auto eq = pin.find('=');
      double v = 0;
      if (eq == std::string::npos || !parseNumber(pin.substr(eq + 1), v))
        userError(nullptr, {}, "E-usage", fmt::format("--fix '{}': expected TERM=VALUE", pin));
      o.fix.push_back({pin.substr(0, eq), v});
    }
    for (const auto& spec : f->bounds) {
      auto eq = spec.find('='), colon = spec.find(':', eq == std::string::npos ? 0 : eq);
      double lo = 0, hi = 0;
      if (eq == std::string::npos || colon == std::string::npos ||
          !parseNumber(spec.substr(eq + 1, colon - eq - 1), lo) ||
          !parseNumber(spec.substr(colon + 1), hi))
        userError(nullptr, {}, "E-usage",
                  fmt::format("--bound '{}': expected TERM=LO:HI, e.g. x0=-12:12", spec));
      o.bounds.push_back({spec.substr(0, eq), lo, hi});
    }
    o.quant = Quantizer::parse(f->quant, Quantizer::Flag::Quant);
    if (f->qat && !o.quant.enabled())
      userError(nullptr, {}, "E-usage", "--qat needs a quantiser (--quant sbq, csd:K or fixed:F)");
    o.qat = f->qat;
    if (!f->env.empty()) o.env = sim::parseEnv(f->env);
    if (o.env) o.plant = f->plant.setup(*o.env);
    o.testFraction = f->testFraction;
    o.folds = f->folds;
    o.dropRedundant = !f->keepRedundant;
    o.costWeight = f->costWeight;
    o.saturationAware = f->saturationAware;
    o.saturationMargin = f->saturationMargin;
    if (!f->refineSeeds.empty()) o.refineSeeds = sim::parseSeeds(f->refineSeeds, "--refine-seeds");
    o.refineEvaluations = f->refineEvals;
    o.stability = {f->maxSpectralRadius, f->minDelaySteps};
    o.chatterWeight = f->chatterWeight;
    if (!f->matchTeacher.empty()) {
      if (!o.env || f->maxSpectralRadius <= 0)
        userError(nullptr, {}, "E-usage",
                  "--match-teacher needs --env and --max-spectral-radius (the teacher's own "
                  "loop must be within it)");
      std::string why;
      o.localTarget = sindy::teacherTarget(rl::Policy::load(f->matchTeacher), *o.env, o.plant,
                                           f->maxSpectralRadius, why);
      std::cerr << "distill: " << (o.localTarget ? "" : "no local target: ") << why << "\n";
    }
    o.threads = std::max(1u, std::thread::hardware_concurrency());
    if (!f->grid.empty()) {
      sindy::SearchOptions so;
      so.base = o;
      so.grid = f->grid;
      so.evalSeeds = sim::parseSeeds(f->evalSeeds, "--eval-seeds");
      so.maxTerms = f->maxTerms;
      so.maxDsps = f->maxDsps;
      so.target = f->target;
      so.refineTop = f->refineTop;
      so.threads = std::max(1u, std::thread::hardware_concurrency());
      std::vector<sindy::Candidate> cs = sindy::searchStudents(so);
      std::string table = sindy::candidateTable(cs, 20);
      if (!f->table.empty()) writeFileAtomic(f->table, sindy::candidateTable(cs, cs.size()));
      std::cerr << table;
      if (cs.empty() || !cs.front().ok)
        userError(nullptr, {}, "E-search",
                  "no candidate compiled, ran and kept within the stability limits");
      if (!f->out.empty())
        writeFileAtomic(f->out, cs.front().law);
      else
        std::cout << cs.front().law;
      std::cerr << fmt::format("distill: best of {}: {}, score {:.1f}{}\n",
                               plural(static_cast<long long>(cs.size()), "candidate"),
                               plural(cs.front().terms, "term"), cs.front().ret,
                               f->out.empty() ? "" : " -> " + f->out);
      return 0;
    }
    sindy::DistillResult r;
    if (f->dagger > 0) {
      if (f->teacher.empty()) userError(nullptr, {}, "E-usage", "--dagger needs --teacher DIR");
      sindy::DaggerOptions d;
      d.teacher = f->teacher;
      d.rounds = f->dagger;
      d.episodes = f->daggerEpisodes;
      sindy::DaggerResult dr = sindy::distillWithDagger(o, d);
      for (size_t k = 0; k < dr.rounds.size(); ++k)
        std::cerr << fmt::format("distill: DAgger fit {}: {} rows, {} terms, return {:.1f} while "
                                 "driving{}\n",
                                 k, dr.rounds[k].samples, dr.rounds[k].terms,
                                 dr.rounds[k].studentReturn, k == dr.bestRound ? " (kept)" : "");
      r = std::move(dr.best);
    } else {
      r = sindy::distill(o);
    }
    if (!f->out.empty()) writeFileAtomic(f->out, r.lawText);
    if (!f->json.empty()) writeFileAtomic(f->json, r.json());
    if (f->out.empty()) std::cout << r.lawText;
    if (!r.noHeldOut.empty() && o.testFraction > 0)
      std::cerr << fmt::format("distill: warning: no held-out episodes ({}); the held-out MSE is "
                               "not measured\n",
                               r.noHeldOut);
    std::cerr << fmt::format("distill: {} terms, {}{}{}\n", r.nonzeros, sindy::mseSummary(o, r),
                             o.quant.enabled() ? fmt::format(", {} PTQ MSE {:.6g}, QAT MSE {:.6g}",
                                                             o.quant.spelling(), r.ptqMse, r.qatMse)
                                               : "",
                             f->out.empty() ? "" : " -> " + f->out);
    return 0;
  };
}

} // namespace shiftlaw::tools
