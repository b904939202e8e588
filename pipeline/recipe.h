// What `shiftlaw run` does for one plant and preset: every setting of every stage, in one plain
// struct whose defaults are the fast preset's. Presets (docs/tutorial.md):
//   fast    the default: one teacher, the student search with closed-loop refinement, minutes;
//   zoo     every algorithm the plant can use at rl-baselines3-zoo's settings over three
//           training seeds, a wider refinement;
//   thesis  the seed thesis's grids and its 10-episode selection (docs/tutorial.md says how
//           long it takes).
// A stage's cache key holds exactly its own section (its StageSpec's options), so changing one
// setting redoes the stages that read it and those after them, nothing before.
#pragma once

#include "sim/analysis/population_stability.h"
#include "sim/analysis/stability_gate.h"
#include "sim/plant_setup.h"
#include "sim/plants/registry.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace shiftlaw::pipeline {

/// Seeds A..B inclusive, as the CLI writes them.
struct SeedRange {
  uint64_t first = 0, last = 0;
  std::vector<uint64_t> seeds() const;
  std::string text() const; ///< "0..999"
};

struct Recipe {
  sim::EnvId env = sim::kDefaultEnv;
  std::string preset = "fast";
  sim::PlantSetup plant; ///< every reported number is on this plant (the --task, --perturb, ...)
  /// The DelFly's learning scenario, when it is not `plant`'s: the teacher trains on it, its
  /// rollout runs on it, and the student is ranked and refined on it (at `plant`'s control rate).
  struct LearningScenario {
    sim::DelFly::Task task = sim::DelFly::Task::C;
    sim::DelFlyScenario scenario; ///< its delay is delaySeconds', in `plant`'s control steps
    /// The command delay in seconds, so every control rate learns and is ranked against the
    /// same physical latency (issue 31: 3 steps are 15 ms at 200 Hz but 6 ms at 500 Hz):
    /// ceil(delaySeconds x rate) control steps, at most DelFlyScenario::kMaxDelay.
    double delaySeconds = 0;
  };
  std::optional<LearningScenario> learningScenario;
  /// `plant`, or `plant` with the learning scenario.
  sim::PlantSetup learningPlant() const;
  /// Harder scenarios the student's ranking and refinement also score on, beside the learning
  /// one (sindy::DistillOptions::marginPlants): a stability margin.
  std::vector<LearningScenario> marginScenarios;
  std::vector<sim::PlantSetup> marginPlants() const;

  // scenarios: every controller on each of these (at `plant`'s control rate), beside the
  // baseline law (its text); none for most plants.
  struct Scenario {
    std::string name;
    sim::DelFly::Task task = sim::DelFly::Task::B;
    sim::DelFlyScenario scenario;
    bool successByStart = false; ///< also tabulate success against |theta0| and |q0|
  };
  std::vector<Scenario> scenarios;
  std::string baselineLaw, baselineName;
  sim::PlantSetup scenarioPlant(const Scenario& s) const;

  // train: rl::runExperiment
  std::vector<std::string> algos{"sac"};
  std::string trainPreset = "zoo";
  std::vector<uint64_t> trainSeeds{0};
  std::optional<std::vector<int>> net;
  std::optional<long> steps;
  bool shapeReward = false; ///< the plant's default shaping (the true reward is reported)
  /// Residual learning (trainer/rl/prior.h): the teacher learns a correction to this law (its
  /// text, named residualName); empty: the teacher is the whole controller.
  std::string residualLaw, residualName;
  double residualRange = 0.25;
  SeedRange selectSeeds{1000, 1199};

  // rollout: the teacher's episodes as the distiller's data
  long rolloutEpisodes = 100;
  uint64_t rolloutFirstSeed = 100000;

  // distill: sindy::searchStudents
  std::string grid = "students";
  std::string quant = "sbq:-6:7";
  int maxTerms = 16;
  int maxDsps = 0; ///< > 0: the search skips students that need more DSP blocks
  bool saturationAware = true;
  SeedRange rankSeeds{2000, 2199};   ///< ranks the candidates
  SeedRange refineSeeds{1000, 1099}; ///< closed-loop refinement trains on these
  int refineTop = 4, refineEvaluations = 2000;
  /// A student must hold the plant with margin (sim/analysis/stability_gate.h): the search
  /// rejects, and the refinement never tries, a law outside these. Off (0) where the plant has
  /// no operating point.
  sim::StabilityLimit stability;
  /// Vehicles the ranking and the refinement also judge by linear stability, one a seed
  /// (sim::StabilityPopulation): this scenario's perturbation and delay, each vehicle not held
  /// costing populationCost. None where the plant has no perturbed vehicles.
  std::optional<LearningScenario> populationScenario;
  SeedRange populationSeeds{3000, 3499};
  double populationCost = 0;
  sim::StabilityPopulation population() const;
  /// The candidates' score less this x the hold window's mean |du| a step (sim::searchScore).
  double chatterWeight = 0;

  // compile, synth
  std::string target = "ice40up5k";
  int synthSeeds = 3;

  // sweep: the winner refitted at other SBQ ranges (PTQ and QAT) and port precisions
  std::vector<std::string> sweepRanges{"-8:7", "-6:7", "-6:3", "-3:3", "-2:2"};
  std::vector<int> sweepFracBits{3, 4, 6, 8, 10, 12};
  /// A refined winner's refits are refined too; false where that takes too long (the DelFly's,
  /// a minute a point): the refits are then the fit alone, and the report says so.
  bool sweepRefines = true;

  // eval, cosim, sweep: every reported number is over these
  SeedRange reportSeeds{0, 999};

  // thesis (preset thesis only): the seed thesis's Tables 3, 5 and 6 by its own method beside
  // the corrected one, over its Table 4 grids (pipeline/stage_thesis.cpp)
  bool thesisTables = false;
  SeedRange thesisTeacherTrials{1000, 1009}; ///< its Table 3: 10 episodes
  SeedRange thesisTrials{0, 9};              ///< its Table 6: 10 rollouts
  std::string thesisQuant = "sbq:-6:3";      ///< its 4 integer and 6 fractional bits
  std::vector<std::string> thesisLibraries{"poly:5", "hw:1"};
  std::vector<double> thesisThresholds, thesisAlphas, thesisBounds; ///< Table 4
};

/// The recipe of `preset` (fast, zoo or thesis) for `env`; a UserError (E-usage) otherwise.
Recipe recipeFor(sim::EnvId env, const std::string& preset);

/// The DelFly's set-up as the cache keys and run.json write it (task, rate, scenario).
nlohmann::ordered_json plantJson(const sim::PlantSetup& plant);

} // namespace shiftlaw::pipeline
