// The shiftlaw subcommands. Each registers its flags on a CLI11 app and returns a function
// that runs it; all the work happens in the libraries.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace shiftlaw::tools {

using Command = std::function<int()>;

Command registerCompile(CLI::App& app);
Command registerVerify(CLI::App& app);
Command registerEval(CLI::App& app);
Command registerAnalyze(CLI::App& app);
Command registerCosim(CLI::App& app);
Command registerSynth(CLI::App& app);
Command registerTrain(CLI::App& app);
Command registerRollout(CLI::App& app);
Command registerDistill(CLI::App& app);
Command registerRun(CLI::App& app);

} // namespace shiftlaw::tools
