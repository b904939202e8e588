// libFuzzer target: the command line's option parsing. The input is split into arguments at
// newlines; every subcommand and flag parses through the same app as `shiftlaw`, with its
// range, choice, seed-range and output-path checks, but nothing runs. A parse error is the
// expected rejection; any other exception, a crash or a hang is a bug.
#include "tools/app.h"

#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<std::string> args;
  std::string current;
  for (size_t i = 0; i < size && args.size() < 64; ++i) {
    char c = static_cast<char>(data[i]);
    if (c == '\n') {
      args.push_back(current);
      current.clear();
    } else {
      current += c;
    }
  }
  if (!current.empty()) args.push_back(current);
  shiftlaw::tools::CliApp cli = shiftlaw::tools::buildCli();
  std::vector<std::string> reversed(args.rbegin(), args.rend()); // CLI11 takes them reversed
  try {
    cli.app->parse(reversed);
  } catch (const CLI::ParseError&) {
    return 0; // includes --help and --version
  }
  return 0;
}
