#include "tools/plant_options.h"

#include "sim/rtl/design_dir.h"
#include "support/hash.h"
#include "support/subprocess.h"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace shiftlaw::tools {

sim::PlantSetup PlantFlags::setup(sim::EnvId env) const {
  bool given = (taskOption && taskOption->count()) || (controlHzOption && controlHzOption->count());
  if (env != sim::EnvId::DelFly && given)
    userError(nullptr, {}, "E-usage",
              fmt::format("--task and --control-hz apply to the delfly only; {} has one task "
                          "and its own control period",
                          sim::envName(env)));
  return sim::plantSetup(env, task, controlHz, scenario);
}

void addPlantFlags(CLI::App& app, PlantFlags& f) {
  f.taskOption = addChoice(app, "--task", f.task,
                           "delfly: A (pitch tracking), B (recovery) or C (aggressive recovery)",
                           {"A", "B", "C"});
  f.controlHzOption = addNumber(app, "--control-hz", f.controlHz,
                                "delfly: control rate, a divisor of 1000", 1.0, 1000.0);
  addNumber(app, "--perturb", f.scenario.perturb,
            "delfly: scale each physical parameter by its own U(1-P, 1+P) per episode", 0.0, 0.5);
  app.add_flag("--obs-noise", f.scenario.obsNoise,
               "delfly: IMU-like Gaussian noise on the observation (pitch 1 deg, rate 0.1 rad/s, "
               "u and w 0.05 m/s, altitude 0.02 m)");
  addNumber(app, "--obs-noise-scale", f.scenario.obsNoiseScale,
            "delfly: multiply those deviations by S (implies --obs-noise)", 0.0, 100.0);
  addNumber(app, "--delay", f.scenario.delay, "delfly: apply each command K control steps late", 0,
            sim::DelFlyScenario::kMaxDelay);
}

void warnPositional(sim::EnvId env, const std::vector<std::string>& names) {
  std::cerr << fmt::format("warning: the law's inputs ({}) are not {}'s observation names ({}); "
                           "they take the observation by position [W-positional-inputs]\n",
                           fmt::join(names, ", "), sim::envName(env),
                           fmt::join(sim::observationNames(env), ", "));
}

void warnIfClamped(const std::vector<sim::EpisodeRecord>& episodes) {
  long clamped = 0, steps = 0;
  for (const auto& e : episodes)
    clamped += e.clampedSteps, steps += e.steps;
  // A rare excursion is normal (a transient); a law that often sees clamped values is being
  // driven outside the box it was compiled (and its error bound proven) for.
  if (steps > 0 && clamped > steps / 100)
    std::cerr << fmt::format(
        "warning: {:.1f} % of the control steps ({} of {}) had an observation outside the "
        "law's input ranges, which the law saw clamped: widen the ranges [W-clamped-inputs]\n",
        100.0 * static_cast<double>(clamped) / static_cast<double>(steps), clamped, steps);
}

LoadedDesign loadDesign(const std::string& law, const std::string& rtlDir,
                        const std::string& dialect, const std::string& inputs,
                        const std::string& outputs, bool needDirectory) {
  LoadedDesign d;
  std::filesystem::path dir = rtlDir;
  if (rtlDir.empty()) {
    CompileOptions o;
    o.frontend.dialect = parseDialect(dialect);
    o.frontend.inputs = inputs;
    o.frontend.outputs = outputs;
    CompiledDesign c = compileLaw(law, o);
    for (const auto& w : c.warnings)
      std::cerr << w << "\n";
    if (!needDirectory) {
      d.tape = std::move(c.tape);
      d.law = std::move(c.law);
      d.errorBound = c.report.at("error_bound_per_output").get<std::vector<double>>();
      return d;
    }
    // A directory per law content (and how it was read), so the verilated model is cached
    // between runs and two laws that share a file name never share a design.
    uint64_t key = contentHash(readFile(law) + "\x01" + dialect + "\x01" + inputs + "\x01" +
                               outputs + "\x01" SHIFTLAW_VERSION);
    dir = std::filesystem::temp_directory_path() / "shiftlaw-eval" /
          fmt::format("{}-{:016x}", std::filesystem::path(law).stem().string(), key);
    writeDesign(c, dir.string());
  }
  sim::DesignFiles files = sim::readDesignDir(dir.string());
  d.dir = dir.string();
  d.tape = std::move(files.tape);
  d.law = std::move(files.law);
  d.errorBound = files.report.value("error_bound_per_output", std::vector<double>{});
  return d;
}

} // namespace shiftlaw::tools
