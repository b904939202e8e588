// Closed-loop control steps per second on one core (the plant included): Pendulum-v1 with the
// thesis law over raw observations in float, fixed and RTL modes, and the DelFly (task B, PD).
// Run: build/bench/bench_closed_loop
#include "compiler/driver/compile.h"
#include "sim/controllers.h"
#include "sim/episode.h"
#include "sim/native_model.h"
#include "sim/rtl/rtl_batch.h"
#include "sim/rtl/rtl_model.h"

#include <benchmark/benchmark.h>

#include <filesystem>

namespace {

using namespace shiftlaw;

struct Design {
  CompiledDesign compiled;
  std::string dir;
};

const Design& design(const std::string& example) {
  static std::map<std::string, Design> cache;
  auto it = cache.find(example);
  if (it != cache.end()) return it->second;
  Design d{compileLaw(std::string(SHIFTLAW_SOURCE_DIR) + "/examples/" + example, {}), ""};
  d.dir = (std::filesystem::temp_directory_path() / "shiftlaw-bench" / example).string();
  writeDesign(d.compiled, d.dir);
  return cache.emplace(example, std::move(d)).first->second;
}

template <typename Plant, typename MakePolicy>
void episodes(benchmark::State& state, MakePolicy make) {
  auto policy = make();
  uint64_t seed = 0, steps = 0;
  for (auto _ : state)
    steps += static_cast<uint64_t>(sim::runEpisode(Plant{}, *policy, seed++).steps);
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}

void pendulumFloat(benchmark::State& s) {
  const Design& d = design("thesis_raw.law");
  episodes<sim::Pendulum>(s, [&] {
    return std::make_unique<sim::FloatLaw>(sim::FloatLaw::fromLawImpl(d.compiled.law, false));
  });
}
void pendulumFixed(benchmark::State& s) {
  const Design& d = design("thesis_raw.law");
  episodes<sim::Pendulum>(s, [&] { return std::make_unique<sim::FixedLaw>(d.compiled.tape); });
}
void pendulumFixedNative(benchmark::State& s) {
  const Design& d = design("thesis_raw.law");
  auto lib = sim::NativeLibrary::load(d.dir);
  episodes<sim::Pendulum>(s,
                          [&] { return std::make_unique<sim::NativeLaw>(lib, d.compiled.tape); });
}
void pendulumConstant(benchmark::State& s) {
  struct Zero {
    void act(const float*, double* a) { a[0] = 0; }
  };
  episodes<sim::Pendulum>(s, [] { return std::make_unique<Zero>(); });
}
void pendulumRtl(benchmark::State& s) {
  const Design& d = design("thesis_raw.law");
  auto lib = sim::RtlLibrary::load(d.dir);
  episodes<sim::Pendulum>(s, [&] { return std::make_unique<sim::RtlLaw>(lib, d.compiled.tape); });
}
void pendulumRtlBatched(benchmark::State& s) {
  const Design& d = design("thesis_raw.law");
  auto lib = sim::RtlLibrary::load(d.dir);
  runtime::Tape tape = d.compiled.tape;
  sim::RtlLaw rtl(lib, tape);
  size_t batch = static_cast<size_t>(s.range(0));
  uint64_t next = 0, steps = 0;
  for (auto _ : s) {
    std::vector<uint64_t> seeds;
    for (size_t k = 0; k < batch; ++k)
      seeds.push_back(next++);
    for (const auto& r : sim::evaluateRtlBatched(sim::Pendulum{}, rtl, tape, seeds, batch))
      steps += static_cast<uint64_t>(r.steps);
  }
  s.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}
void delflyFixed(benchmark::State& s) {
  const Design& d = design("delfly_pd.law");
  episodes<sim::DelFly>(s, [&] { return std::make_unique<sim::FixedLaw>(d.compiled.tape); });
}

BENCHMARK(pendulumConstant);
BENCHMARK(pendulumFloat);
BENCHMARK(pendulumFixed);
BENCHMARK(pendulumFixedNative);
BENCHMARK(pendulumRtl);
BENCHMARK(pendulumRtlBatched)->Arg(16)->Arg(64)->Arg(256);
BENCHMARK(delflyFixed);

} // namespace

BENCHMARK_MAIN();
