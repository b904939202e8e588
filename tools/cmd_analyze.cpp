// shiftlaw analyze: a law's closed loop about the plant's operating point (sim/analysis).
#include "sim/analysis/loop_analysis.h"
#include "support/atomic_file.h"
#include "tools/commands.h"
#include "tools/options.h"
#include "tools/plant_options.h"
#include "trainer/rl/evaluate.h"

#include <iostream>

namespace shiftlaw::tools {

Command registerAnalyze(CLI::App& app) {
  struct Flags {
    std::string env, law, rtl, policy, json, dialect = "law", inputs, outputs;
    PlantFlags plant;
  };
  auto f = std::make_shared<Flags>();
  addChoice(app, "--env", f->env, "the plant", envChoices())->required();
  auto* law =
      app.add_option("--law", f->law, "a law file (its inputs take the observation, in order)");
  app.add_option("--rtl", f->rtl, "a compiled design directory (its law and proven error bound)");
  app.add_option("--policy", f->policy,
                 "a trained policy directory (train's DIR/best): its figures beside the law's");
  addOutputPath(app, "--json", f->json, "write the analysis here");
  addChoice(app, "--dialect", f->dialect, "the law's format", {"law", "pysindy", "seed"})
      ->needs(law);
  app.add_option("--inputs", f->inputs, "pysindy/seed: input ranges")->needs(law);
  app.add_option("--outputs", f->outputs, "pysindy/seed: output ranges")->needs(law);
  addPlantFlags(app, f->plant);
  return [f] {
    sim::EnvId env = sim::parseEnv(f->env);
    sim::PlantSetup plant = f->plant.setup(env);
    if (f->law.empty() == f->rtl.empty())
      userError(nullptr, {}, "E-usage", "give --law LAW or --rtl DIR (one of them)");
    LoadedDesign design = loadDesign(f->law, f->rtl, f->dialect, f->inputs, f->outputs, false);
    sim::withPlant(env, [&](auto p) { checkShape<decltype(p)>(env, design.tape); });
    sim::LoopAnalysis a = sim::analyzeLoop(env, plant, design.law, design.errorBound);
    if (!f->policy.empty()) {
      rl::Policy policy = rl::Policy::load(f->policy);
      if (policy.registeredPlant() != env)
        userError(nullptr, {}, "E-usage",
                  fmt::format("the policy was trained on {}, not {}",
                              sim::envName(policy.registeredPlant()), sim::envName(env)));
      a.teacher = sim::withPlant(env, plant, [&](auto p) {
        return sim::controllerFigures(p, rl::observationController(policy));
      });
    }
    if (!f->json.empty()) writeFileAtomic(f->json, sim::loopAnalysisJson(a).dump(2) + "\n");
    std::cout << sim::loopAnalysisText(a);
    return 0;
  };
}

} // namespace shiftlaw::tools
