// The command line's classes of bad values, tested over every flag of every subcommand (so a
// flag added tomorrow is covered too): each numeric flag has a range and rejects values just
// outside it, negative counts, NaN, infinity and hex; octal-looking integers are decimal;
// choices, seed ranges and output paths are checked at parse time, before any work.
#include "tools/app.h"
#include "tools/options.h"

#include <fmt/format.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace {

using shiftlaw::tools::buildCli;
using shiftlaw::tools::numberRange;
namespace fs = std::filesystem;

/// Parses `args` for subcommand `sub` (required flags filled with harmless values) and
/// returns the parse error's message, or "" if it parsed.
std::string parseError(const std::string& sub, std::vector<std::string> args) {
  shiftlaw::tools::CliApp cli = buildCli();
  CLI::App* app = cli.app->get_subcommand(sub);
  // Every required option gets a value that passes its own checks.
  for (const CLI::Option* o : app->get_options()) {
    if (!o->get_required()) continue;
    std::string name = o->get_name();
    bool given = false;
    for (const auto& a : args)
      given = given || a == name;
    if (given) continue;
    std::string value = "x";
    if (name == "--env") value = "pendulum";
    if (name == "--out" || name == "--data" || name == "--policy") value = "/tmp/shiftlaw-opt";
    if (o->get_positional()) {
      args.insert(args.begin(), value);
    } else {
      args.push_back(name);
      args.push_back(value);
    }
  }
  args.insert(args.begin(), sub);
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  try {
    cli.app->parse(reversed);
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  return "";
}

struct Flag {
  std::string sub, name;
  std::string type;
};

std::vector<Flag> allFlags() {
  shiftlaw::tools::CliApp cli = buildCli();
  std::vector<Flag> flags;
  for (CLI::App* sub : cli.app->get_subcommands({}))
    for (CLI::Option* o : sub->get_options())
      if (!o->get_positional() && o->get_name() != "--help")
        flags.push_back({sub->get_name(), o->get_name(), o->get_type_name()});
  return flags;
}

bool isNumeric(const std::string& type) {
  return type == "INT" || type == "UINT" || type == "FLOAT" || type == "NUMBER";
}

TEST(Options, EveryNumericFlagHasARange) {
  shiftlaw::tools::CliApp cli = buildCli();
  int numeric = 0;
  for (CLI::App* sub : cli.app->get_subcommands({}))
    for (CLI::Option* o : sub->get_options()) {
      if (!isNumeric(o->get_type_name())) continue;
      ++numeric;
      EXPECT_TRUE(numberRange(o).has_value())
          << sub->get_name() << " " << o->get_name() << " (" << o->get_type_name()
          << ") is numeric but has no range: add it with addNumber";
    }
  EXPECT_GT(numeric, 20) << "the walk found too few numeric flags to be looking at them";
}

TEST(Options, NumbersOutsideTheirRangeAreRejectedAtParseTime) {
  shiftlaw::tools::CliApp cli = buildCli();
  for (CLI::App* sub : cli.app->get_subcommands({}))
    for (CLI::Option* o : sub->get_options()) {
      auto range = numberRange(o);
      if (!range) continue;
      std::string s = sub->get_name(), n = o->get_name();
      auto rejects = [&](const std::string& v) {
        std::string e = parseError(s, {n, v});
        EXPECT_NE(e.find(n), std::string::npos) << s << " " << n << " " << v << ": " << e;
      };
      auto accepts = [&](const std::string& v) {
        std::string e = parseError(s, {n, v});
        EXPECT_EQ(e.find(n), std::string::npos) << s << " " << n << " " << v << ": " << e;
      };
      auto text = [&](long double v) {
        return range->integer ? std::to_string(static_cast<long long>(v))
                              : fmt::format("{:.17g}", static_cast<double>(v));
      };
      accepts(text(range->lo));
      accepts(text(range->hi));
      if (range->integer) {
        rejects(text(range->lo - 1));
        rejects(text(range->hi + 1));
        rejects("0x10");
        rejects("1.5");
      } else {
        rejects(text(range->lo - (range->hi - range->lo) * 0.01L - 1e-6L));
        rejects(text(range->hi + (range->hi - range->lo) * 0.01L + 1e-6L));
        rejects("nan");
        rejects("inf");
        rejects("0x1p3");
      }
      if (range->lo >= 0) rejects("-1");
      rejects("");
      rejects("12abc");
    }
}

TEST(Options, IntegersAreDecimalEvenWithLeadingZeros) {
  shiftlaw::tools::CliApp cli = buildCli();
  CLI::App* verify = cli.app->get_subcommand("verify");
  cli.app->parse(std::vector<std::string>{"010", "--vectors", "dir", "verify"});
  EXPECT_EQ(verify->get_option("--vectors")->as<uint64_t>(), 10u) << "010 read as octal";
}

TEST(Options, ChoicesSeedsAndOutputPathsAreCheckedAtParseTime) {
  for (const Flag& f : allFlags()) {
    if (f.name == "--env" || f.name == "--target" || f.name == "--mode" || f.name == "--algo") {
      std::string e = parseError(f.sub, {f.name, "bogus"});
      EXPECT_NE(e.find("expected one of"), std::string::npos) << f.sub << " " << f.name << e;
    }
    if (f.name.find("seeds") != std::string::npos && f.sub != "synth") {
      for (const char* bad : {"-1", "5..3", "1..", "a..b", "0..99999999999"}) {
        std::string e = parseError(f.sub, {f.name, bad});
        EXPECT_NE(e.find(f.name), std::string::npos) << f.sub << " " << f.name << " " << bad;
      }
    }
  }
  // Every flag that names an output is checked before the work starts.
  fs::path missing = "/nonexistent-shiftlaw-dir/x.json";
  int outputs = 0;
  shiftlaw::tools::CliApp cli = buildCli();
  for (CLI::App* sub : cli.app->get_subcommands({}))
    for (CLI::Option* o : sub->get_options()) {
      if (!shiftlaw::tools::findValidator(o, "output-path")) continue;
      ++outputs;
      std::string e = parseError(sub->get_name(), {o->get_name(), missing.string()});
      EXPECT_NE(e.find("does not exist"), std::string::npos)
          << sub->get_name() << " " << o->get_name() << ": " << e;
    }
  EXPECT_GE(outputs, 11); // compile --out, eval --json, cosim x4, train --out, rollout, distill x3
}

TEST(Options, OutputPathProblems) {
  using shiftlaw::tools::outputPathProblem;
  fs::path dir = fs::temp_directory_path() / ("shiftlaw-opt-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "file") << "x";
  EXPECT_EQ(outputPathProblem((dir / "new.json").string(), false), "");
  EXPECT_EQ(outputPathProblem((dir / "a" / "b").string(), true), "") << "dirs are created";
  EXPECT_NE(outputPathProblem((dir / "a" / "b.json").string(), false), "");
  EXPECT_NE(outputPathProblem(dir.string(), false), "") << "a directory is not a file";
  EXPECT_NE(outputPathProblem((dir / "file").string(), true), "") << "a file is not a directory";
  EXPECT_NE(outputPathProblem((dir / "file" / "x").string(), false), "");
  fs::remove_all(dir);
}

} // namespace
