// Running the shiftlaw binary and other tools from tests, capturing output and exit status.
#pragma once

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace shiftlaw::testing {

struct RunResult {
  int status;
  std::string out; ///< stdout and stderr together
};

/// Runs a shell command line (tests only: arguments are fixed strings written by the test).
inline RunResult run(const std::string& command) {
  std::string full = command + " 2>&1";
  FILE* p = popen(full.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (p && fgets(buf.data(), buf.size(), p))
    out += buf.data();
  int rc = p ? pclose(p) : -1;
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, out};
}

inline std::string readFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::filesystem::path scratchDir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() /
           ("shiftlaw-test-" + std::to_string(::getpid())) / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline const std::string& binary() {
  static const std::string b = SHIFTLAW_BINARY;
  return b;
}

inline std::string examplePath(const std::string& name) {
  return std::string(SHIFTLAW_SOURCE_DIR) + "/examples/" + name;
}

} // namespace shiftlaw::testing
