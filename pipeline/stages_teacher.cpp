// The teacher's stages: train, rollout, and eval (the teacher and the float student on the
// report seeds).
#include "compiler/driver/compile.h"
#include "pipeline/prior_law.h"
#include "pipeline/stages.h"
#include "sim/controllers.h"
#include "sim/episode.h"
#include "sim/plot.h"
#include "support/atomic_file.h"
#include "trainer/rl/evaluate.h"
#include "trainer/rl/experiment.h"
#include "trainer/rl/rollout.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <filesystem>

namespace shiftlaw::pipeline {

namespace fs = std::filesystem;

std::string StageContext::input(const std::string& stage, const std::string& file) const {
  fs::path p = fs::path(runDir) / stage;
  return (file.empty() ? p : p / file).string();
}

namespace {

/// The teacher's plant: for training (the learning scenario, the shaping and the residual's
/// law) or for the report's numbers (the recipe's plant; a residual policy carries its law).
rl::EnvOptions envOptions(const Recipe& r, bool training) {
  rl::EnvOptions eo;
  eo.shapeReward = r.shapeReward;
  eo.plant = training ? r.learningPlant() : r.plant;
  if (training && !r.residualLaw.empty())
    eo.prior = priorFromLaw(r.residualName, r.residualLaw, r.env, r.residualRange);
  return eo;
}

} // namespace

Facts runTrain(const StageContext& c) {
  const Recipe& r = c.recipe;
  rl::ExperimentOptions o;
  o.env = r.env;
  o.envOptions = envOptions(r, true);
  o.algos = r.algos;
  o.preset = r.trainPreset;
  o.seeds = r.trainSeeds;
  o.steps = r.steps;
  o.net = r.net;
  o.selectSeeds = r.selectSeeds.seeds();
  o.reportSeeds = r.reportSeeds.seeds();
  o.threads = c.threads;
  o.out = c.work;
  o.log = &c.log;
  o.onProgress = c.progress;
  rl::ExperimentResult result = rl::runExperiment(o);
  if (result.teacher.empty())
    throw CheckFailed(fmt::format("train: every run diverged (see {}/results.json)", c.work));
  Facts f;
  f["teacher"] = result.teacher;
  f["runs"] = result.runs.size();
  for (const auto& run : result.runs)
    if (run.name == result.teacher) f["select_mean"] = run.selectMean;
  return f;
}

Facts runRollout(const StageContext& c) {
  rl::Policy teacher = rl::Policy::load(c.input("train", "best"));
  rl::RolloutOptions o;
  o.episodes = c.recipe.rolloutEpisodes;
  o.firstSeed = c.recipe.rolloutFirstSeed;
  o.plant = c.recipe.learningPlant();
  rl::RolloutData data = rl::recordRollout(teacher, o);
  writeFileAtomic((fs::path(c.work) / "rollout.csv").string(), data.csv);
  Facts f;
  f["episodes"] = o.episodes;
  f["first_seed"] = o.firstSeed;
  f["mean_return"] = data.meanReturn;
  return f;
}

Facts runEval(const StageContext& c) {
  const Recipe& r = c.recipe;
  std::vector<uint64_t> seeds = r.reportSeeds.seeds();
  rl::Policy teacher = rl::Policy::load(c.input("train", "best"));
  std::vector<sim::EpisodeRecord> t =
      rl::evaluatePolicy(teacher, seeds, envOptions(r, false), c.threads);
  if (c.progress) c.progress(1, 2, "teacher");
  std::string studentFile = c.input("distill", "student.law");
  runtime::ExpandedLaw student =
      exactLaw(studentFile, SourceFile::load(studentFile).text(), CompileOptions{});
  std::string trajectory;
  std::vector<sim::EpisodeRecord> s = sim::withPlant(r.env, r.plant, [&](auto prototype) {
    // The teacher's first episode, for the report's trajectory plot beside the students'.
    sim::TrajectoryLog log;
    rl::PolicyController controller{&teacher};
    sim::runEpisode(prototype, controller, seeds.front(), &log);
    trajectory = sim::trajectoryCsv(r.env, {{"teacher", &log}});
    return sim::evaluate(
        prototype,
        [&] { return std::make_unique<sim::FloatLaw>(sim::FloatLaw::fromLawImpl(student, false)); },
        seeds, c.threads);
  });
  if (c.progress) c.progress(2, 2, "float student");
  const char* env = sim::envName(r.env);
  writeFileAtomic((fs::path(c.work) / "teacher.json").string(), sim::summaryJson(env, "policy", t));
  writeFileAtomic((fs::path(c.work) / "student_float.json").string(),
                  sim::summaryJson(env, "float", s));
  writeFileAtomic((fs::path(c.work) / "teacher_trajectory.csv").string(), trajectory);
  Facts f;
  f["teacher_mean"] = sim::summarize(t).mean;
  f["student_float_mean"] = sim::summarize(s).mean;
  f["seeds"] = r.reportSeeds.text();
  return f;
}

namespace {

Json trainOptions(const Recipe& r) {
  Json j = plantOptions(r, {.learning = true});
  j["residual"] = r.residualLaw;
  j["residual_range"] = r.residualRange;
  j["algos"] = r.algos;
  j["preset"] = r.trainPreset;
  j["seeds"] = r.trainSeeds;
  j["net"] = r.net ? Json(*r.net) : Json();
  j["steps"] = r.steps ? Json(*r.steps) : Json();
  j["shape_reward"] = r.shapeReward;
  j["select_seeds"] = r.selectSeeds.text();
  j["report_seeds"] = r.reportSeeds.text();
  return j;
}

std::string trainSummary(const Facts& f) {
  return fmt::format("teacher {} (selection mean {})", f.value("teacher", ""),
                     returnText(f.value("select_mean", 0.0)));
}

Json rolloutOptions(const Recipe& r) {
  Json j = plantOptions(r, {.learning = true});
  j["episodes"] = r.rolloutEpisodes;
  j["first_seed"] = r.rolloutFirstSeed;
  return j;
}

std::string rolloutSummary(const Facts& f) {
  return fmt::format("{} episodes, mean return {}", f.value("episodes", 0),
                     returnText(f.value("mean_return", 0.0)));
}

Json evalOptions(const Recipe& r) {
  Json j = plantOptions(r);
  j["report_seeds"] = r.reportSeeds.text();
  return j;
}

std::string evalSummary(const Facts& f) {
  return fmt::format("teacher {}, float student {}", returnText(f.value("teacher_mean", 0.0)),
                     returnText(f.value("student_float_mean", 0.0)));
}

} // namespace

const StageSpec& trainStage() {
  static const StageSpec s{"train",      {},       "training the teacher",
                           trainOptions, runTrain, trainSummary};
  return s;
}

const StageSpec& rolloutStage() {
  static const StageSpec s{"rollout",      {"train"},  "recording the teacher's episodes",
                           rolloutOptions, runRollout, rolloutSummary};
  return s;
}

const StageSpec& evalStage() {
  static const StageSpec s{
      "eval",  {"train", "distill"}, "evaluating the teacher and the float student", evalOptions,
      runEval, evalSummary};
  return s;
}

} // namespace shiftlaw::pipeline
