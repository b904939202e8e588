// Every flag of every command, against the plants, algorithms and designs where it cannot apply
// (issue 32: `eval --env pendulum --task C`, `--sbq-range` without sbq and a dozen others ran
// as if the flag had not been given). The table below has one entry per flag: either where it
// cannot apply and what shiftlaw must answer there (exit 2 and the message, or a warning), or
// why it applies to every invocation. A flag added without an entry fails the test, so the
// question is asked of every new flag too.
//
// Each misuse runs in process, through the same entry point as the binary (tools::runCli): it
// must be refused before any work, so the commands it would start never run.
#include "tools/app.h"

#include <gtest/gtest.h>

#include <iostream>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace {

namespace fs = std::filesystem;

struct Answer {
  int status = 0;
  std::string err;
};

/// `shiftlaw ARGS`, in process; stderr and stdout captured.
Answer shiftlaw(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> words{"shiftlaw"};
  for (std::string w; in >> w;)
    words.push_back(w);
  std::vector<char*> argv;
  for (auto& w : words)
    argv.push_back(w.data());
  ::testing::internal::CaptureStderr();
  ::testing::internal::CaptureStdout();
  int status = shiftlaw::tools::runCli(static_cast<int>(argv.size()), argv.data());
  std::string out = ::testing::internal::GetCapturedStdout();
  return {status, ::testing::internal::GetCapturedStderr() + out};
}

/// Where a flag cannot apply: the invocation, and what the answer must contain. `warns`: the
/// command goes on (status 0) with this warning; otherwise it stops with status 2.
struct Misuse {
  std::string args, says;
  bool warns = false;
};
/// Or why it applies to every invocation of its command.
struct Always {
  std::string why;
};
struct Entry {
  std::vector<Misuse> misuses;
  std::string always;
};

const std::string kLaw = std::string(SHIFTLAW_SOURCE_DIR) + "/examples/pendulum.law";
std::string scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("shiftlaw-flags-" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir.string();
}

// The plant flags: on every command that runs a plant, each is the DelFly's and an error on any
// other plant.
const char* kPlantFlags[] = {"--task",      "--control-hz",      "--perturb",
                             "--obs-noise", "--obs-noise-scale", "--delay"};
std::string plantMisuse(const std::string& flag) {
  if (flag == "--task") return "--task C";
  if (flag == "--control-hz") return "--control-hz 100";
  if (flag == "--perturb") return "--perturb 0.1";
  if (flag == "--obs-noise") return "--obs-noise";
  if (flag == "--obs-noise-scale") return "--obs-noise-scale 2";
  return "--delay 1";
}
/// Each plant command on the pendulum, doing as little as it can.
std::map<std::string, std::string> pendulumCommand() {
  std::string d = scratch();
  return {{"eval", "eval --env pendulum --law " + kLaw + " --seeds 0..0"},
          {"analyze", "analyze --env pendulum --law " + kLaw},
          {"cosim", "cosim " + d + "/none --env pendulum --seeds 0..0"},
          {"train", "train --env pendulum --algo ppo --steps 1000 --out " + d + "/train"},
          {"rollout", "rollout --policy " + d + "/none --env pendulum --out " + d + "/r.csv"},
          {"distill", "distill --data " + d + "/none.csv --inputs a --targets b --env pendulum"},
          {"run", "run --env pendulum --out " + d + "/run"}};
}

std::map<std::string, Entry> table() {
  std::string d = scratch(), law = kLaw;
  std::string compile = "compile " + law + " --out " + d + "/c";
  std::string eval = "eval --env pendulum --law " + law + " --seeds 0..0";
  std::string distill = "distill --data " + d + "/none.csv --inputs a --targets b";
  std::string tanh = d + "/tanh.law";
  std::ofstream(tanh) << "input x in [-1, 1]\noutput u in [-2, 2]\nu = tanh(x)\n";
  auto always = [](const std::string& why) { return Entry{{}, why}; };
  // A design compiled for the generic target.
  std::string generic = d + "/generic";
  EXPECT_EQ(shiftlaw("compile " + law + " --out " + generic).status, 0);
  return {
      // compile
      {"compile --out", always("where the design goes")},
      {"compile --dialect", always("every law file has a format")},
      {"compile --variant",
       {{{compile + " --variant v", "--variant reads the seed dialect's printout"}}, ""}},
      {"compile --section",
       {{{compile + " --section pre-quantized", "--section reads the seed dialect's printout"}},
        ""}},
      {"compile --inputs", {{{compile + " --inputs x=[-1,1]", "--inputs and --outputs give"}}, ""}},
      {"compile --outputs",
       {{{compile + " --outputs u=[-1,1]", "--inputs and --outputs give"}}, ""}},
      {"compile --coeffs", always("every law has coefficients to implement")},
      {"compile --sbq-range",
       {{{compile + " --sbq-range -6:3", "--sbq-range is the exponent range of --coeffs sbq"}},
        ""}},
      {"compile --target", always("every design is for a target")},
      {"compile --functions",
       {{{"compile " + tanh + " --out " + d + "/t --functions cordic", "W-functions", true}}, ""}},
      {"compile --precision", always("every design has internal roundings")},
      {"compile --dsp", always("every law has multiplies to schedule, or none to share")},
      {"compile --max-error", always("every design has an error bound")},
      {"compile --frac-bits", always("ports without a declared format take it")},
      {"compile --top", always("every design has a top module")},
      {"compile --emit", always("every stage exists for every law")},
      {"compile --print-after", always("every pass runs on every law")},
      {"compile --print-after-all", always("every pass runs on every law")},
      {"compile --time-passes", always("every pass runs on every law")},
      {"compile --inline-lets", always("a law without lets has nothing to inline, and says so by "
                                       "its IR: the flag changes nothing there, by design")},
      // verify
      {"verify --vectors", always("every design is checked on random vectors")},
      {"verify --seed", always("the random vectors' seed")},
      {"verify --search", always("every design's worst input is searched for")},
      {"verify --netlist", always("every target's flow synthesises every design")},
      {"verify --netlist-target",
       {{{"verify " + d + " --netlist-target xc7", "--netlist-target requires --netlist"}}, ""}},
      {"verify --netlist-file",
       {{{"verify " + d + " --netlist-file " + kLaw, "--netlist-file requires --netlist"}}, ""}},
      // eval
      {"eval --env", always("required")},
      {"eval --law", always("one of --law, --rtl, --policy")},
      {"eval --rtl", always("one of --law, --rtl, --policy")},
      {"eval --policy", {{{eval + " --rtl " + d + " --policy " + d, "not both"}}, ""}},
      {"eval --mode",
       {{{"eval --env pendulum --policy " + d + " --mode fixed --seeds 0..0",
          "--mode excludes --policy"}},
        ""}},
      {"eval --engine",
       {{{eval + " --mode float --engine native", "--engine chooses how fixed mode runs"}}, ""}},
      {"eval --seeds", always("every evaluation runs episodes")},
      {"eval --json", always("every evaluation has a summary")},
      {"eval --dialect",
       {{{"eval --env pendulum --rtl " + d + " --dialect pysindy --seeds 0..0",
          "--dialect requires --law"}},
        ""}},
      {"eval --inputs",
       {{{"eval --env pendulum --rtl " + d + " --inputs x=[-1,1] --seeds 0..0",
          "--inputs requires --law"}},
        ""}},
      {"eval --outputs",
       {{{"eval --env pendulum --rtl " + d + " --outputs u=[-1,1] --seeds 0..0",
          "--outputs requires --law"}},
        ""}},
      {"eval --threads", always("every evaluation runs episodes on threads")},
      // analyze
      {"analyze --env", always("required")},
      {"analyze --law", always("one of --law and --rtl")},
      {"analyze --rtl", always("one of --law and --rtl")},
      {"analyze --policy", always("a teacher beside any law")},
      {"analyze --json", always("every analysis has a record")},
      {"analyze --dialect",
       {{{"analyze --env pendulum --rtl " + d + " --dialect pysindy", "--dialect requires --law"}},
        ""}},
      {"analyze --inputs",
       {{{"analyze --env pendulum --rtl " + d + " --inputs x=[-1,1]", "--inputs requires --law"}},
        ""}},
      {"analyze --outputs",
       {{{"analyze --env pendulum --rtl " + d + " --outputs u=[-1,1]", "--outputs requires --law"}},
        ""}},
      // cosim (a design and a simulator are needed before any of these could be judged)
      {"cosim --env", always("required")},
      {"cosim --seeds", always("every co-simulation runs episodes")},
      {"cosim --json", always("every co-simulation has a summary")},
      {"cosim --csv", always("every episode has a trajectory")},
      {"cosim --vcd", always("every design has signals to trace")},
      {"cosim --plot", always("every episode has a trajectory")},
      {"cosim --batch", always("every design runs in lockstep batches")},
      {"cosim --clock-mhz", always("both interfaces have a latency at a clock")},
      {"cosim --interface", always("every design has both interfaces")},
      {"cosim --threads", always("every co-simulation runs episodes on threads")},
      {"cosim --netlist", always("every target's flow synthesises every design (a cell without "
                                 "a model is E-limit)")},
      // synth
      {"synth --target", always("every design can be synthesised for every target")},
      {"synth --board",
       {{{"synth " + generic + " --board upduino3",
          "was compiled for generic, and the UPduino v3.0 carries an ice40up5k"}},
        ""}},
      {"synth --clock", {{{"synth " + d + " --clock 24", "--clock requires --board"}}, ""}},
      {"synth --seeds",
       {{{"synth " + generic + " --seeds 2",
          "--seeds counts nextpnr placements, and generic is synthesised"}},
        ""}},
      // train
      {"train --env", always("required")},
      {"train --algo", always("every plant has algorithms")},
      {"train --preset", always("every algorithm has presets")},
      {"train --seeds", always("every run has a seed")},
      {"train --steps", always("every run has a length")},
      {"train --net", always("every algorithm has networks")},
      {"train --normalize", always("every algorithm can normalise observations")},
      {"train --no-normalize", always("every algorithm can normalise observations")},
      {"train --no-shaping",
       {{{"train --env pendulum --no-shaping --steps 1000 --out " + d + "/tr",
          "--no-shaping turns off a plant's default reward shaping; pendulum trains on its true"}},
        ""}},
      {"train --select-seeds", always("every run is ranked")},
      {"train --report-seeds", always("every teacher is reported")},
      {"train --shard", always("every grid can be split")},
      {"train --merge", always("every grid can be merged")},
      {"train --threads", always("every grid runs on threads")},
      {"train --threads-per-run",
       {{{"train --env pendulum --algo ppo --threads-per-run 2 --steps 1000 --out " + d + "/tr",
          "--threads-per-run 2 applies to SAC and TD3"}},
        ""}},
      {"train --residual", always("every plant's action can be corrected")},
      {"train --residual-range",
       {{{"train --env pendulum --residual-range 0.5 --steps 1000 --out " + d + "/tr",
          "--residual-range requires --residual"}},
        ""}},
      {"train --no-plot", always("every training has curves")},
      {"train --out", always("required")},
      // rollout
      {"rollout --policy", always("required")},
      {"rollout --env", always("required")},
      {"rollout --episodes", always("every rollout runs episodes")},
      {"rollout --first-seed", always("every rollout runs episodes")},
      {"rollout --out", always("required")},
      {"rollout --drive", always("any law can drive the plant the policy labels")},
      // distill
      {"distill --data", always("required")},
      {"distill --inputs", always("required")},
      {"distill --targets", always("required")},
      {"distill --library", always("every fit has a library")},
      {"distill --optimizer", always("every fit has an optimizer")},
      {"distill --threshold",
       {{{distill + " --optimizer lasso --threshold 0.2", "--threshold is a setting of stlsq"}},
        ""}},
      {"distill --alpha",
       {{{distill + " --optimizer sr3 --alpha 0.2", "--alpha is a setting of stlsq and lasso"}},
        ""}},
      {"distill --nu", {{{distill + " --nu 2", "--nu is a setting of sr3 and csr3"}}, ""}},
      {"distill --thresholder",
       {{{distill + " --thresholder l1", "--thresholder is a setting of sr3 and csr3"}}, ""}},
      {"distill --max-iter", always("every optimizer iterates")},
      {"distill --normalize-columns", always("every library has columns")},
      {"distill --unbias", always("every optimizer's support can be refitted")},
      {"distill --no-unbias", always("every optimizer's support can be refitted")},
      {"distill --fix", {{{distill + " --fix x=1", "--fix is a setting of csr3"}}, ""}},
      {"distill --bound", always("every fit can be bounded (NLopt SLSQP after any optimizer)")},
      {"distill --quant", always("every fit can be quantised")},
      {"distill --qat", {{{distill + " --qat", "--qat needs a quantiser"}}, ""}},
      {"distill --cost-weight", always("every library term has a cost")},
      {"distill --saturation-aware", always("every fit with --env has an action range")},
      {"distill --saturation-margin",
       {{{distill + " --saturation-margin 0.1", "--saturation-margin requires --saturation-aware"}},
        ""}},
      {"distill --refine-seeds", always("every fit can be refined in closed loop")},
      {"distill --refine-evals",
       {{{distill + " --refine-evals 10", "--refine-evals requires --refine-seeds"}}, ""}},
      {"distill --keep-redundant", always("every library can have redundant columns")},
      {"distill --env", always("every fit can name its plant")},
      {"distill --test-fraction", always("every fit holds episodes out")},
      {"distill --folds", always("every fit can be cross-validated")},
      {"distill --dagger", always("every fit can be driven by its student")},
      {"distill --teacher", {{{distill + " --teacher " + d, "--teacher requires --dagger"}}, ""}},
      {"distill --dagger-episodes",
       {{{distill + " --dagger-episodes 5", "--dagger-episodes requires --dagger"}}, ""}},
      {"distill --grid", always("every fit can be a search")},
      {"distill --eval-seeds",
       {{{distill + " --eval-seeds 0..9", "--eval-seeds requires --grid"}}, ""}},
      {"distill --max-terms", {{{distill + " --max-terms 3", "--max-terms requires --grid"}}, ""}},
      {"distill --max-dsps", {{{distill + " --max-dsps 3", "--max-dsps requires --grid"}}, ""}},
      {"distill --target", {{{distill + " --target xc7", "--target requires --grid"}}, ""}},
      {"distill --refine-top",
       {{{distill + " --refine-top 2", "--refine-top requires --grid"}}, ""}},
      {"distill --max-spectral-radius", always("refinement and the search both take the limit")},
      {"distill --min-delay-steps", always("refinement and the search both take the limit")},
      {"distill --chatter-weight", always("refinement and the search both score closed loops")},
      {"distill --match-teacher",
       {{{distill + " --match-teacher " + d, "--match-teacher needs --env and"}}, ""}},
      {"distill --table", {{{distill + " --table " + d + "/t.md", "--table requires --grid"}}, ""}},
      {"distill --out", always("every fit has a law")},
      {"distill --json", always("every fit has statistics")},
      // run
      {"run --env", always("every plant has a recipe")},
      {"run --out", always("required")},
      {"run --preset", always("every plant has every preset")},
      {"run --target", always("every student can be compiled for every target")},
      {"run --force",
       {{{"run --env pendulum --force report --until compile --out " + d + "/run",
          "--force report with --until compile"}},
        ""}},
      {"run --until", always("every run has stages")},
      {"run --threads", always("every run has parallel stages")},
  };
}

TEST(FlagContexts, EveryFlagSaysWhereItCannotApply) {
  std::map<std::string, Entry> entries = table();
  std::set<std::string> seen;
  std::map<std::string, std::string> pendulum = pendulumCommand();
  shiftlaw::tools::CliApp cli = shiftlaw::tools::buildCli();
  int misuses = 0;
  for (CLI::App* sub : cli.app->get_subcommands({}))
    for (CLI::Option* o : sub->get_options()) {
      std::string flag = o->get_name();
      if (o->get_positional() || flag == "--help") continue;
      std::string key = sub->get_name() + " " + flag;
      SCOPED_TRACE(key);
      std::vector<Misuse> misuse;
      if (std::find(std::begin(kPlantFlags), std::end(kPlantFlags), flag) !=
          std::end(kPlantFlags)) {
        ASSERT_TRUE(pendulum.count(sub->get_name())) << "a plant flag on a command with no plant";
        std::string says = flag == "--task" || flag == "--control-hz"
                               ? "--task and --control-hz apply to the delfly only"
                               : "apply to the delfly only";
        misuse.push_back({pendulum.at(sub->get_name()) + " " + plantMisuse(flag), says});
      } else {
        auto it = entries.find(key);
        ASSERT_NE(it, entries.end()) << key << " has no entry: say where it cannot apply and what "
                                     << "shiftlaw answers there, or why it always applies";
        seen.insert(key);
        misuse = it->second.misuses;
        if (misuse.empty()) EXPECT_FALSE(it->second.always.empty());
      }
      for (const Misuse& m : misuse) {
        SCOPED_TRACE(m.args);
        Answer a = shiftlaw(m.args);
        EXPECT_EQ(a.status, m.warns ? 0 : 2) << a.err;
        EXPECT_NE(a.err.find(m.says), std::string::npos) << a.err;
        ++misuses;
      }
    }
  for (const auto& [key, entry] : entries)
    EXPECT_TRUE(seen.count(key)) << key << ": an entry for a flag that no longer exists";
  EXPECT_GT(misuses, 60);
  std::cout << entries.size() << " flags in the table, " << misuses << " misuses answered\n";
}

} // namespace
