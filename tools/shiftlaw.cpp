// shiftlaw: learned control policies -> tiny, verified hardware controllers.
// Exit status: 0 success, 1 a check failed, 2 bad input or usage, 3 an internal error.
#include "compiler/frontend/diagnostics.h"
#include "tools/commands.h"

#include <iostream>
#include <map>

int main(int argc, char** argv) {
  CLI::App app{"shiftlaw: compile control laws into verified fixed-point hardware"};
  app.set_version_flag("--version", "shiftlaw " SHIFTLAW_VERSION);
  app.require_subcommand(1);
  std::map<CLI::App*, shiftlaw::tools::Command> commands;
  auto add = [&](const char* name, const char* help, auto registerFn) {
    CLI::App* sub = app.add_subcommand(name, help);
    commands[sub] = registerFn(*sub);
  };
  add("compile", "compile a law file into Verilog, a C model and reports",
      shiftlaw::tools::registerCompile);
  add("verify", "check a compiled design bit for bit against its models and error bound",
      shiftlaw::tools::registerVerify);
  add("eval", "closed-loop episodes of a law (float, fixed or rtl) on a plant",
      shiftlaw::tools::registerEval);
  add("cosim", "the compiled Verilog in closed loop with a plant, checked bit for bit",
      shiftlaw::tools::registerCosim);
  add("synth", "yosys synthesis and (iCE40) nextpnr place and route: synth.json",
      shiftlaw::tools::registerSynth);
  add("train", "train RL teachers (PPO, SAC, TD3): a preset's grid x seeds, then selection",
      shiftlaw::tools::registerTrain);
  add("rollout", "a trained policy's deterministic episodes as CSV (for distill)",
      shiftlaw::tools::registerRollout);
  add("distill", "a sparse polynomial student (SINDy) from teacher data, as a .law",
      shiftlaw::tools::registerDistill);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  try {
    for (auto& [sub, run] : commands)
      if (sub->parsed()) return run();
  } catch (const shiftlaw::UserError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const shiftlaw::InternalError& e) {
    std::cerr << e.what() << "\nThis is a bug in shiftlaw; please report it with the input.\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  return 2;
}
