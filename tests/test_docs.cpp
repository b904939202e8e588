// Every shiftlaw command the README and docs/ show, run as a reader would run it: in the order
// the page gives them, from a scratch directory laid out like the source tree (build/shiftlaw,
// examples/), each file in its own directory. Each must exit 0. (test_options parses the same
// commands flag by flag.)
//
// So the suite stays minutes long, the episodes are cut, the same way for every command:
// a seed range of more than 10 seeds keeps its first 10, --episodes more than 10 becomes 10,
// training runs 4096 steps, a shell loop's body runs with its first value, and a pendulum
// `run` with the default recipe starts from run.fresh's finished run (so it redoes only what its
// flags change). Other runs (`run --env mountaincar`) run whole.
//
// Not run here: `run --preset thesis` (half an hour) and `run --env delfly` (5 minutes; both
// have their numbers in docs/tutorial.md, and their stages are tested one by one), the
// commands another test runs exactly (kRunElsewhere names the test),
// benchmarks, fuzzers and scripts with their own time budgets (reproduce.md says
// how long), `ctest` lines (the suite itself), `bash scripts/main.sh` (CI's fresh clone runs
// it), and git checkouts.
#include "tests/support/doc_commands.h"
#include "tests/support/run.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <regex>

namespace shiftlaw::testing {
namespace {

namespace fs = std::filesystem;

const fs::path kRunDir = fs::path(SHIFTLAW_RUN_DIR) / "pendulum";

/// The command with the cuts of the file comment.
std::string shortened(std::string command) {
  command = std::regex_replace(command, std::regex(R"(\$\{?n\}?)"), "1");
  std::smatch m;
  std::regex seeds(
      R"((--(?:seeds|report-seeds|eval-seeds|select-seeds|refine-seeds) )(\d+)\.\.(\d+))");
  std::string out;
  auto begin = command.cbegin();
  while (std::regex_search(begin, command.cend(), m, seeds)) {
    unsigned long a = std::stoul(m[2]), b = std::stoul(m[3]);
    out += std::string(begin, m[0].first) + m[1].str() +
           fmt::format("{}..{}", a, b - a + 1 > 10 ? a + 9 : b);
    begin = m[0].second;
  }
  out += std::string(begin, command.cend());
  std::regex episodes(R"(--episodes (\d+))");
  if (std::regex_search(out, m, episodes) && std::stoul(m[1]) > 10)
    out = std::regex_replace(out, episodes, "--episodes 10");
  if (out.find(" train ") != std::string::npos && out.find("--steps") == std::string::npos &&
      out.find("--merge") == std::string::npos)
    out += " --steps 4096";
  return out;
}

/// Commands another test runs exactly as written (on a copy of the same finished run), with
/// that test: the suite runs each once.
const std::vector<std::pair<std::string, std::string>> kRunElsewhere{
    {"run --out out/pendulum --target xc7", "RunCached, ChangingTheTargetRedoesTheStudentOnward"}};

/// False for the commands the file comment leaves out: the thesis preset takes half an hour,
/// the DelFly's run 5 minutes.
bool runsHere(const std::string& command) {
  for (const auto& [text, test] : kRunElsewhere)
    if (command.find(text) != std::string::npos) return false;
  bool delflyRun = command.find(" run ") != std::string::npos &&
                   command.find("--env delfly") != std::string::npos;
  return command.find("--preset thesis") == std::string::npos && !delflyRun;
}

TEST(DocCommands, TheCommandsRunElsewhereAreRunThere) {
  std::string tests = readFile(fs::path(SHIFTLAW_SOURCE_DIR) / "tests" / "test_run.cpp");
  for (const auto& [text, test] : kRunElsewhere) {
    EXPECT_NE(tests.find("TEST(" + test + ")"), std::string::npos) << test;
    std::string flags = text.substr(text.find(" --target"));
    EXPECT_NE(tests.find("\"" + flags + "\""), std::string::npos) << test << " runs " << flags;
  }
}

/// A scratch tree for one page: build/shiftlaw, examples/, out/.
fs::path readerTree(const std::string& name) {
  fs::path dir = scratchDir("docs-" + name);
  fs::create_directories(dir / "build");
  fs::create_symlink(binary(), dir / "build" / "shiftlaw");
  fs::create_symlink(fs::path(SHIFTLAW_SOURCE_DIR) / "examples", dir / "examples");
  fs::create_directories(dir / "out");
  return dir;
}

/// The --out of a `run` command, when it is the pendulum default recipe (no --env or
/// --env pendulum, no --preset): run.fresh's run is copied there first.
void seedPendulumRun(const fs::path& tree, const std::string& command) {
  if (command.find(" run ") == std::string::npos) return;
  if (command.find("--preset") != std::string::npos) return;
  if (command.find("--env") != std::string::npos &&
      command.find("--env pendulum") == std::string::npos)
    return;
  std::smatch m;
  if (!std::regex_search(command, m, std::regex(R"(--out (\S+))"))) return;
  fs::path out = tree / m[1].str();
  if (fs::exists(out / "summary.json")) return;
  ASSERT_TRUE(fs::exists(kRunDir / "summary.json")) << "run.fresh makes " << kRunDir;
  fs::create_directories(out.parent_path());
  fs::copy(kRunDir, out, fs::copy_options::recursive);
}

int runIn(const fs::path& tree, const std::string& command) {
  auto start = std::chrono::steady_clock::now();
  RunResult r = run(fmt::format("cd '{}' && PATH='{}':\"$PATH\" {}", tree.string(),
                                fs::path(binary()).parent_path().string(), command));
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%6.1f s  %s\n", seconds, command.c_str()); // where the suite's time goes
  EXPECT_EQ(r.status, 0) << "`" << command << "`:\n" << r.out.substr(0, 4000);
  return r.status;
}

class DocCommands : public ::testing::TestWithParam<std::string> {};

TEST_P(DocCommands, EveryShiftlawCommandRuns) {
  fs::path page = fs::path(SHIFTLAW_SOURCE_DIR) / GetParam();
  fs::path tree = readerTree(page.stem().string());
  int ran = 0;
  for (const auto& [where, command] : documentedCommands(page)) {
    SCOPED_TRACE(where);
    if (!runsHere(command)) continue;
    std::string c = shortened(command);
    seedPendulumRun(tree, c);
    if (runIn(tree, c) != 0) return; // later commands read this one's output
    ++ran;
  }
  EXPECT_GT(ran, 0) << page << " shows no command";
}

/// README.md and every page of docs/ that shows a build/shiftlaw command run here.
std::vector<std::string> pagesWithCommands() {
  std::vector<std::string> pages{"README.md"};
  std::vector<std::string> docs;
  for (const auto& e : fs::directory_iterator(fs::path(SHIFTLAW_SOURCE_DIR) / "docs"))
    if (e.path().extension() == ".md")
      for (const auto& [where, command] : documentedCommands(e.path()))
        if (runsHere(command)) {
          docs.push_back("docs/" + e.path().filename().string());
          break;
        }
  std::sort(docs.begin(), docs.end());
  pages.insert(pages.end(), docs.begin(), docs.end());
  return pages;
}

INSTANTIATE_TEST_SUITE_P(Pages, DocCommands, ::testing::ValuesIn(pagesWithCommands()),
                         [](const auto& info) { return fs::path(info.param).stem().string(); });

// The tutorial's single-stage commands, DIR a fresh directory: each stage's equivalent of what
// `run` does, in order.
TEST(DocCommands, TheTutorialsStageCommandsRun) {
  fs::path tree = readerTree("tutorial");
  for (const char* stage : {"rollout", "distill", "analyze"}) // the tutorial makes these first
    fs::create_directories(tree / "out" / stage);
  int ran = 0;
  for (const std::string& command :
       tutorialCommands(fs::path(SHIFTLAW_SOURCE_DIR) / "docs" / "tutorial.md")) {
    std::string c = shortened("shiftlaw " + std::regex_replace(command, std::regex("DIR"), "out"));
    SCOPED_TRACE(c);
    if (runIn(tree, c) != 0) return;
    ++ran;
  }
  EXPECT_GE(ran, 9);
}

} // namespace
} // namespace shiftlaw::testing
