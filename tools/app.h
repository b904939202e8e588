// The shiftlaw command line as a library: the subcommands registered on one CLI11 app, and the
// driver that maps errors to exit statuses. main() is one call; tests and the option-parsing
// fuzzer build the same app and parse without running anything.
#pragma once

#include "tools/commands.h"

#include <map>
#include <memory>

namespace shiftlaw::tools {

struct CliApp {
  std::unique_ptr<CLI::App> app;
  std::map<CLI::App*, Command> commands; ///< the subcommand -> what runs it
};

/// Every subcommand and flag; nothing runs.
CliApp buildCli();

/// Parses argv and runs the chosen subcommand. Exit status: 0 success, 1 a check failed, 2 bad
/// input or usage, 3 an internal error; 130 after Ctrl-C (nothing half-written is left).
int runCli(int argc, char** argv);

} // namespace shiftlaw::tools
