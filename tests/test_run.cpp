// `shiftlaw run` end to end, through the binary as a user runs it (tests/CMakeLists.txt says how
// the four entries share one finished run): the pendulum defaults meet the issue's acceptance,
// a second run changes nothing, a target change redoes the student onward only, damage and bad
// input are clear errors with exit status 2, and a run killed in any stage resumes to the same
// summary.
#include "pipeline/recipe.h"
#include "pipeline/stages.h"
#include "tests/support/browser.h"
#include "tests/support/run.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <thread>

namespace shiftlaw::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kRunDir = fs::path(SHIFTLAW_RUN_DIR) / "pendulum";
/// summary.json without what differs between two identical runs: timings, and the verdict
/// (which quotes none).
json stableSummary(const fs::path& dir) {
  json s = json::parse(readFile(dir / "summary.json"));
  s.erase("stage_seconds");
  s.erase("wall_seconds");
  return s;
}

/// Every file under `dir` (not the lock) with its content.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != ".lock")
      files[fs::relative(e.path(), dir).string()] = readFile(e.path());
  return files;
}

/// The stages a run's output says it ran and skipped.
std::pair<std::vector<std::string>, std::vector<std::string>> ranAndCached(const std::string& out) {
  std::vector<std::string> ran, cached;
  std::regex line(R"(\[\d+/\d+\] (\w+) +(done in|cached))");
  for (auto it = std::sregex_iterator(out.begin(), out.end(), line); it != std::sregex_iterator();
       ++it)
    ((*it)[2] == "cached" ? cached : ran).push_back((*it)[1]);
  return {ran, cached};
}

fs::path copyOfTheRun(const std::string& name) {
  fs::path dir = scratchDir(name);
  fs::copy(kRunDir, dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  return dir;
}

TEST(RunFresh, ThePendulumDefaultsMeetTheAcceptance) {
  fs::remove_all(kRunDir);
  fs::create_directories(kRunDir.parent_path());
  RunResult r = run(binary() + " run --out " + kRunDir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("report: " + kRunDir.string() + "/report.html"), std::string::npos);
  json s = json::parse(readFile(kRunDir / "summary.json"));
  // DESIGN 1.1's keys.
  for (const char* key : {"env", "teacher", "law", "rtl", "teacher_mean", "student_float_mean",
                          "student_rtl_mean", "terms", "dsp", "fmax_mhz", "wall_seconds"})
    EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_EQ(s["env"], "pendulum");
  EXPECT_TRUE(fs::exists(kRunDir / s["teacher"].get<std::string>() / "policy.json"));
  EXPECT_TRUE(fs::exists(kRunDir / s["law"].get<std::string>()));
  EXPECT_TRUE(fs::exists(kRunDir / s["rtl"].get<std::string>() / "report.json"));
  // The issue's bar: the RTL student within 15 of its teacher, on at most 8 SB_MAC16, with
  // RTL returns equal to the fixed-point ones.
  EXPECT_GE(s["student_rtl_mean"].get<double>(), s["teacher_mean"].get<double>() - 15);
  EXPECT_LE(s["dsp"].get<int>(), 8);
  EXPECT_EQ(s["target"], "ice40up5k");
  EXPECT_TRUE(s["rtl_equals_fixed"].get<bool>());
  EXPECT_EQ(s["student_rtl_mean"], s["student_fixed_mean"]);
  EXPECT_GT(s["fmax_mhz"].get<double>(), 12); // the UP5K board clock
  // Issue 31's bar: the RTL student within 5 of the teacher; a spectral radius of at most 0.95
  // at upright, float and fixed; in 95 % of the episodes the last half holds th within 0.2 deg
  // peak to peak with the torque moving 0.02 N m a step at most on average.
  EXPECT_GE(s["student_rtl_mean"].get<double>(), s["teacher_mean"].get<double>() - 5);
  EXPECT_EQ(s["loop"]["point"], "upright");
  EXPECT_LE(s["loop"]["spectral_radius"].get<double>(), 0.95);
  EXPECT_LE(s["loop"]["fixed_spectral_radius"].get<double>(), 0.95);
  EXPECT_GE(s["hold_rtl"]["fraction"].get<double>(), 0.95);
  EXPECT_EQ(s["hold_rtl"]["limit_cycles"], 0);
  json cosim = json::parse(readFile(kRunDir / "cosim" / "cosim.json"));
  EXPECT_EQ(cosim["episodes"].size(), 1000u);
  EXPECT_EQ(cosim["episodes"][0]["seed"], 0);
  // The hold judged by the issue's tolerances: 0.2 deg of th, 0.02 N m a step.
  EXPECT_EQ(cosim["hold"]["signal"], "th");
  EXPECT_NEAR(cosim["hold"]["tolerance_peak_to_peak"].get<double>(), 0.2 * M_PI / 180, 1e-15);
  EXPECT_EQ(cosim["hold"]["tolerance_action_step"], json::array({0.02}));
  // report.md links figures that exist; report.html embeds them and they all decode.
  std::string md = readFile(kRunDir / "report.md");
  std::regex image(R"(!\[[^\]]*\]\(([^)]+)\))");
  int images = 0;
  for (auto it = std::sregex_iterator(md.begin(), md.end(), image); it != std::sregex_iterator();
       ++it, ++images)
    EXPECT_TRUE(fs::exists(kRunDir / (*it)[1].str())) << (*it)[1];
  // histogram, trajectory, eigenvalues, hold, coefficients, two sweeps, resources, curves
  EXPECT_EQ(images, 9);
  for (const char* section :
       {"## Closed loop", "## At the operating point", "## The student law", "## Distillation",
        "## Quantisation", "## Hardware", "## The teacher"})
    EXPECT_NE(md.find(section), std::string::npos) << section;
  ImageCount c = countDecodedImages(kRunDir / "report.html", scratchDir("run-browser"));
  ASSERT_TRUE(c.error.empty()) << c.error;
  EXPECT_EQ(c.total, images);
  EXPECT_EQ(c.decoded, images);
  std::string shot = screenshot(kRunDir / "report.html", kRunDir / "report-screenshot.png", 1200,
                                3000, scratchDir("run-screenshot"));
  EXPECT_EQ(shot, "");
  // The docs quote this run (issue 32: they fell behind the code): the tutorial's verdict is the
  // verdict word for word, and the README's sentence has its numbers.
  auto words = [](const std::string& text) {
    std::istringstream in(text);
    std::string word, out;
    while (in >> word)
      out += (out.empty() ? "" : " ") + word;
    return out;
  };
  std::string tutorial = readFile(fs::path(SHIFTLAW_SOURCE_DIR) / "docs" / "tutorial.md");
  auto from = tutorial.find("    pendulum (fast preset, ice40up5k):");
  ASSERT_NE(from, std::string::npos);
  std::string quoted = words(tutorial.substr(from, tutorial.find("\n\n", from) - from));
  auto verdictAt = r.out.find("pendulum (fast preset, ice40up5k):");
  ASSERT_NE(verdictAt, std::string::npos) << r.out;
  EXPECT_EQ(quoted, words(r.out.substr(verdictAt, r.out.find('\n', verdictAt) - verdictAt)));
  std::string readme = words(readFile(fs::path(SHIFTLAW_SOURCE_DIR) / "README.md"));
  std::smatch m;
  std::regex sentence(
      R"(finds a (\d+)-term SBQ pendulum student whose RTL scores (-?[0-9.]+) )"
      R"(against its SAC teacher's (-?[0-9.]+) over seeds 0\.\.999, on (\d+) SB_MAC16)");
  ASSERT_TRUE(std::regex_search(readme, m, sentence));
  EXPECT_EQ(std::stoi(m[1]), s["terms"].get<int>());
  EXPECT_EQ(m[2].str(), fmt::format("{:.1f}", s["student_rtl_mean"].get<double>()));
  EXPECT_EQ(m[3].str(), fmt::format("{:.1f}", s["teacher_mean"].get<double>()));
  EXPECT_EQ(std::stoi(m[4]), s["dsp"].get<int>());
}

TEST(RunCached, ASecondRunChangesNothing) {
  auto before = snapshot(kRunDir);
  auto start = std::chrono::steady_clock::now();
  RunResult r = run(binary() + " run --out " + kRunDir.string());
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(r.status, 0) << r.out;
  auto [ran, cached] = ranAndCached(r.out);
  EXPECT_TRUE(ran.empty()) << r.out;
  EXPECT_EQ(cached.size(), pipeline::stageNames().size()) << r.out;
  EXPECT_EQ(snapshot(kRunDir), before);
  RecordProperty("second_run_seconds", std::to_string(seconds));
}

// The student is ranked in the fixed point of the run's target (the numbers its hardware
// computes), so a target change redoes the student's search and everything after it, and keeps
// the teacher.
TEST(RunCached, ChangingTheTargetRedoesTheStudentOnward) {
  fs::path dir = copyOfTheRun("run-target");
  RunResult r = run(binary() + " run --out " + dir.string() + " --target xc7");
  ASSERT_EQ(r.status, 0) << r.out;
  auto [ran, cached] = ranAndCached(r.out);
  EXPECT_EQ(ran, (std::vector<std::string>{"distill", "compile", "verify", "synth", "cosim", "eval",
                                           "analyze", "scenarios", "sweep", "report"}))
      << r.out;
  EXPECT_EQ(cached, (std::vector<std::string>{"train", "rollout", "thesis"})) << r.out;
  json s = json::parse(readFile(dir / "summary.json"));
  EXPECT_EQ(s["target"], "xc7");
  // The same law on another target: the same closed loop, to the bit.
  EXPECT_EQ(s["teacher_mean"], stableSummary(kRunDir)["teacher_mean"]);
}

TEST(RunCached, ADamagedStageIsAUserErrorUntilForced) {
  fs::path dir = copyOfTheRun("run-damaged");
  std::string cmd = binary() + " run --out " + dir.string();
  // A result edited by hand: exit 2, the file named, the way out given, nothing written.
  std::ofstream(dir / "report" / "report.md", std::ios::app) << "\nedited\n";
  auto before = snapshot(dir);
  RunResult r = run(cmd);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("report/report.md' changed after the report stage wrote it"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("--force report"), std::string::npos) << r.out;
  EXPECT_EQ(snapshot(dir), before);
  r = run(cmd + " --force report");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(stableSummary(dir), stableSummary(kRunDir));
  // A manifest edited by hand, and one that no longer parses.
  fs::path manifest = dir / "eval" / "manifest.json";
  std::string text = readFile(manifest);
  std::ofstream(manifest) << std::regex_replace(text, std::regex("0\\.\\.999"), "0..9");
  r = run(cmd);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("edited by hand"), std::string::npos) << r.out;
  std::ofstream(manifest) << text.substr(0, text.size() / 2);
  r = run(cmd);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find(manifest.string() + ":"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("invalid JSON"), std::string::npos) << r.out;
}

TEST(RunBadInput, ClearMessagesAndExitStatusTwo) {
  fs::path dir = scratchDir("run-bad");
  struct Case {
    std::string args, message;
  };
  std::ofstream(dir / "a-file") << "x";
  fs::create_directories(dir / "locked");
  fs::permissions(dir / "locked", fs::perms::owner_read | fs::perms::owner_exec);
  std::vector<Case> cases{
      {"--env acrobot", "--env: unknown value 'acrobot'"},
      {"--preset slow", "--preset"},
      {"--out " + (dir / "a-file").string(), "a-file"},
      {"--out /proc/shiftlaw-run", "/proc"},
      {"--force distil --out " + (dir / "x").string(), "--force 'distil': not a stage"},
      {"--until everything --out " + (dir / "y").string(), "--until 'everything': not a stage"},
      {"--target virtex --out " + (dir / "z").string(), "--target"},
      {"--frobnicate", "--frobnicate"},
  };
  if (::geteuid() != 0) // root writes anywhere
    cases.push_back({"--out " + (dir / "locked" / "run").string(), "locked"});
  for (const Case& c : cases) {
    RunResult r = run(binary() + " run " + c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << c.args << "\n" << r.out;
  }
  // Nothing was created for the runs that never started.
  EXPECT_FALSE(fs::exists(dir / "x"));
  EXPECT_FALSE(fs::exists(dir / "y"));
  EXPECT_FALSE(fs::exists(dir / "z"));
  fs::permissions(dir / "locked", fs::perms::owner_all);
}

/// A `shiftlaw run` child whose output is read line by line.
class Child {
public:
  explicit Child(const std::vector<std::string>& argv) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe");
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fds[1], 1);
      ::dup2(fds[1], 2);
      ::close(fds[0]);
      std::vector<char*> args;
      for (const auto& a : argv)
        args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    fd_ = fds[0];
  }
  ~Child() {
    if (pid_ > 0) kill();
    ::close(fd_);
  }

  /// Reads until a line contains `marker`; false when the child's output ended first.
  bool waitFor(const std::string& marker) {
    while (true) {
      size_t nl;
      while ((nl = buffer_.find('\n')) != std::string::npos) {
        std::string line = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        log_ += line + "\n";
        if (line.find(marker) != std::string::npos) return true;
      }
      char chunk[4096];
      ssize_t n = ::read(fd_, chunk, sizeof chunk);
      if (n <= 0) return false;
      buffer_.append(chunk, static_cast<size_t>(n));
    }
  }

  void kill() {
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }

  const std::string& log() const { return log_; }

private:
  pid_t pid_ = -1;
  int fd_ = -1;
  std::string buffer_, log_;
};

TEST(RunInterrupted, AKilledRunResumesToTheSameSummary) {
  fs::path dir = fs::path(SHIFTLAW_RUN_DIR) / "pendulum-killed";
  fs::remove_all(dir);
  std::vector<std::string> argv{binary(), "run", "--out", dir.string()};
  // Each pass kills the run (SIGKILL: no handler runs) this long after the stage started; the
  // stages before it are cached by then. Short stages are killed as soon as they start. verify
  // and cosim build their models against Verilator's cached runtime in about 2 s, so they are
  // caught 1 s in.
  std::vector<std::pair<std::string, double>> kills{
      {"train", 4}, {"rollout", 0}, {"distill", 15}, {"compile", 0}, {"verify", 1},
      {"synth", 6}, {"cosim", 1},   {"eval", 0},     {"sweep", 8},   {"report", 0}};
  std::string log;
  for (const auto& [stage, delay] : kills) {
    Child child(argv);
    bool started = child.waitFor("] " + stage + " ");
    log += child.log();
    ASSERT_TRUE(started) << "the run ended before " << stage << " started:\n" << log;
    std::this_thread::sleep_for(std::chrono::duration<double>(delay));
    child.kill();
    // The long stages are caught half-way: their work directory exists and the stage does not
    // look done. (Whatever a kill interrupts, the next run checks every manifest it trusts.)
    if (delay > 0) {
      EXPECT_TRUE(fs::exists(dir / ".work" / stage)) << stage << " was not running:\n" << log;
      EXPECT_FALSE(fs::exists(dir / stage)) << stage << " looks done after its kill";
    }
  }
  RunResult r = run(binary() + " run --out " + dir.string());
  ASSERT_EQ(r.status, 0) << log << r.out;
  EXPECT_EQ(stableSummary(dir), stableSummary(kRunDir)) << log << r.out;
  EXPECT_FALSE(fs::exists(dir / ".work"));
}

} // namespace
} // namespace shiftlaw::testing
