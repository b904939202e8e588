// shiftlaw train, rollout and eval --policy end to end: learning that reaches the acceptance
// bar in seconds (CartPole, Pendulum PPO), sharding and merging, resuming, determinism across
// runs, the rollout CSV, and bad input.
#include "support/run.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

using namespace shiftlaw::testing;
namespace fs = std::filesystem;

namespace {

nlohmann::json results(const fs::path& dir) {
  return nlohmann::json::parse(readFile(dir / "results.json"));
}

double evalMean(const std::string& env, const fs::path& policy, const std::string& seeds) {
  fs::path json = policy / "eval.json";
  RunResult r = run(binary() + " eval --env " + env + " --policy " + policy.string() + " --seeds " +
                    seeds + " --json " + json.string());
  EXPECT_EQ(r.status, 0) << r.out;
  return nlohmann::json::parse(readFile(json))["mean"].get<double>();
}

// CartPole-v1 with the zoo's PPO: 500 steps on at least 99 of 100 seeded episodes.
TEST(Train, CartPolePpoBalancesForTheFullEpisode) {
  fs::path dir = scratchDir("train-cartpole");
  RunResult r = run(binary() + " train --env cartpole --algo ppo --preset zoo --seeds 0 --out " +
                    dir.string() + " --no-plot --report-seeds 0..99");
  ASSERT_EQ(r.status, 0) << r.out;
  fs::path json = dir / "eval.json";
  RunResult e = run(binary() + " eval --env cartpole --policy " + (dir / "best").string() +
                    " --seeds 0..99 --json " + json.string());
  ASSERT_EQ(e.status, 0) << e.out;
  int full = 0;
  nlohmann::json episodes = nlohmann::json::parse(readFile(json))["episodes"];
  for (const auto& ep : episodes)
    full += ep["return"].get<double>() == 500;
  EXPECT_GE(full, 99);
}

// Pendulum-v1, PPO, 100k steps (the fast preset): mean >= -200 over seeds 0..999 for at least
// two of three training seeds.
TEST(Train, PendulumPpoReachesTheBar) {
  fs::path dir = scratchDir("train-pendulum-ppo");
  RunResult r =
      run(binary() + " train --env pendulum --algo ppo --preset fast --seeds 0..2 --out " +
          dir.string() + " --no-plot --report-seeds 0..9");
  ASSERT_EQ(r.status, 0) << r.out;
  int good = 0;
  for (int s = 0; s < 3; ++s)
    good += evalMean("pendulum", dir / "runs" / ("ppo-s" + std::to_string(s)), "0..999") >= -200;
  EXPECT_GE(good, 2);
  auto j = results(dir);
  EXPECT_EQ(j["runs"].size(), 3u);
  EXPECT_EQ(j["teacher"].get<std::string>().rfind("ppo-s", 0), 0u);
  EXPECT_TRUE(fs::exists(dir / "best" / "policy.json"));
  EXPECT_TRUE(fs::exists(dir / "curves.csv"));
}

// Two shards and a merge select the same teacher, with the same numbers, as one run of the
// whole grid; a second identical command resumes (trains nothing) and changes nothing.
TEST(Train, ShardsMergeToTheUnshardedResult) {
  fs::path root = scratchDir("train-shards");
  std::string common = " --env pendulum --algo all --preset zoo --net 16,16 --steps 1500 "
                       "--seeds 0 --no-plot --report-seeds 0..9 --select-seeds 100..119";
  RunResult whole = run(binary() + " train" + common + " --out " + (root / "whole").string());
  ASSERT_EQ(whole.status, 0) << whole.out;
  for (int i = 0; i < 2; ++i) {
    RunResult s = run(binary() + " train" + common + " --shard " + std::to_string(i) + "/2 --out " +
                      (root / ("shard" + std::to_string(i))).string());
    ASSERT_EQ(s.status, 0) << s.out;
    EXPECT_FALSE(fs::exists(root / ("shard" + std::to_string(i)) / "best"));
  }
  RunResult m = run(binary() + " train" + common + " --merge " + (root / "shard0").string() + " " +
                    (root / "shard1").string() + " --out " + (root / "merged").string());
  ASSERT_EQ(m.status, 0) << m.out;
  auto a = results(root / "whole"), b = results(root / "merged");
  EXPECT_EQ(a["teacher"], b["teacher"]);
  for (auto* j : {&a, &b}) // wall-clock times differ from run to run; nothing else may
    for (auto& [algo, best] : (*j)["best_per_algo"].items())
      best.erase("seconds");
  EXPECT_EQ(a["best_per_algo"], b["best_per_algo"]);
  EXPECT_EQ(readFile(root / "whole" / "best" / "policy.json"),
            readFile(root / "merged" / "best" / "policy.json"));

  RunResult again = run(binary() + " train" + common + " --out " + (root / "whole").string());
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_NE(again.out.find("already done (resumed)"), std::string::npos) << again.out;
  auto c = results(root / "whole");
  for (auto& [algo, best] : c["best_per_algo"].items())
    best.erase("seconds");
  EXPECT_EQ(c["best_per_algo"], a["best_per_algo"]);
}

// rollout writes one row per control step: episode, step, raw and normalised observation,
// the action; its returns are the policy's.
TEST(Train, RolloutCsv) {
  fs::path dir = scratchDir("train-rollout");
  RunResult r = run(binary() +
                    " train --env pendulum --algo sac --preset zoo --net 16,16 "
                    "--steps 800 --seeds 0 --normalize --no-plot --report-seeds 0..1 --out " +
                    dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  fs::path csv = dir / "roll.csv";
  RunResult ro = run(binary() + " rollout --policy " + (dir / "best").string() +
                     " --env pendulum --episodes 3 --out " + csv.string());
  ASSERT_EQ(ro.status, 0) << ro.out;
  std::istringstream in(readFile(csv));
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header, "episode,step,cos_th,sin_th,thdot,norm_cos_th,norm_sin_th,norm_thdot,torque");
  int rows = 0;
  while (std::getline(in, line))
    ++rows;
  EXPECT_EQ(rows, 3 * 200);
  EXPECT_NE(ro.out.find("seeds 100000..100002"), std::string::npos) << ro.out;
}

TEST(Train, BadInputIsAUsageError) {
  fs::path dir = scratchDir("train-bad");
  for (const std::string& flags :
       {"--env pendulum --algo dqn", "--env cartpole --algo sac", "--env pendulum --preset nope",
        "--env pendulum --shard 2/2", "--env pendulum --net 64,x", "--env moon"}) {
    RunResult r = run(binary() + " train " + flags + " --out " + dir.string());
    EXPECT_EQ(r.status, 2) << flags << ": " << r.out;
  }
  RunResult e =
      run(binary() + " eval --env pendulum --policy " + (dir / "none").string() + " --seeds 0..3");
  EXPECT_EQ(e.status, 2) << e.out;
  EXPECT_NE(e.out.find("no policy.json"), std::string::npos) << e.out;
}

} // namespace
