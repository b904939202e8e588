// shiftlaw rollout: a policy's deterministic episodes as CSV, the distiller's data.
#include "compiler/driver/compile.h"
#include "sim/controllers.h"
#include "sim/episode.h"
#include "sim/rollout_csv.h"
#include "support/atomic_file.h"
#include "support/text.h"
#include "tools/commands.h"
#include "tools/options.h"
#include "tools/plant_options.h"
#include "trainer/rl/evaluate.h"

#include <fmt/format.h>

#include <iostream>
#include <optional>

namespace shiftlaw::tools {

namespace {

/// Records each step's raw and normalised observation and the teacher's action. With a
/// driver (DAgger), the driver's action moves the plant while the teacher's is recorded.
struct Recorder {
  const rl::Policy* policy;
  const sim::RolloutCsv* layout;
  std::string* csv;
  uint64_t episode = 0;
  int step = 0, actions = 1;
  sim::FloatLaw* driver = nullptr;
  void beginEpisode(uint64_t seed) { episode = seed, step = 0; }
  void act(const float* obs, double* action) {
    policy->plantAction(obs, action);
    sim::RolloutStep s;
    s.episode = static_cast<double>(episode);
    s.step = step++;
    s.observation.assign(obs, obs + policy->obsSize);
    s.normalized.resize(static_cast<size_t>(policy->obsSize));
    policy->normalizedObservation(obs, s.normalized.data());
    s.action.assign(action, action + actions);
    *csv += layout->line(s);
    if (driver) {
      std::fill(action, action + actions, 0.0);
      driver->act(obs, action);
    }
  }
};

} // namespace

Command registerRollout(CLI::App& app) {
  struct Flags {
    std::string policy, env, out, drive;
    long episodes = 100;
    uint64_t firstSeed = 100000;
    PlantFlags plant;
  };
  auto f = std::make_shared<Flags>();
  app.add_option("--policy", f->policy, "a policy directory (train's DIR/best)")->required();
  addChoice(app, "--env", f->env, "the plant (must be the policy's)", envChoices())->required();
  addNumber(app, "--episodes", f->episodes, "episodes", 1L, 10'000'000L);
  addNumber(app, "--first-seed", f->firstSeed,
            "reset seed of the first episode (default away from the evaluation seeds 0..999)",
            uint64_t{0}, kMaxSeed - 10'000'000);
  addOutputPath(app, "--out", f->out, "the CSV to write")->required();
  app.add_option("--drive", f->drive,
                 "DAgger: a law (a student) moves the plant; the teacher's actions are recorded "
                 "for the states it visits");
  addPlantFlags(app, f->plant);
  return [f] {
    rl::Policy policy = rl::Policy::load(f->policy);
    sim::EnvId env = sim::parseEnv(f->env);
    sim::PlantSetup setup = f->plant.setup(env);
    if (env != policy.env)
      userError(nullptr, {}, "E-usage",
                fmt::format("the policy was trained on {}, not {}", sim::envName(policy.env),
                            sim::envName(env)));
    sim::RolloutCsv layout(env);
    std::string csv = layout.header();
    Recorder rec{&policy, &layout, &csv, 0, 0, static_cast<int>(sim::actionNames(env).size())};
    std::optional<sim::FloatLaw> driver;
    if (!f->drive.empty()) {
      LoadedDesign d = loadDesign(f->drive, "", "law", "", "", false);
      driver = sim::FloatLaw::fromLawImpl(d.law, false);
      std::vector<std::string> names;
      for (const auto& p : d.tape.inputs)
        names.push_back(p.name);
      if (sim::bindLawInputs(env, names) == sim::InputBinding::ByPosition)
        warnPositional(env, names);
      rec.driver = &*driver;
    }
    double total = 0;
    sim::withPlant(env, setup, [&](auto plant) {
      for (long e = 0; e < f->episodes; ++e)
        total += sim::runEpisode(plant, rec, f->firstSeed + static_cast<uint64_t>(e)).ret;
      return 0;
    });
    writeFileAtomic(f->out, csv);
    std::cout << fmt::format(
        "rollout: {} (seeds {}..{}), mean return {:.3f}{} -> {}\n", plural(f->episodes, "episode"),
        f->firstSeed, f->firstSeed + f->episodes - 1, total / static_cast<double>(f->episodes),
        driver ? " (driven by " + f->drive + ")" : "", f->out);
    return 0;
  };
}

} // namespace shiftlaw::tools
