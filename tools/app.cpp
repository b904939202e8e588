#include "tools/app.h"

#include "support/cancellation.h"
#include "support/diagnostics.h"

#include <fmt/format.h>

#include <filesystem>
#include <iostream>

namespace shiftlaw::tools {

CliApp buildCli() {
  CliApp cli;
  cli.app = std::make_unique<CLI::App>(
      "shiftlaw: compile control laws into verified fixed-point hardware");
  CLI::App& app = *cli.app;
  app.set_version_flag("--version", "shiftlaw " SHIFTLAW_VERSION);
  app.require_subcommand(1);
  auto add = [&](const char* name, const char* help, auto registerFn) {
    CLI::App* sub = app.add_subcommand(name, help);
    cli.commands[sub] = registerFn(*sub);
  };
  add("compile", "compile a law file into Verilog, a C model and reports", registerCompile);
  add("verify", "check a compiled design bit for bit against its models and error bound",
      registerVerify);
  add("eval", "closed-loop episodes of a law (float, fixed or rtl) on a plant", registerEval);
  add("analyze",
      "a law's closed loop about the plant's operating point: eigenvalues, gain and delay "
      "margins, what rounding can do",
      registerAnalyze);
  add("cosim", "the compiled Verilog in closed loop with a plant, checked bit for bit",
      registerCosim);
  add("synth", "yosys synthesis and (iCE40) nextpnr place and route: synth.json", registerSynth);
  add("train", "train RL teachers (PPO, SAC, TD3): a preset's grid x seeds, then selection",
      registerTrain);
  add("rollout", "a trained policy's deterministic episodes as CSV (for distill)", registerRollout);
  add("distill", "a sparse polynomial student (SINDy) from teacher data, as a .law",
      registerDistill);
  add("run",
      "the whole pipeline: teacher, student, Verilog, verify, synth, co-simulation, report "
      "(cached by stage)",
      registerRun);
  return cli;
}

int runCli(int argc, char** argv) {
  installCancellationHandlers();
  CliApp cli = buildCli();
  CLI::App& app = *cli.app;
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  try {
    for (auto& [sub, run] : cli.commands)
      if (sub->parsed()) return run();
  } catch (const UserError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const InternalError& e) {
    std::cerr << e.what() << "\nThis is a bug in shiftlaw; please report it with the input.\n";
    return 3;
  } catch (const std::filesystem::filesystem_error& e) {
    // A directory that cannot be created or written (read-only, full, not permitted) is the
    // user's to fix, like a file that cannot be read.
    std::cerr << fmt::format(
        "error: {}{}: {} [E-io]\n", e.path1().empty() ? "" : "'" + e.path1().string() + "'",
        e.path2().empty() ? "" : " -> '" + e.path2().string() + "'", e.code().message());
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  return 2;
}

} // namespace shiftlaw::tools
