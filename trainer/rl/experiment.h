// shiftlaw train as a library: a preset's grid x seeds (optionally one shard of it), run in
// parallel, each policy evaluated on fixed selection seeds; the thesis's Algorithm 1 picks the
// best run per algorithm and then the teacher, on >= 100 episodes instead of 10.
//
// DIR/runs/<name>/{policy.json, curve.csv, run.json}   one directory per finished run
// DIR/results.json    every run, the best per algorithm (with its evaluation on the report
//                     seeds), the teacher
// DIR/best/           the teacher's policy.json (eval --policy, rollout --policy)
// DIR/curves.csv, DIR/curves.png   learning curves of all runs
// A run whose run.json exists is not trained again: rerunning the same command resumes an
// interrupted grid, and `merge` combines shard directories.
#pragma once

#include "support/progress.h"
#include "trainer/rl/config.h"

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace shiftlaw::rl {

struct ExperimentOptions {
  sim::EnvId env = sim::kDefaultEnv;
  EnvOptions envOptions;
  std::vector<std::string> algos; ///< ppo, sac, td3
  std::string preset = "zoo";
  std::vector<uint64_t> seeds{0};
  std::optional<long> steps;
  std::optional<std::vector<int>> net;
  std::optional<bool> normalizeObservations;
  std::vector<uint64_t> selectSeeds; ///< ranking episodes (default 1000..1199)
  std::vector<uint64_t> reportSeeds; ///< the winners' evaluation (default 0..999)
  int shardIndex = 0, shardCount = 1;
  unsigned threads = 1; ///< runs trained at once
  /// Threads inside each SAC or TD3 run, 1 or 2 (RunConfig::threadsPerRun); 0: 2 when
  /// `threads` leaves a second one per run (a single run on two cores), else 1. Either way
  /// the results are the same bits.
  unsigned threadsPerRun = 0;
  std::string out;
  bool plot = true;
  std::ostream* log = nullptr; ///< progress and summary lines
  /// Environment steps over all runs of the grid, with the latest recent return.
  ProgressCallback onProgress;
};

struct RunRecord {
  std::string name, algo, label;
  uint64_t seed = 0;
  long steps = 0;
  double seconds = 0;
  bool diverged = false;
  std::string divergence;
  double selectMean = 0, selectStd = 0;
};

struct ExperimentResult {
  std::vector<RunRecord> runs;
  std::string teacher; ///< run name, empty when no run finished
  std::string resultsJson;
};

/// The threads each run gets when `runsToTrain` runs are left to train.
int threadsPerRun(const ExperimentOptions& options, size_t runsToTrain);

/// Trains (or resumes) this shard of the grid; selects only when it is the whole grid.
ExperimentResult runExperiment(const ExperimentOptions& options);

/// Combines the runs of shard directories into `options.out` and selects.
ExperimentResult mergeExperiments(const std::vector<std::string>& dirs,
                                  const ExperimentOptions& options);

/// "i/N" -> (i, N); throws UserError otherwise.
std::pair<int, int> parseShard(const std::string& text);

} // namespace shiftlaw::rl
