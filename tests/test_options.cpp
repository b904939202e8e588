// The command line's classes of bad values, tested over every flag of every subcommand (so a
// flag added tomorrow is covered too): each numeric flag has a range and rejects values just
// outside it, negative counts, NaN, infinity and hex; octal-looking integers are decimal;
// choices, seed ranges and output paths are checked at parse time, before any work.
#include "compiler/driver/compile.h"
#include "compiler/targets/targets.h"
#include "tests/support/doc_commands.h"
#include "tools/app.h"
#include "tools/options.h"

#include <fmt/format.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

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
  // A flag that needs another (CLI11 needs) gets it too, with a value that passes its checks.
  const std::map<std::string, std::vector<std::string>> neededValue{
      {"--grid", {"--grid", "quadratic"}},
      {"--dagger", {"--dagger", "1"}},
      {"--refine-seeds", {"--refine-seeds", "1..2"}},
      {"--saturation-aware", {"--saturation-aware"}},
      {"--residual", {"--residual", std::string(SHIFTLAW_SOURCE_DIR) + "/examples/delfly_pd.law"}},
      {"--board", {"--board", "upduino3"}},
      {"--law", {"--law", "x.law"}}};
  std::vector<std::string> extra;
  for (const auto& a : args)
    if (CLI::Option* given = a.rfind("--", 0) == 0 ? app->get_option_no_throw(a) : nullptr)
      for (CLI::Option* need : given->get_needs())
        if (std::find(args.begin(), args.end(), need->get_name()) == args.end() &&
            std::find(extra.begin(), extra.end(), need->get_name()) == extra.end()) {
          auto it = neededValue.find(need->get_name());
          if (it == neededValue.end()) return "no harmless value for " + need->get_name();
          extra.insert(extra.end(), it->second.begin(), it->second.end());
        }
  args.insert(args.end(), extra.begin(), extra.end());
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

/// CLI11's type name, with any validator's description after a colon ("UINT:[0, 10]").
bool isNumeric(const std::string& type) {
  std::string base = type.substr(0, type.find(':'));
  return base == "INT" || base == "UINT" || base == "FLOAT" || base == "NUMBER";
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
  // Every flag that names an output is checked before the work starts: here a path below a
  // regular file, which no command can create (a missing directory given to --out DIR is
  // created, so that is no error).
  fs::path file = fs::temp_directory_path() / ("shiftlaw-opt-file-" + std::to_string(::getpid()));
  std::ofstream(file) << "x";
  fs::path missing = file / "x.json";
  int outputs = 0;
  shiftlaw::tools::CliApp cli = buildCli();
  for (CLI::App* sub : cli.app->get_subcommands({}))
    for (CLI::Option* o : sub->get_options()) {
      if (!shiftlaw::tools::findValidator(o, "output-path")) continue;
      ++outputs;
      std::string e = parseError(sub->get_name(), {o->get_name(), missing.string()});
      EXPECT_NE(e.find(o->get_name()), std::string::npos)
          << sub->get_name() << " " << o->get_name() << ": " << e;
      EXPECT_NE(e.find("not a directory"), std::string::npos)
          << sub->get_name() << " " << o->get_name() << ": " << e;
    }
  fs::remove(file);
  EXPECT_GE(outputs, 11); // compile --out, eval --json, cosim x4, train --out, rollout, distill x3
}

// --target's choices are the target table's rows (compiler/targets), for every command that
// takes a target, and every row is accepted: there is no second list to fall behind.
TEST(Options, TargetChoicesAreTheTargetTable) {
  std::vector<std::string> table = shiftlaw::targetNames();
  std::string choices = fmt::format("{{{}}}", fmt::join(table, ", "));
  int commands = 0;
  shiftlaw::tools::CliApp cli = buildCli();
  for (CLI::App* sub : cli.app->get_subcommands({})) {
    CLI::Option* o = sub->get_option_no_throw("--target");
    if (!o) continue;
    ++commands;
    CLI::Validator* v = shiftlaw::tools::findValidator(o, "choice");
    ASSERT_NE(v, nullptr) << sub->get_name();
    EXPECT_EQ(v->get_description(), choices) << sub->get_name();
    for (const auto& name : table)
      EXPECT_EQ(parseError(sub->get_name(), {"--target", name}), "") << name;
  }
  EXPECT_EQ(commands, 4); // compile, synth, run, distill (--grid with --max-dsps)
  for (const auto& t : shiftlaw::allTargets())
    EXPECT_EQ(&shiftlaw::targetCaps(t.name), &t);
  EXPECT_THROW(shiftlaw::targetCaps("ice40lp1k"), shiftlaw::UserError);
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

namespace {

TEST(Options, EveryFlagIsInTheCliReference) {
  std::ifstream in(std::string(SHIFTLAW_SOURCE_DIR) + "/docs/cli.md");
  std::stringstream doc;
  doc << in.rdbuf();
  std::string text = doc.str();
  ASSERT_FALSE(text.empty());
  shiftlaw::tools::CliApp cli = buildCli();
  for (CLI::App* sub : cli.app->get_subcommands({})) {
    std::string heading = "## shiftlaw " + sub->get_name();
    size_t begin = text.find(heading);
    ASSERT_NE(begin, std::string::npos) << "docs/cli.md has no section " << heading;
    size_t end = text.find("\n## ", begin + heading.size());
    std::string section = text.substr(begin, end - begin);
    for (CLI::Option* o : sub->get_options()) {
      if (o->get_positional() || o->get_name() == "--help") continue;
      EXPECT_NE(section.find("`" + o->get_name()), std::string::npos)
          << sub->get_name() << " " << o->get_name() << " is not documented in its section of "
          << "docs/cli.md";
    }
  }
}

TEST(Options, TheReadmeLawCompilesWithoutWarnings) {
  std::ifstream in(std::string(SHIFTLAW_SOURCE_DIR) + "/README.md");
  std::stringstream doc;
  doc << in.rdbuf();
  std::string readme = doc.str(), law;
  // The indented block that follows "A law file:".
  size_t at = readme.find("A law file:");
  ASSERT_NE(at, std::string::npos);
  std::istringstream lines(readme.substr(at));
  std::string line;
  std::getline(lines, line);
  std::getline(lines, line); // blank
  while (std::getline(lines, line) && line.rfind("    ", 0) == 0)
    law += line.substr(4) + "\n";
  ASSERT_NE(law.find("output"), std::string::npos) << law;
  shiftlaw::CompiledDesign d = shiftlaw::compileLawText("readme.law", law, {});
  EXPECT_TRUE(d.warnings.empty()) << d.warnings.front();
}

} // namespace

namespace {

TEST(Options, EveryDiagnosticCodeIsDocumented) {
  std::string docs;
  for (const char* d : {"/docs/cli.md", "/docs/law-format.md"}) {
    std::ifstream in(std::string(SHIFTLAW_SOURCE_DIR) + d);
    std::stringstream s;
    s << in.rdbuf();
    docs += s.str();
  }
  std::regex code(R"([\"\[]([EW]-[a-z]+(?:-[a-z]+)*)[\"\]])");
  std::set<std::string> codes;
  for (const char* dir : {"compiler", "sim", "synth", "trainer", "tools", "support", "runtime"})
    for (const auto& e :
         fs::recursive_directory_iterator(std::string(SHIFTLAW_SOURCE_DIR) + "/" + dir)) {
      if (e.path().extension() != ".cpp" && e.path().extension() != ".h") continue;
      std::ifstream in(e.path());
      std::stringstream s;
      s << in.rdbuf();
      std::string text = s.str();
      for (std::sregex_iterator it(text.begin(), text.end(), code), end; it != end; ++it)
        codes.insert((*it)[1]);
    }
  EXPECT_GT(codes.size(), 30u);
  for (const auto& c : codes)
    EXPECT_NE(docs.find(c), std::string::npos) << c << " is used but in no doc";
}

} // namespace

namespace {

using shiftlaw::testing::documentedCommands;
using shiftlaw::testing::shellWords;
using shiftlaw::testing::tutorialCommands;

// Every command the README and docs/ show is one the command line accepts: its subcommand,
// every flag, every value's range and choice, every output directory's parent (from a scratch
// directory laid out like the source tree: examples/ and out/).
TEST(Options, EveryDocumentedCommandParses) {
  fs::path scratch = fs::temp_directory_path() / fmt::format("shiftlaw-docs-{}", ::getpid());
  fs::remove_all(scratch);
  fs::create_directories(scratch / "out");
  fs::create_symlink(fs::path(SHIFTLAW_SOURCE_DIR) / "examples", scratch / "examples");
  fs::path cwd = fs::current_path();
  fs::current_path(scratch);
  int checked = 0;
  std::vector<fs::path> files{fs::path(SHIFTLAW_SOURCE_DIR) / "README.md"};
  for (const auto& e : fs::directory_iterator(fs::path(SHIFTLAW_SOURCE_DIR) / "docs"))
    if (e.path().extension() == ".md") files.push_back(e.path());
  for (const fs::path& file : files)
    for (const auto& [where, command] : documentedCommands(file)) {
      // A shell loop's variable stands for one of its values.
      std::string text = std::regex_replace(command, std::regex(R"(\$\{?n\}?)"), "1");
      std::vector<std::string> words = shellWords(text);
      words.erase(words.begin()); // build/shiftlaw
      std::reverse(words.begin(), words.end());
      shiftlaw::tools::CliApp cli = buildCli();
      try {
        cli.app->parse(words);
      } catch (const CLI::ParseError& e) {
        ADD_FAILURE() << where << ": `" << command << "` does not parse: " << e.what();
      }
      ++checked;
    }
  // The tutorial's table gives each stage's single command inline, DIR standing for the run's
  // directory.
  int inlineChecked = 0;
  for (const char* stage : {"rollout", "distill", "analyze"}) // as the tutorial makes them
    fs::create_directories(scratch / "out" / stage);
  for (const std::string& inlineCommand :
       tutorialCommands(fs::path(SHIFTLAW_SOURCE_DIR) / "docs" / "tutorial.md")) {
    std::string command = std::regex_replace(inlineCommand, std::regex("DIR"), "out");
    std::vector<std::string> words = shellWords(command);
    std::reverse(words.begin(), words.end());
    shiftlaw::tools::CliApp cli = buildCli();
    try {
      cli.app->parse(words);
    } catch (const CLI::ParseError& e) {
      ADD_FAILURE() << "tutorial.md: `shiftlaw " << command << "` does not parse: " << e.what();
    }
    ++inlineChecked;
  }
  fs::current_path(cwd);
  fs::remove_all(scratch);
  EXPECT_GT(checked, 30);      // the README's and reproduce.md's commands at least
  EXPECT_GE(inlineChecked, 9); // a command per stage but the sweep and the report
}

} // namespace
