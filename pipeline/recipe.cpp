// The presets of `shiftlaw run` and each stage's slice of them (pipeline/recipe.h).
#include "pipeline/recipe.h"

#include "support/diagnostics.h"
#include "trainer/sindy/search.h"

#include <fmt/format.h>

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

const std::vector<std::string>& stageNames() {
  static const std::vector<std::string> names{"train",  "rollout", "distill", "compile",
                                              "verify", "synth",   "cosim",   "eval",
                                              "sweep",  "thesis",  "report"};
  return names;
}

const std::vector<std::string>& upstreamOf(const std::string& stage) {
  static const std::map<std::string, std::vector<std::string>> up{
      {"train", {}},
      {"rollout", {"train"}},
      {"distill", {"rollout"}},
      {"compile", {"distill"}},
      {"verify", {"compile"}},
      {"synth", {"compile"}},
      {"cosim", {"compile"}},
      {"eval", {"train", "distill"}},
      {"sweep", {"rollout", "distill"}},
      {"thesis", {"train", "rollout"}},
      {"report",
       {"train", "distill", "compile", "verify", "synth", "cosim", "eval", "sweep", "thesis"}}};
  return up.at(stage);
}

namespace {

/// Per plant, the fast preset: a teacher known to learn in seconds to a minute on 2 cores
/// (docs/training.md), and a search sized to the plant's episode length.
void fastFor(Recipe& r) {
  switch (r.env) {
  case sim::EnvId::Pendulum:
    // SAC at the zoo's settings on a 64x64 network: -142.7 over seeds 0..999 in 13 s.
    r.algos = {"sac"}, r.trainPreset = "zoo", r.net = std::vector<int>{64, 64};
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
  case sim::EnvId::DelFly:
    // Eight observations: the sparsest fits of the grid have about 23 terms.
    r.algos = {"sac"}, r.trainPreset = "zoo";
    r.rolloutEpisodes = 20;
    r.rankSeeds = {2000, 2049}, r.refineSeeds = {1000, 1019};
    r.refineTop = 2, r.refineEvaluations = 200, r.maxTerms = 32;
    break;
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

Json plantJson(const sim::PlantSetup& p) {
  const sim::DelFlyScenario& sc = p.delflyScenario;
  return {{"task", sim::taskName(p.delflyTask)},
          {"control_hz", p.delflyControlHz},
          {"perturb", sc.perturb},
          {"obs_noise_scale", sc.obsNoiseScale},
          {"delay", sc.delay}};
}

Json stageOptions(const Recipe& r, const std::string& stage) {
  Json j;
  j["env"] = sim::envName(r.env);
  if (r.env == sim::EnvId::DelFly) j["plant"] = plantJson(r.plant);
  if (stage == "train") {
    j["algos"] = r.algos;
    j["preset"] = r.trainPreset;
    j["seeds"] = r.trainSeeds;
    j["net"] = r.net ? Json(*r.net) : Json();
    j["steps"] = r.steps ? Json(*r.steps) : Json();
    j["shape_reward"] = r.shapeReward;
    j["select_seeds"] = r.selectSeeds.text();
    j["report_seeds"] = r.reportSeeds.text();
  } else if (stage == "rollout") {
    j["episodes"] = r.rolloutEpisodes;
    j["first_seed"] = r.rolloutFirstSeed;
  } else if (stage == "distill") {
    j["grid"] = r.grid;
    j["quant"] = r.quant;
    j["max_terms"] = r.maxTerms;
    j["saturation_aware"] = r.saturationAware;
    j["rank_seeds"] = r.rankSeeds.text();
    j["refine_seeds"] = r.refineSeeds.text();
    j["refine_top"] = r.refineTop;
    j["refine_evaluations"] = r.refineEvaluations;
  } else if (stage == "compile") {
    j["target"] = r.target;
  } else if (stage == "synth") {
    j["seeds"] = r.synthSeeds;
  } else if (stage == "cosim" || stage == "eval") {
    j["report_seeds"] = r.reportSeeds.text();
  } else if (stage == "sweep") {
    j["ranges"] = r.sweepRanges;
    j["frac_bits"] = r.sweepFracBits;
    j["quant"] = r.quant;
    j["saturation_aware"] = r.saturationAware;
    j["refine_seeds"] = r.refineSeeds.text();
    j["refine_evaluations"] = r.refineEvaluations;
    j["report_seeds"] = r.reportSeeds.text();
  } else if (stage == "thesis") {
    j["tables"] = r.thesisTables;
    if (r.thesisTables) {
      j["teacher_trials"] = r.thesisTeacherTrials.text();
      j["trials"] = r.thesisTrials.text();
      j["quant"] = r.thesisQuant;
      j["libraries"] = r.thesisLibraries;
      j["thresholds"] = r.thesisThresholds;
      j["alphas"] = r.thesisAlphas;
      j["bounds"] = r.thesisBounds;
      j["rank_seeds"] = r.rankSeeds.text();
      j["report_seeds"] = r.reportSeeds.text();
      j["rollout"] = {r.rolloutEpisodes, r.rolloutFirstSeed};
      j["shape_reward"] = r.shapeReward;
    }
  } else if (stage == "report") {
    j["preset"] = r.preset;
    j["target"] = r.target;
    j["report_seeds"] = r.reportSeeds.text();
  }
  return j;
}

} // namespace shiftlaw::pipeline
