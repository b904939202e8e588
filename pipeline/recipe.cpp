// The presets of `shiftlaw run` and each stage's slice of them (pipeline/recipe.h).
#include "pipeline/recipe.h"

#include "sim/baselines.h"

#include "support/diagnostics.h"
#include "trainer/sindy/search.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace shiftlaw::pipeline {

using Json = nlohmann::ordered_json;

std::vector<uint64_t> SeedRange::seeds() const {
  std::vector<uint64_t> s;
  for (uint64_t k = first; k <= last; ++k)
    s.push_back(k);
  return s;
}

std::string SeedRange::text() const {
  return fmt::format("{}..{}", first, last);
}

namespace {

/// Per plant, the fast preset: a teacher known to learn in seconds to a minute on 2 cores
/// (docs/training.md), and a search sized to the plant's episode length.
void fastFor(Recipe& r) {
  switch (r.env) {
  case sim::EnvId::Pendulum:
    // SAC at the zoo's settings on a 64x64 network: -142.7 over seeds 0..999 in 13 s.
    r.algos = {"sac"}, r.trainPreset = "zoo", r.net = std::vector<int>{64, 64};
    // Upright, the loop must decay by 5 % a step at least (issue 31: the marginal students).
    r.stability.maxSpectralRadius = 0.95;
    // And its torque should rest: the marginal student's 0.14 N m a step costs 7 a episode.
    r.chatterWeight = 50;
    // The local gain lets quintic students hold too; they must still fit the UP5K at II = 1.
    r.maxDsps = 8;
    break;
  case sim::EnvId::MountainCar:
    r.algos = {"ppo"}, r.trainPreset = "zoo", r.shapeReward = true;
    r.quant = "sbq:-6:3";
    break;
  case sim::EnvId::CartPole:
    // 500-step episodes: a tenth of the refinement, fewer ranking episodes. The teacher's
    // actions are all at a bound (push left or right), so a saturation-aware fit would censor
    // every row: fit the sign's value instead.
    r.algos = {"ppo"}, r.trainPreset = "zoo", r.saturationAware = false;
    r.rolloutEpisodes = 20; // 10,000 rows: the fits' cost grows with them
    r.rankSeeds = {2000, 2049}, r.refineSeeds = {1000, 1019};
    r.refineTop = 2, r.refineEvaluations = 200, r.maxTerms = 12;
    break;
  case sim::EnvId::DelFly: {
    // docs/training.md, "The DelFly": SAC learns a quarter-range correction to the flight PD
    // from the shaped signal, on task C with every scenario at once (the hardest of the
    // acceptance's: --perturb 0.3 --obs-noise --delay 1). The student is quadratic (a cubic of
    // five inputs has 56 terms an output) and is ranked and refined there too, for the score
    // that counts an unsettled episode as a fall (sim::searchScore).
    r.algos = {"sac"}, r.trainPreset = "zoo", r.net = std::vector<int>{64, 64};
    r.shapeReward = true;
    r.residualLaw = sim::kDelFlyFlightPd, r.residualName = "the flight PD (examples/delfly_pd.law)";
    // The delays are 5 ms and 15 ms at every control rate (1 and 3 steps at 200 Hz).
    r.learningScenario = Recipe::LearningScenario{sim::DelFly::Task::C, {0.3, 1.0, 0}, 0.005};
    r.marginScenarios = {{sim::DelFly::Task::B, {0.4, 1.0, 0}, 0.015}};
    // 500 perturbed vehicles, 10 ms late, judged by linear stability at hover: the students
    // that lose B-perturbed episodes lose those whose own loop is unstable, and 50 simulated
    // seeds hold about one of them (sim/analysis/population_stability.h). Not holding one
    // costs what a fall does.
    r.populationScenario = Recipe::LearningScenario{sim::DelFly::Task::B, {0.3, 0.0, 0}, 0.010};
    r.populationCost = 100;
    // The acceptance table; task C nominal also gets success against the start.
    r.scenarios = {
        {"task B", sim::DelFly::Task::B, {}, false},
        {"task C", sim::DelFly::Task::C, {}, true},
        {"task B, perturb 0.3, noise, delay 1", sim::DelFly::Task::B, {0.3, 1.0, 1}, false},
        {"task C, perturb 0.2, noise", sim::DelFly::Task::C, {0.2, 1.0, 0}, false}};
    r.baselineLaw = sim::kDelFlyFlightPd, r.baselineName = "flight PD";
    r.grid = "quadratic";
    r.rolloutEpisodes = 20;
    r.rankSeeds = {2000, 2049}, r.refineSeeds = {1000, 1049};
    r.refineTop = 2, r.refineEvaluations = 1500, r.maxTerms = 32;
    // Eleven refits, each refined on two scenarios, would take the sweep alone ten minutes at
    // the least budget that still quantises every coefficient in closed loop.
    r.sweepRefines = false;
    r.maxDsps = 8; // the UP5K's SB_MAC16s, both outputs, at II = 1
    break;
  }
  }
}

} // namespace

Recipe recipeFor(sim::EnvId env, const std::string& preset) {
  Recipe r;
  r.env = env;
  r.preset = preset;
  fastFor(r);
  if (preset == "fast") return r;
  bool discrete = env == sim::EnvId::CartPole;
  if (preset == "zoo") {
    r.algos =
        discrete ? std::vector<std::string>{"ppo"} : std::vector<std::string>{"ppo", "sac", "td3"};
    r.trainPreset = "zoo", r.net.reset(), r.trainSeeds = {0, 1, 2};
    r.refineTop = 8;
    return r;
  }
  if (preset == "thesis") {
    // The thesis's Table 1 grids (200k steps, [64, 64] ReLU, VecNormalize) for every
    // algorithm. The student that goes to hardware is this project's search (its Table 4 grids
    // are the thesis stage's, both ways: on raw observations they give laws that do not fit
    // the part).
    r.algos =
        discrete ? std::vector<std::string>{"ppo"} : std::vector<std::string>{"ppo", "sac", "td3"};
    r.trainPreset = "thesis", r.net.reset();
    r.refineTop = 8;
    // Table 4: STLSQ threshold 1e-5..1e2 (10), ConstrainedSR3 constraint 1e1..1e10 (5), alpha
    // 1e-5..1e5 (10); its degree-5 polynomial and (A+B)*C+D libraries.
    r.thesisTables = env != sim::EnvId::DelFly; // the thesis has no DelFly tables
    r.thesisThresholds = sindy::logspace(1e-5, 1e2, 10);
    r.thesisBounds = sindy::logspace(1e1, 1e10, 5);
    r.thesisAlphas = sindy::logspace(1e-5, 1e5, 10);
    return r;
  }
  userError(nullptr, {}, "E-usage",
            fmt::format("unknown --preset '{}' (fast, zoo or thesis)", preset));
}

sim::PlantSetup Recipe::scenarioPlant(const Scenario& s) const {
  sim::PlantSetup p = plant;
  p.delflyTask = s.task;
  p.delflyScenario = s.scenario;
  return p;
}

namespace {

/// `plant` on a learning or margin scenario, its delay in `plant`'s control steps.
sim::PlantSetup onScenario(const sim::PlantSetup& plant, const Recipe::LearningScenario& s) {
  sim::PlantSetup p = plant;
  p.delflyTask = s.task;
  p.delflyScenario = s.scenario;
  // The 1e-9 keeps 0.005 s x 200 Hz at 1 step, not 2, whatever the rounding of the product.
  int steps = static_cast<int>(std::ceil(s.delaySeconds * p.delflyControlHz - 1e-9));
  p.delflyScenario.delay = std::clamp(steps, 0, sim::DelFlyScenario::kMaxDelay);
  return p;
}

} // namespace

sim::PlantSetup Recipe::learningPlant() const {
  return learningScenario ? onScenario(plant, *learningScenario) : plant;
}

sim::StabilityPopulation Recipe::population() const {
  if (!populationScenario) return {};
  return {onScenario(plant, *populationScenario), populationSeeds.seeds(), populationCost};
}

std::vector<sim::PlantSetup> Recipe::marginPlants() const {
  std::vector<sim::PlantSetup> out;
  for (const LearningScenario& m : marginScenarios)
    out.push_back(onScenario(plant, m));
  return out;
}

Json plantJson(const sim::PlantSetup& p) {
  const sim::DelFlyScenario& sc = p.delflyScenario;
  return {{"task", sim::taskName(p.delflyTask)},
          {"control_hz", p.delflyControlHz},
          {"perturb", sc.perturb},
          {"obs_noise_scale", sc.obsNoiseScale},
          {"delay", sc.delay}};
}

} // namespace shiftlaw::pipeline
