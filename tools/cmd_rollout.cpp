// shiftlaw rollout: a policy's deterministic episodes as CSV, the distiller's data.
#include "compiler/driver/compile.h"
#include "sim/controllers.h"
#include "sim/episode.h"
#include "support/atomic_file.h"
#include "support/text.h"
#include "tools/commands.h"
#include "tools/options.h"
#include "tools/plant_options.h"
#include "trainer/rl/evaluate.h"
#include "trainer/rl/rollout.h"

#include <fmt/format.h>

#include <iostream>
#include <optional>

namespace shiftlaw::tools {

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
    sim::EnvId env = sim::parseEnv(f->env);
    sim::PlantSetup setup = f->plant.setup(env); // the flags first: they need no policy
    rl::Policy policy = rl::Policy::load(f->policy);
    if (env != policy.env)
      userError(nullptr, {}, "E-usage",
                fmt::format("the policy was trained on {}, not {}",
                            sim::envName(policy.registeredPlant()), sim::envName(env)));
    rl::RolloutOptions ro;
    ro.episodes = f->episodes;
    ro.firstSeed = f->firstSeed;
    ro.plant = setup;
    std::optional<sim::FloatLaw> driver;
    if (!f->drive.empty()) {
      LoadedDesign d = loadDesign(f->drive, "", "law", "", "", false);
      driver = sim::FloatLaw::fromLawImpl(d.law, false);
      std::vector<std::string> names;
      for (const auto& p : d.tape.inputs)
        names.push_back(p.name);
      if (sim::bindLawInputs(env, names) == sim::InputBinding::ByPosition)
        warnPositional(env, names);
      ro.driver = &*driver;
    }
    rl::RolloutData data = rl::recordRollout(policy, ro);
    writeFileAtomic(f->out, data.csv);
    std::cout << fmt::format("rollout: {} (seeds {}..{}), mean return {:.3f}{} -> {}\n",
                             plural(f->episodes, "episode"), f->firstSeed,
                             f->firstSeed + f->episodes - 1, data.meanReturn,
                             driver ? " (driven by " + f->drive + ")" : "", f->out);
    return 0;
  };
}

} // namespace shiftlaw::tools
