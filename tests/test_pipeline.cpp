// The pieces of `shiftlaw run` that need no plant: the stage cache's protocol (reuse, redo,
// damage detection, interruption), the recipe's stage keys, the progress lines and the
// report's signed-digit forms.
#include "pipeline/recipe.h"
#include "pipeline/report.h"
#include "pipeline/stage_cache.h"
#include "pipeline/stage_display.h"
#include "pipeline/stages.h"
#include "support/diagnostics.h"
#include "tests/support/run.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace shiftlaw::pipeline {
namespace {

namespace fs = std::filesystem;

StageKey key(const std::string& stage, int option, std::map<std::string, std::string> inputs = {}) {
  StageKey k;
  k.stage = stage;
  k.options = {{"option", option}, {"name", "x"}};
  k.inputs = std::move(inputs);
  return k;
}

/// A stage body that writes two files and counts its calls.
std::function<Json(const std::string&)> body(int& calls, const std::string& text = "a") {
  return [&calls, text](const std::string& work) {
    ++calls;
    std::ofstream(fs::path(work) / "out.txt") << text;
    fs::create_directories(fs::path(work) / "sub");
    std::ofstream(fs::path(work) / "sub" / "more.txt") << "more";
    fs::create_directories(fs::path(work) / ".cache");
    std::ofstream(fs::path(work) / ".cache" / "tool.o") << "a build cache";
    return Json{{"fact", 1}};
  };
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const UserError& e) {
    return e.what();
  }
  return "";
}

TEST(StageCache, AFinishedStageIsReusedOnlyWithTheSameKey) {
  fs::path dir = testing::scratchDir("cache-reuse");
  StageCache cache(dir.string());
  int calls = 0;
  Manifest m = cache.run(key("train", 1), body(calls));
  EXPECT_EQ(calls, 1);
  ASSERT_TRUE(fs::exists(dir / "train" / "manifest.json"));
  EXPECT_FALSE(fs::exists(dir / ".work" / "train"));
  // Dot-directories are tools' caches, not outputs.
  EXPECT_EQ(m.outputs.size(), 2u);
  EXPECT_TRUE(m.outputs.count("out.txt") && m.outputs.count("sub/more.txt"));
  std::optional<Manifest> again = cache.reusable(key("train", 1));
  ASSERT_TRUE(again);
  EXPECT_EQ(again->digest(), m.digest());
  EXPECT_EQ(again->facts["fact"], 1);
  EXPECT_FALSE(cache.reusable(key("train", 2)));                   // an option changed
  EXPECT_FALSE(cache.reusable(key("train", 1, {{"up", "0123"}}))); // an input changed
  // The key compares by content, not by the order its fields were written in.
  StageKey reordered = key("train", 1);
  reordered.options = {{"name", "x"}, {"option", 1}};
  EXPECT_TRUE(cache.reusable(reordered));
}

TEST(StageCache, AStageWrittenByAnotherBuildIsRedone) {
  fs::path dir = testing::scratchDir("cache-build");
  StageCache cache(dir.string());
  int calls = 0;
  cache.run(key("train", 1), body(calls));
  EXPECT_EQ(cache.load("train")->version, buildIdentity());
  EXPECT_TRUE(buildIdentity().starts_with(std::string(SHIFTLAW_VERSION) + "+"));
  // Rewrite the manifest as another build would have (with a consistent self hash): the
  // stage is not reused, though nothing else differs.
  fs::path manifest = dir / "train" / "manifest.json";
  nlohmann::json j = nlohmann::json::parse(testing::readFile(manifest));
  j["version"] = std::string(SHIFTLAW_VERSION) + "+0000000000000000";
  j.erase("self");
  j["self"] = contentHashHex(j.dump());
  std::ofstream(manifest) << j.dump(2);
  EXPECT_FALSE(cache.reusable(key("train", 1)));
}

TEST(StageCache, TheDigestFollowsTheOutputsContent) {
  fs::path dir = testing::scratchDir("cache-digest");
  StageCache cache(dir.string());
  int calls = 0;
  std::string a = cache.run(key("s", 1), body(calls, "a")).digest();
  std::string same = cache.run(key("s", 1), body(calls, "a")).digest();
  std::string b = cache.run(key("s", 1), body(calls, "b")).digest();
  EXPECT_EQ(a, same);
  EXPECT_NE(a, b);
  EXPECT_EQ(testing::readFile(dir / "s" / "out.txt"), "b"); // redone in place
}

TEST(StageCache, AChangedOutputFileIsAUserError) {
  fs::path dir = testing::scratchDir("cache-changed");
  StageCache cache(dir.string());
  int calls = 0;
  cache.run(key("compile", 1), body(calls));
  std::ofstream(dir / "compile" / "out.txt") << "edited";
  std::string e = errorOf([&] { cache.reusable(key("compile", 1)); });
  EXPECT_NE(e.find("out.txt' changed after the compile stage wrote it"), std::string::npos) << e;
  EXPECT_NE(e.find("--force compile"), std::string::npos) << e;
  fs::remove(dir / "compile" / "sub" / "more.txt");
  std::ofstream(dir / "compile" / "out.txt") << "a";
  e = errorOf([&] { cache.reusable(key("compile", 1)); });
  EXPECT_NE(e.find("more.txt' is missing"), std::string::npos) << e;
}

TEST(StageCache, AManifestEditedByHandIsAUserError) {
  fs::path dir = testing::scratchDir("cache-edited");
  StageCache cache(dir.string());
  int calls = 0;
  cache.run(key("synth", 1), body(calls));
  fs::path manifest = dir / "synth" / "manifest.json";
  std::string text = testing::readFile(manifest);
  // Someone "fixes" the options so that a changed setting looks cached.
  size_t at = text.find("\"option\": 1");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 11, "\"option\": 2");
  std::ofstream(manifest) << text;
  std::string e = errorOf([&] { cache.reusable(key("synth", 2)); });
  EXPECT_NE(e.find("edited by hand"), std::string::npos) << e;
}

TEST(StageCache, AManifestThatDoesNotParseIsALocatedError) {
  fs::path dir = testing::scratchDir("cache-broken");
  StageCache cache(dir.string());
  int calls = 0;
  cache.run(key("verify", 1), body(calls));
  fs::path manifest = dir / "verify" / "manifest.json";
  std::ofstream(manifest)
      << "{\n  \"format\": \"shiftlaw-stage-manifest\",\n  \"stage\": verify\n}\n";
  std::string e = errorOf([&] { cache.reusable(key("verify", 1)); });
  // Line 3, column 12: the unquoted word.
  EXPECT_NE(e.find(manifest.string() + ":3:12: error: invalid JSON"), std::string::npos) << e;
  EXPECT_NE(e.find("--force verify"), std::string::npos) << e;
  fs::remove(manifest);
  e = errorOf([&] { cache.reusable(key("verify", 1)); });
  EXPECT_NE(e.find("has no manifest.json"), std::string::npos) << e;
}

TEST(StageCache, AnInterruptedStageLeavesNothingThatLooksDone) {
  fs::path dir = testing::scratchDir("cache-interrupted");
  StageCache cache(dir.string());
  int calls = 0;
  cache.run(key("distill", 1), body(calls, "old"));
  // The redo fails half-way (as a kill would stop it): the finished stage stays as it was.
  EXPECT_THROW(cache.run(key("distill", 2),
                         [](const std::string& work) -> Json {
                           std::ofstream(fs::path(work) / "out.txt") << "half";
                           throw std::runtime_error("interrupted");
                         }),
               std::runtime_error);
  EXPECT_EQ(testing::readFile(dir / "distill" / "out.txt"), "old");
  EXPECT_TRUE(cache.reusable(key("distill", 1)));
  EXPECT_FALSE(cache.reusable(key("distill", 2)));
  EXPECT_TRUE(fs::exists(dir / ".work" / "distill"));
  cache.clearLeftovers();
  EXPECT_FALSE(fs::exists(dir / ".work"));
}

// Every stage that computes a fixed-point number computes the target's: the student's search, the
// sweep, the thesis's corrected picks and the compile key on it; nothing upstream of them does.
TEST(Recipe, ATargetChangesTheKeysOfEveryStageThatComputesItsFixedPoint) {
  Recipe a = recipeFor(sim::EnvId::Pendulum, "thesis"), b = a;
  b.target = "ice40hx8k";
  for (const std::string& stage : stageNames()) {
    bool differs = stageOptions(a, stage) != stageOptions(b, stage);
    EXPECT_EQ(differs, stage == "distill" || stage == "sweep" || stage == "thesis" ||
                           stage == "compile" || stage == "report")
        << stage;
  }
  // What follows compile is redone through its inputs: each names its upstream stages.
  for (const char* stage : {"verify", "synth", "cosim"})
    EXPECT_EQ(upstreamOf(stage), std::vector<std::string>{"compile"}) << stage;
}

// The DelFly's student is scored on a margin scenario beside the learning one; changing it redoes
// the student's stages and nothing upstream of them.
TEST(Recipe, TheDelFlysMarginScenarioKeysOnlyTheStudentsStages) {
  Recipe a = recipeFor(sim::EnvId::DelFly, "fast"), b = a;
  ASSERT_EQ(a.marginPlants().size(), 1u);
  sim::PlantSetup m = a.marginPlants()[0];
  EXPECT_GT(m.delflyScenario.delay, a.learningPlant().delflyScenario.delay);
  EXPECT_EQ(m.delflyControlHz, a.plant.delflyControlHz); // at the run's control rate
  b.marginScenarios.clear();
  for (const std::string& stage : stageNames()) {
    bool differs = stageOptions(a, stage) != stageOptions(b, stage);
    EXPECT_EQ(differs, stage == "distill" || stage == "sweep") << stage;
  }
  EXPECT_TRUE(recipeFor(sim::EnvId::Pendulum, "fast").marginPlants().empty());
}

// The DelFly's population of perturbed vehicles keys the student's stages and the analysis
// (which counts them on the report seeds), nothing upstream; its delay is 10 ms at every rate.
TEST(Recipe, TheDelFlysPopulationKeysTheStudentsStagesAndTheAnalysis) {
  Recipe a = recipeFor(sim::EnvId::DelFly, "fast"), b = a;
  sim::StabilityPopulation p = a.population();
  ASSERT_TRUE(p.enabled());
  EXPECT_EQ(p.seeds.size(), 500u);
  EXPECT_EQ(p.setup.delflyScenario.delay, 2);
  EXPECT_EQ(p.setup.delflyScenario.obsNoiseScale, 0); // a linearisation has no noise
  for (uint64_t s : p.seeds) // apart from the report's and the training seeds
    EXPECT_TRUE(s > a.reportSeeds.last && (s < a.refineSeeds.first || s > a.refineSeeds.last) &&
                (s < a.rankSeeds.first || s > a.rankSeeds.last))
        << s;
  b.populationScenario.reset();
  for (const std::string& stage : stageNames()) {
    bool differs = stageOptions(a, stage) != stageOptions(b, stage);
    EXPECT_EQ(differs, stage == "distill" || stage == "sweep" || stage == "analyze") << stage;
  }
  a.plant.delflyControlHz = 500;
  EXPECT_EQ(a.population().setup.delflyScenario.delay, 5);
  EXPECT_FALSE(recipeFor(sim::EnvId::Pendulum, "fast").population().enabled());
}

// The learning and margin scenarios' delays are physical: 5 ms and 15 ms are 1 and 3 control
// steps at 200 Hz, and at 500 Hz (2.5 and 7.5 steps) rounded up to 3 and 8, never fewer.
TEST(Recipe, TheDelFlysScenarioDelaysAreSecondsAtEveryControlRate) {
  Recipe r = recipeFor(sim::EnvId::DelFly, "fast");
  EXPECT_EQ(r.learningPlant().delflyScenario.delay, 1);
  EXPECT_EQ(r.marginPlants().at(0).delflyScenario.delay, 3);
  r.plant.delflyControlHz = 500;
  EXPECT_EQ(r.learningPlant().delflyScenario.delay, 3);
  EXPECT_EQ(r.marginPlants().at(0).delflyScenario.delay, 8);
  r.plant.delflyControlHz = 100;
  EXPECT_EQ(r.learningPlant().delflyScenario.delay, 1); // 0.5 steps: at least the latency
  EXPECT_EQ(r.marginPlants().at(0).delflyScenario.delay, 2);
}

// The stage table is the one list of stages: each reads only stages before it, and its key
// starts with the plant it runs on, so a stage added as one row keys and orders itself.
TEST(StageTable, EveryStageReadsEarlierStagesAndKeysOnItsPlant) {
  const auto& table = stageTable();
  ASSERT_EQ(table.size(), stageNames().size());
  std::vector<std::string> seen;
  for (const StageSpec& s : table) {
    for (const std::string& up : s.upstream)
      EXPECT_NE(std::find(seen.begin(), seen.end(), up), seen.end())
          << s.name << " reads " << up << ", which does not run before it";
    seen.push_back(s.name);
    EXPECT_FALSE(s.what.empty()) << s.name;
    for (sim::EnvId env : {sim::EnvId::Pendulum, sim::EnvId::DelFly}) {
      Json key = s.options(recipeFor(env, "fast"));
      EXPECT_EQ(key.begin().key(), "env") << s.name;
      EXPECT_EQ(key["env"], sim::envName(env)) << s.name;
      EXPECT_EQ(key.contains("plant"), env == sim::EnvId::DelFly) << s.name;
    }
    EXPECT_NO_THROW(s.summary(Facts::object())) << s.name << ": a summary of no facts";
  }
  // The report reads every stage but itself; nothing reads the report.
  EXPECT_EQ(stageSpec("report").upstream.size(), table.size() - 2 /* itself, rollout */);
  EXPECT_EQ(table.back().name, "report");
}

TEST(Recipe, UnknownPresetsAreUserErrors) {
  EXPECT_THROW(recipeFor(sim::EnvId::Pendulum, "quick"), UserError);
  for (const char* preset : {"fast", "zoo", "thesis"})
    EXPECT_EQ(recipeFor(sim::EnvId::CartPole, preset).algos, std::vector<std::string>{"ppo"});
}

TEST(StageDisplay, PlainLinesOutsideATerminal) {
  std::ostringstream out;
  StageDisplay d(out, false, 10);
  d.begin(3, "distill", "searching");
  for (int k = 1; k <= 8; ++k)
    d.progress(k, 8, "best -150");
  d.done(39.3, "7 terms");
  d.cached(4, "compile", 0.04, "7 DSP multiplies");
  EXPECT_EQ(out.str(), "[3/10] distill  searching\n"
                       "[3/10] distill  25 % (2/8), best -150, ETA -\n"
                       "[3/10] distill  50 % (4/8), best -150, ETA -\n"
                       "[3/10] distill  75 % (6/8), best -150, ETA -\n"
                       "[3/10] distill  done in 39.3 s: 7 terms\n"
                       "[4/10] compile  cached (took 0.04 s): 7 DSP multiplies\n");
}

TEST(Report, CoefficientsAsSignedPowersOfTwo) {
  // By hand: 120 = 128 - 8, 192 = 256 - 64, -18 = -(16 + 2), 0.75 = 1 - 1/4, 5 = 4 + 1.
  EXPECT_EQ(signedDigitForm(120), "2^7 - 2^3");
  EXPECT_EQ(signedDigitForm(192), "2^8 - 2^6");
  EXPECT_EQ(signedDigitForm(-18), "-2^4 - 2^1");
  EXPECT_EQ(signedDigitForm(0.75), "2^0 - 2^-2");
  EXPECT_EQ(signedDigitForm(5), "2^2 + 2^0");
  EXPECT_EQ(signedDigitForm(0), "0");
}

// A run with acceptance scenarios (the DelFly's) says how often the RTL student succeeds on each,
// beside the baseline; one scenario whose RTL left the fixed-point model says so.
TEST(Report, TheVerdictOfARunWithScenariosQuotesSuccessRates) {
  RunSummary s;
  s.env = "delfly";
  s.preset = "fast";
  s.target = "ice40up5k";
  s.teacherAlgo = "sac";
  s.reportSeeds = "0..999";
  s.terms = 13;
  s.coefficients = "sbq";
  s.rtlEqualsFixed = true;
  s.rtlMinusTeacher = 0.01;
  s.dsp = 5;
  s.dspAvailable = 8;
  s.logicCells = 900;
  s.fmaxMhz = 38.25;
  s.latencyCycles = 10;
  s.scenarios = RunSummary::Scenarios{"flight PD", {}};
  s.scenarios->rows.push_back(
      {"task B", 1.0, std::nullopt, 0.995, std::nullopt, std::nullopt, std::nullopt, true});
  s.scenarios->rows.push_back(
      {"task C", 0.916, std::nullopt, 0.898, std::nullopt, std::nullopt, std::nullopt, true});
  std::string v = verdictText(s);
  EXPECT_NE(v.find("100.0 % of task B (flight PD 99.5 %), 91.6 % of task C (flight PD 89.8 %)"),
            std::string::npos)
      << v;
  EXPECT_NE(v.find("13-term sbq student of the SAC teacher"), std::string::npos) << v;
  EXPECT_NE(v.find("equals the fixed-point model on every step, on 5 of 8 DSPs"), std::string::npos)
      << v;
  s.scenarios->rows[1].rtlEqualsFixed = false;
  EXPECT_NE(verdictText(s).find("NOT on every step"), std::string::npos);
}

} // namespace
} // namespace shiftlaw::pipeline
