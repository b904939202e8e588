// Running external tools (verilator, cc, yosys) as subprocesses, without a shell.
#pragma once

#include <string>
#include <vector>

namespace shiftlaw {

/// What runCommand returns when the program ran past its time limit (it is killed).
constexpr int kTimedOut = -2;

/// Runs argv[0] (searched on PATH) with its output appended to `logPath`; returns the exit
/// status, -1 when the program could not be started, or kTimedOut after `timeoutSeconds`
/// (0: no limit).
int runCommand(const std::vector<std::string>& argv, const std::string& logPath,
               const std::string& workDir = "", double timeoutSeconds = 0);

} // namespace shiftlaw
