// shiftlaw train: RL teachers (trainer/rl/experiment.h does the work).
#include "pipeline/prior_law.h"
#include "sim/episode.h"
#include "support/diagnostics.h"
#include "support/text.h"
#include "tools/commands.h"
#include "tools/options.h"
#include "tools/plant_options.h"
#include "trainer/rl/experiment.h"
#include "trainer/rl/presets.h"

#include <fmt/format.h>

#include <algorithm>

#include <iostream>
#include <sstream>
#include <thread>

namespace shiftlaw::tools {

namespace {

/// "0,1,2", "0..4" or a mix ("0..2,7").
std::vector<uint64_t> parseSeedList(const std::string& text) {
  std::vector<uint64_t> out;
  std::stringstream s(text);
  std::string part;
  while (std::getline(s, part, ',')) {
    for (uint64_t v : sim::parseSeeds(part))
      out.push_back(v);
    // Each seed is a training run: a list this long is a typo, and would exhaust memory.
    if (out.size() > 100000)
      userError(nullptr, {}, "E-usage", "--seeds: more than 100,000 training runs");
  }
  if (out.empty()) userError(nullptr, {}, "E-usage", "--seeds: no seeds given");
  return out;
}

std::vector<int> parseNet(const std::string& text) {
  std::vector<int> widths;
  std::stringstream s(text);
  std::string part;
  while (std::getline(s, part, ',')) {
    try {
      size_t used = 0;
      int w = std::stoi(part, &used);
      if (used != part.size() || w < 1 || w > 4096) throw std::invalid_argument(part);
      widths.push_back(w);
    } catch (const std::exception&) {
      userError(nullptr, {}, "E-usage",
                fmt::format("--net '{}': expected hidden widths such as 64,64", text));
    }
  }
  if (widths.empty()) userError(nullptr, {}, "E-usage", "--net: no widths given");
  return widths;
}

} // namespace

Command registerTrain(CLI::App& app) {
  struct Flags {
    std::string env, algo = "all", preset = "zoo", seeds = "0", out, net, shard,
                     selectSeeds = "1000..1199", reportSeeds = "0..999";
    std::optional<long> steps;
    bool normalize = false, noNormalize = false, noShaping = false, noPlot = false;
    std::vector<std::string> merge;
    std::string residual;
    double residualFraction = rl::Prior::kDefaultResidualFraction;
    PlantFlags plant;
    unsigned threads = std::max(1u, std::thread::hardware_concurrency());
    std::optional<unsigned> threadsPerRun;
  };
  auto f = std::make_shared<Flags>();
  addChoice(app, "--env", f->env, "the plant", envChoices())->required();
  addChoice(app, "--algo", f->algo, "the algorithm, or all", {"ppo", "sac", "td3", "all"});
  addChoice(app, "--preset", f->preset, "hyperparameters", {"zoo", "thesis", "fast"});
  app.add_option("--seeds", f->seeds, "training seeds: 0,1,2 or 0..2")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            try {
              parseSeedList(text);
            } catch (const std::exception& e) {
              return e.what();
            }
            return {};
          },
          "SEEDS", "seeds"));
  addNumber(app, "--steps", f->steps, "environment steps per run (default: the preset's)", 1L,
            10'000'000'000L);
  app.add_option("--net", f->net, "hidden layer widths for every network, e.g. 64,64");
  app.add_flag("--normalize", f->normalize, "normalise observations (VecNormalize)");
  app.add_flag("--no-normalize", f->noNormalize, "do not normalise observations");
  std::vector<std::string> shaped; // the plants that shape their reward by default
  for (const std::string& name : sim::envNames())
    if (sim::shapedByDefault(sim::parseEnv(name))) shaped.push_back(name);
  app.add_flag("--no-shaping", f->noShaping,
               fmt::format("learn from the plain reward on a plant that shapes it by default ({})",
                           fmt::join(shaped, ", ")));
  addSeeds(app, "--select-seeds", f->selectSeeds, "episodes that rank the runs");
  addSeeds(app, "--report-seeds", f->reportSeeds, "episodes that evaluate the winners");
  app.add_option("--shard", f->shard,
                 "i/N: run only grid jobs k with k mod N == i (Slurm: "
                 "$SLURM_ARRAY_TASK_ID/N; Kubernetes: $JOB_COMPLETION_INDEX/N)");
  app.add_option("--merge", f->merge, "combine these shard directories into --out and select")
      ->expected(1, -1);
  addNumber(app, "--threads", f->threads, "runs trained at once", 1u, 256u);
  addNumber(app, "--threads-per-run", f->threadsPerRun,
            "threads inside each SAC or TD3 run, 1 or 2 (default: 2 when --threads leaves a "
            "second one per run); the results are the same either way",
            1u, 2u);
  auto* residual =
      app.add_option("--residual", f->residual,
                     "learn a correction to this law: the plant gets the law's action plus the "
                     "policy's (e.g. examples/delfly_pd.law)")
          ->check(CLI::ExistingFile);
  addNumber(app, "--residual-range", f->residualFraction,
            "the residual's span, as a fraction of each action's half range", 0.001, 1.0)
      ->needs(residual);
  app.add_flag("--no-plot", f->noPlot, "skip curves.png");
  addOutputPath(app, "--out", f->out, "output directory", true)->required();
  addPlantFlags(app, f->plant);
  return [f] {
    rl::ExperimentOptions o;
    o.env = sim::parseEnv(f->env);
    if (f->noShaping && !sim::shapedByDefault(o.env))
      userError(nullptr, {}, "E-usage",
                fmt::format("--no-shaping turns off a plant's default reward shaping; {} "
                            "trains on its true reward already",
                            sim::envName(o.env)));
    o.envOptions.shapeReward = sim::shapedByDefault(o.env) && !f->noShaping;
    o.envOptions.plant = f->plant.setup(o.env);
    if (!f->residual.empty())
      o.envOptions.prior =
          pipeline::priorFromLaw(f->residual, readFile(f->residual), o.env, f->residualFraction);
    o.algos = f->algo == "all" ? rl::allAlgorithms(o.env) : std::vector<std::string>{f->algo};
    o.preset = f->preset;
    o.seeds = parseSeedList(f->seeds);
    if (f->steps) o.steps = *f->steps;
    if (!f->net.empty()) o.net = parseNet(f->net);
    if (f->normalize && f->noNormalize)
      userError(nullptr, {}, "E-usage", "--normalize and --no-normalize contradict each other");
    if (f->normalize) o.normalizeObservations = true;
    if (f->noNormalize) o.normalizeObservations = false;
    o.selectSeeds = sim::parseSeeds(f->selectSeeds, "--select-seeds");
    o.reportSeeds = sim::parseSeeds(f->reportSeeds, "--report-seeds");
    if (!f->shard.empty()) std::tie(o.shardIndex, o.shardCount) = rl::parseShard(f->shard);
    o.threads = f->threads;
    if (f->threadsPerRun) o.threadsPerRun = *f->threadsPerRun;
    if (f->threadsPerRun && *f->threadsPerRun > 1 &&
        std::none_of(o.algos.begin(), o.algos.end(),
                     [](const std::string& a) { return a == "sac" || a == "td3"; }))
      userError(nullptr, {}, "E-usage",
                fmt::format("--threads-per-run {} applies to SAC and TD3 (their gradient steps "
                            "split over two threads); {} runs on one",
                            *f->threadsPerRun, fmt::join(o.algos, ", ")));
    o.out = f->out;
    o.plot = !f->noPlot;
    o.log = &std::cerr;
    for (const auto& a : o.algos)
      rl::presetGrid(o.preset, o.env, a); // validates early
    rl::ExperimentResult r =
        f->merge.empty() ? rl::runExperiment(o) : rl::mergeExperiments(f->merge, o);
    int diverged = 0;
    for (const auto& run : r.runs)
      diverged += run.diverged;
    if (o.shardCount > 1) {
      std::cout << fmt::format("train: shard {}/{}: {} in {}; combine with --merge\n", o.shardIndex,
                               o.shardCount, plural(static_cast<long long>(r.runs.size()), "run"),
                               o.out);
    } else if (r.teacher.empty()) {
      std::cout << fmt::format("train: no run finished without diverging; see {}/results.json\n",
                               o.out);
      return 1;
    } else {
      std::cout << fmt::format(
          "train: teacher {} -> {}/best/ ({}, {} diverged); wrote "
          "{}/results.json\n",
          r.teacher, o.out, plural(static_cast<long long>(r.runs.size()), "run"), diverged, o.out);
    }
    return 0;
  };
}

} // namespace shiftlaw::tools
