// shiftlaw run: the whole pipeline (pipeline/run.h does the work).
#include "compiler/targets/targets.h"
#include "pipeline/recipe.h"
#include "pipeline/run.h"
#include "pipeline/stages.h"
#include "support/progress.h"
#include "tools/commands.h"
#include "tools/options.h"
#include "tools/plant_options.h"

#include <fmt/format.h>

#include <filesystem>

#include <iostream>
#include <thread>

#include <unistd.h>

namespace shiftlaw::tools {

Command registerRun(CLI::App& app) {
  struct Flags {
    std::string env = sim::envName(sim::kDefaultEnv), out, preset = "fast", target = "ice40up5k",
                until;
    std::vector<std::string> force;
    PlantFlags plant;
    unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  };
  auto f = std::make_shared<Flags>();
  addChoice(app, "--env", f->env, "the plant", envChoices())->capture_default_str();
  addOutputPath(app, "--out", f->out, "the run's directory (default: out/<env>)", true);
  addChoice(app, "--preset", f->preset,
            "fast (minutes), zoo (every algorithm, three seeds) or thesis (the seed thesis's "
            "grids and its Tables 3, 5 and 6 both ways; half an hour)",
            {"fast", "zoo", "thesis"})
      ->capture_default_str();
  addChoice(app, "--target", f->target, "the FPGA the student is compiled and placed for",
            targetNames())
      ->capture_default_str();
  app.add_option("--force", f->force,
                 fmt::format("redo these stages whatever the cache says ({}, or all); what "
                             "reads their results follows",
                             fmt::join(pipeline::stageNames(), ", ")))
      ->delimiter(',');
  app.add_option("--until", f->until, "stop after this stage (one of --force's names)");
  addNumber(app, "--threads", f->threads, "worker threads", 1u, 256u);
  addPlantFlags(app, f->plant);
  return [f]() -> int {
    pipeline::RunOptions o;
    sim::EnvId env = sim::parseEnv(f->env);
    o.recipe = pipeline::recipeFor(env, f->preset);
    o.recipe.target = f->target;
    o.recipe.plant = f->plant.setup(env);
    o.out = f->out.empty() ? "out/" + f->env : f->out;
    o.force = f->force;
    o.until = f->until;
    o.threads = f->threads;
    o.display = &std::cout;
    o.terminal = isatty(1) != 0;
    pipeline::RunResult r = pipeline::runPipeline(o);
    if (r.status != 0) {
      std::cout << "run: " << r.verdict << "\n";
      return r.status;
    }
    std::cout << fmt::format("run: {} stage(s) ran, {} cached, in {}\n", r.ran.size(),
                             r.cached.size(), formatDuration(r.seconds));
    if (!r.verdict.empty())
      std::cout << "\n"
                << r.verdict << "\n\nreport: "
                << (std::filesystem::path(o.out) / "report.html").lexically_normal().string()
                << " (and report.md, summary.json)\n";
    return 0;
  };
}

} // namespace shiftlaw::tools
