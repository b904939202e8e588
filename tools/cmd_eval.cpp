// shiftlaw eval: closed-loop episodes of a law (float, fixed or rtl) on a plant.
#include "compiler/driver/compile.h"
#include "sim/controllers.h"
#include "sim/episode.h"
#include "sim/native_model.h"
#include "sim/rtl/rtl_model.h"
#include "support/atomic_file.h"
#include "tools/commands.h"
#include "tools/plant_options.h"
#include "trainer/rl/evaluate.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

namespace shiftlaw::tools {

namespace {

int report(const char* env, const std::string& mode,
           const std::vector<sim::EpisodeRecord>& episodes, const std::string& jsonPath) {
  std::string json = sim::summaryJson(env, mode, episodes);
  if (!jsonPath.empty()) writeFileAtomic(jsonPath, json);
  sim::Summary s = sim::summarize(episodes);
  if (mode != "policy") warnIfClamped(episodes);
  // Task metrics where the plant has them (the DelFly's success rate and settling time).
  std::string task;
  auto summary = nlohmann::json::parse(json);
  if (summary.contains("success_rate"))
    task += fmt::format(", success {:.1f} %", 100 * summary["success_rate"].get<double>());
  if (summary.contains("settling_time_median")) {
    const auto& settling = summary["settling_time_median"];
    task += settling.is_null()
                ? std::string(", no episode settled")
                : fmt::format(", median settling {:.3f} s (of the {} that settled)",
                              settling.get<double>(), summary["settled_episodes"].get<long>());
  }
  std::cout << fmt::format("eval {} {} over {} episode{}: mean {:.3f}, std {:.3f}, median {:.3f}, "
                           "min {:.3f}, max {:.3f}{}\n",
                           env, mode, episodes.size(), episodes.size() == 1 ? "" : "s", s.mean,
                           s.std, s.median, s.min, s.max, task);
  return 0;
}

} // namespace

Command registerEval(CLI::App& app) {
  struct Flags {
    std::string env, law, mode = "fixed", engine = "tape", rtl, policy, seeds = "0..999", json,
                          dialect = "law", inputs, outputs;
    PlantFlags plant;
    unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  };
  auto f = std::make_shared<Flags>();
  addChoice(app, "--env", f->env, "the plant", envChoices())->required();
  auto* law =
      app.add_option("--law", f->law, "a law file (its inputs take the observation, in order)");
  auto* mode = addChoice(app, "--mode", f->mode,
                         "float (the law as written, double) | fixed (bit-exact) | rtl (Verilator)",
                         {"float", "fixed", "rtl"});
  auto* engine =
      addChoice(app, "--engine", f->engine,
                "fixed mode: tape (the interpreter) | native (the C model, compiled; same bits, "
                "faster)",
                {"tape", "native"});
  app.add_option("--rtl", f->rtl,
                 "a compiled design directory (fixed and rtl modes use it instead of compiling)");
  auto* policy =
      app.add_option("--policy", f->policy, "a trained policy directory (train's DIR/best)");
  // A policy is a network: it has no mode, no engine and no law format.
  mode->excludes(policy);
  engine->excludes(policy);
  addSeeds(app, "--seeds", f->seeds, "episodes: reset seeds A..B, inclusive");
  addOutputPath(app, "--json", f->json, "write per-episode results and the summary here");
  // The law's format is read only from a law file (a design directory has its own).
  addChoice(app, "--dialect", f->dialect, "the law's format", {"law", "pysindy", "seed"})
      ->needs(law);
  app.add_option("--inputs", f->inputs, "pysindy/seed: input ranges")->needs(law);
  app.add_option("--outputs", f->outputs, "pysindy/seed: output ranges")->needs(law);
  addNumber(app, "--threads", f->threads, "worker threads", 1u, 256u);
  addPlantFlags(app, f->plant);
  return [f, engine] {
    sim::EnvId env = sim::parseEnv(f->env);
    sim::PlantSetup plant = f->plant.setup(env);
    if (engine->count() && f->mode != "fixed")
      userError(
          nullptr, {}, "E-usage",
          fmt::format("--engine chooses how fixed mode runs; --mode {} has no engine", f->mode));
    if (!f->policy.empty()) {
      if (!f->law.empty() || !f->rtl.empty())
        userError(nullptr, {}, "E-usage", "give --policy DIR or --law/--rtl, not both");
      rl::Policy policy = rl::Policy::load(f->policy);
      if (policy.env != env)
        userError(nullptr, {}, "E-usage",
                  fmt::format("the policy was trained on {}, not {}",
                              sim::envName(policy.registeredPlant()), sim::envName(env)));
      rl::EnvOptions eo;
      eo.plant = plant;
      std::vector<sim::EpisodeRecord> episodes =
          rl::evaluatePolicy(policy, sim::parseSeeds(f->seeds), eo, f->threads);
      return report(sim::envName(env), "policy", episodes, f->json);
    }
    if (f->law.empty() && f->rtl.empty())
      userError(nullptr, {}, "E-usage", "give --law LAW or --rtl DIR");
    if (f->mode != "float" && f->mode != "fixed" && f->mode != "rtl")
      userError(nullptr, {}, "E-usage", fmt::format("unknown --mode '{}'", f->mode));
    if (f->engine != "tape" && f->engine != "native")
      userError(nullptr, {}, "E-usage",
                fmt::format("unknown --engine '{}' (tape or native)", f->engine));
    bool native = f->mode == "fixed" && f->engine == "native";
    std::vector<uint64_t> seeds = sim::parseSeeds(f->seeds);
    LoadedDesign design =
        loadDesign(f->law, f->rtl, f->dialect, f->inputs, f->outputs, f->mode == "rtl" || native);
    std::vector<sim::EpisodeRecord> episodes = sim::withPlant(env, plant, [&](auto prototype) {
      using Plant = decltype(prototype);
      checkShape<Plant>(env, design.tape);
      if (f->mode == "float")
        return sim::evaluate(
            prototype,
            [&] {
              return std::make_unique<sim::FloatLaw>(sim::FloatLaw::fromLawImpl(design.law, false));
            },
            seeds, f->threads);
      if (native) {
        auto lib = sim::NativeLibrary::load(design.dir);
        return sim::evaluate(
            prototype, [&] { return std::make_unique<sim::NativeLaw>(lib, design.tape); }, seeds,
            f->threads);
      }
      if (f->mode == "fixed")
        return sim::evaluate(
            prototype, [&] { return std::make_unique<sim::FixedLaw>(design.tape); }, seeds,
            f->threads);
      return sim::evaluate(
          prototype, [&] { return std::make_unique<sim::RtlLaw>(design.dir, design.tape); }, seeds,
          f->threads);
    });
    return report(sim::envName(env), f->mode, episodes, f->json);
  };
}

} // namespace shiftlaw::tools
