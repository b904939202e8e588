// Teacher training throughput on Pendulum-v1, the reference for every speed figure in the
// README and docs/training.md (issue 13). One run per algorithm x network x batch x threads,
// at Stable-Baselines3's own settings where SB3 has them: SAC and TD3 take 3000 environment
// steps with learning_starts 100, so 2900 gradient steps, as ../shared/tools/peers/sb3_bench.py
// times SB3 (m.learn(3000)); PPO is the zoo's 100k-step Pendulum run.
//
// Counters: steps/s (environment steps over the run's wall time, SB3's figure), grad_steps/s,
// GFLOP per gradient step and GFLOP/s (the networks' matrix products, counted as they run by
// Mlp::productFlops, 2 per multiply-add; elementwise work is not counted), and the GFLOP/s as
// a fraction of this core's measured float32 peak (peak_flops.h). With threads=2 the fraction
// is of one core's peak, so it can pass 1.
//
//   build/bench/bench_train                      # everything, about four minutes
//   build/bench/bench_train --benchmark_filter='sac/256,256'
#include "peak_flops.h"
#include "trainer/rl/config.h"
#include "trainer/rl/mlp.h"
#include "trainer/rl/presets.h"

#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <chrono>

using namespace shiftlaw;

namespace {

constexpr long kSteps = 3000, kLearningStarts = 100;

const bench::Peak& peak() {
  static const bench::Peak p = bench::measurePeak();
  return p;
}

struct Case {
  std::string algo;
  std::vector<int> net;
  int batch = 256;
  int threads = 1;
};

rl::RunConfig configFor(const Case& c) {
  rl::RunConfig r = rl::presetGrid("zoo", sim::EnvId::Pendulum, c.algo)[0];
  r.threadsPerRun = c.threads;
  if (c.algo == "ppo") return r; // the zoo's 100k steps, [64, 64] tanh
  r.steps = kSteps;
  // SB3's defaults (the zoo's TD3 waits 10000 steps before learning; SB3 itself 100).
  r.sac.learningStarts = r.td3.learningStarts = kLearningStarts;
  r.sac.net = r.td3.net = c.net;
  r.sac.batchSize = r.td3.batchSize = c.batch;
  r.td3.bufferSize = r.sac.bufferSize;
  return r;
}

void trainRun(benchmark::State& state, const Case& c) {
  rl::RunConfig run = configFor(c);
  long gradientSteps = c.algo == "ppo" ? 0 : run.steps - kLearningStarts;
  uint64_t flops = 0;
  double seconds = 0;
  long steps = 0;
  for (auto _ : state) {
    uint64_t before = rl::Mlp::productFlops();
    auto start = std::chrono::steady_clock::now();
    rl::TrainResult t = rl::train(sim::EnvId::Pendulum, {}, run);
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    flops = rl::Mlp::productFlops() - before;
    steps = t.steps;
    if (t.diverged) state.SkipWithError(t.divergence.c_str());
  }
  double gflops = static_cast<double>(flops) / seconds / 1e9;
  state.counters["steps/s"] = static_cast<double>(steps) / seconds;
  if (gradientSteps > 0) {
    state.counters["grad_steps/s"] = static_cast<double>(gradientSteps) / seconds;
    state.counters["GFLOP/grad_step"] =
        static_cast<double>(flops) / static_cast<double>(gradientSteps) / 1e9;
  }
  state.counters["GFLOP/s"] = gflops;
  if (peak().gflops > 0) state.counters["of_peak"] = gflops / peak().gflops;
}

void registerAll() {
  const std::vector<std::vector<int>> nets{{64, 64}, {256, 256}, {400, 300}};
  for (const std::string algo : {"sac", "td3"})
    for (const auto& net : nets)
      for (int batch : {100, 256})
        for (int threads : {1, 2}) {
          Case c{algo, net, batch, threads};
          std::string name = fmt::format("train/{}/{}/batch:{}/threads:{}", algo,
                                         fmt::join(net, ","), batch, threads);
          benchmark::RegisterBenchmark(name.c_str(), trainRun, c)
              ->Iterations(1)
              ->UseRealTime()
              ->Unit(benchmark::kSecond);
        }
  benchmark::RegisterBenchmark("train/ppo/64,64/zoo-100k/threads:1", trainRun,
                               Case{"ppo", {64, 64}, 64, 1})
      ->Iterations(1)
      ->UseRealTime()
      ->Unit(benchmark::kSecond);
}

} // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  const bench::Peak& p = peak();
  benchmark::AddCustomContext(
      "peak", p.gflops > 0 ? fmt::format("{:.1f} GFLOP/s float32 on one core ({}, {} lanes, "
                                         "measured)",
                                         p.gflops, p.isa, p.lanes)
                           : std::string("not measured (no FMA in this build)"));
  registerAll();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
