// Ctrl-C at any moment leaves nothing half-written: each command is interrupted (SIGINT) at a
// spread of delays, from before it has read its input to after it has finished, and its
// output directory then holds either the whole result or nothing of it, never a temporary.
#include "support/run.h"

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <spawn.h>
#include <thread>

extern char** environ;

using namespace shiftlaw::testing;
namespace fs = std::filesystem;

namespace {

struct Outcome {
  bool finished;  ///< exited on its own (before the signal)
  int exitStatus; ///< if finished
  int signal;     ///< if killed
};

/// Runs argv, sends SIGINT after `delay`, waits for it.
Outcome interruptAfter(const std::vector<std::string>& argv, std::chrono::microseconds delay) {
  std::vector<char*> args;
  for (const auto& a : argv)
    args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  EXPECT_EQ(rc, 0);
  std::this_thread::sleep_for(delay);
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFEXITED(status)) return {true, WEXITSTATUS(status), 0};
  return {false, -1, WIFSIGNALED(status) ? WTERMSIG(status) : -1};
}

std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> found;
  if (!fs::exists(dir)) return found;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp-") != std::string::npos)
      found.push_back(e.path().string());
  return found;
}

/// A law that takes a few hundred milliseconds to compile, so signals land in every phase.
std::string slowLaw(const fs::path& dir) {
  fs::path p = dir / "slow.law";
  std::ofstream(p) << "input a in [-1, 1]\ninput b in [-1, 1]\ninput c in [-1, 1]\n"
                      "input d in [-1, 1]\noutput u in [-2, 2]\n"
                      "u = 2^-12 * (a + b + c + d + 1)^8\n";
  return p.string();
}

TEST(Cancellation, CompileLeavesAWholeDesignOrNothing) {
  fs::path dir = scratchDir("cancel-compile");
  std::string law = slowLaw(dir);
  int interrupted = 0, finished = 0;
  for (int us : {0, 1000, 3000, 10000, 20000, 40000, 70000, 100000, 150000, 250000, 400000, 800000,
                 2000000}) {
    fs::path out = dir / ("out" + std::to_string(us));
    Outcome o = interruptAfter({binary(), "compile", law, "--out", out.string()},
                               std::chrono::microseconds(us));
    EXPECT_TRUE(temporaries(dir).empty()) << "after " << us << " us: " << temporaries(dir)[0];
    if (o.finished) {
      ++finished;
      EXPECT_EQ(o.exitStatus, 0);
      EXPECT_TRUE(fs::exists(out / "report.json"));
    } else {
      ++interrupted;
      EXPECT_EQ(o.signal, SIGINT) << "ends by the signal, so shells see status 130";
      // Whole or nothing: a directory that exists is a complete design.
      if (fs::exists(out)) {
        EXPECT_TRUE(fs::exists(out / "report.json")) << "partial design after " << us << " us";
        EXPECT_TRUE(fs::exists(out / "slow.v"));
        EXPECT_TRUE(fs::exists(out / "model.json"));
      }
    }
  }
  EXPECT_GT(interrupted, 0) << "no delay interrupted the compile: make the law slower";
  EXPECT_GT(finished, 0) << "no delay let the compile finish: the test proves less";
}

TEST(Cancellation, FileWritersLeaveNoTemporary) {
  // rollout writes one large CSV at its end; distill and eval write JSON: the writes are where
  // a temporary could be left, so interrupt around them too.
  fs::path dir = scratchDir("cancel-eval");
  for (int us : {0, 2000, 10000, 30000, 60000, 100000, 200000, 400000}) {
    fs::path json = dir / ("eval" + std::to_string(us) + ".json");
    Outcome o = interruptAfter({binary(), "eval", "--env", "pendulum", "--law",
                                examplePath("thesis_raw.law"), "--seeds", "0..299", "--json",
                                json.string()},
                               std::chrono::microseconds(us));
    EXPECT_TRUE(temporaries(dir).empty()) << "after " << us << " us";
    if (!o.finished) {
      EXPECT_EQ(o.signal, SIGINT);
    }
    if (fs::exists(json)) EXPECT_NE(readFile(json).find("\"mean\""), std::string::npos);
  }
}

} // namespace
