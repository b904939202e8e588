// Compile-time benchmarks (issue: compiler core): the thesis's 13-term law, and generated
// laws with 6 inputs and 2 outputs. Run: build/bench/bench_compile
#include "compiler/driver/compile.h"

#include "../tests/support/random_law.h"

#include <benchmark/benchmark.h>

#include <fstream>
#include <sstream>

namespace {

std::string thesisLaw() {
  std::ifstream in(std::string(SHIFTLAW_SOURCE_DIR) + "/examples/thesis_xyz.law");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void compileThesis(benchmark::State& state) {
  std::string text = thesisLaw();
  shiftlaw::CompileOptions o;
  o.maxError = 0.02;
  for (auto _ : state)
    benchmark::DoNotOptimize(shiftlaw::compileLawText("thesis_xyz.law", text, o));
}
BENCHMARK(compileThesis)->Unit(benchmark::kMillisecond);

/// `state.range(0)` terms per output, 6 inputs, 2 outputs, degree 4, SBQ coefficients.
void compileGenerated(benchmark::State& state) {
  std::string text = shiftlaw::testing::randomLaw(
      42, {6, 2, static_cast<int>(state.range(0)), 4, state.range(1) != 0});
  shiftlaw::CompileOptions o;
  o.maxError = 0.01;
  size_t terms = 0;
  for (auto _ : state) {
    shiftlaw::CompiledDesign d = shiftlaw::compileLawText("generated.law", text, o);
    terms = d.module.size();
    benchmark::DoNotOptimize(d);
  }
  state.counters["ir_ops"] = static_cast<double>(terms);
}
/// The same with the UP5K's 16-bit DSP ports and a 2-DSP shared schedule (tiling + scheduling).
void compileGeneratedShared(benchmark::State& state) {
  std::string text =
      shiftlaw::testing::randomLaw(42, {6, 2, static_cast<int>(state.range(0)), 4, true});
  shiftlaw::CompileOptions o;
  o.maxError = 0.01;
  o.dsp = 2;
  for (auto _ : state)
    benchmark::DoNotOptimize(shiftlaw::compileLawText("generated.law", text, o));
}
BENCHMARK(compileGeneratedShared)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond);

/// A short law that expands to many terms: 2^-40 (a + b + c + d + e + f + 1)^k, with
/// C(k + 6, 6) terms (k = 8: 3003, k = 10: 8008, k = 12: 18,564), issue "Hardening" item 4.
void compileExpansion(benchmark::State& state) {
  std::string text = "input a in [-1, 1]\ninput b in [-1, 1]\ninput c in [-1, 1]\n"
                     "input d in [-1, 1]\ninput e in [-1, 1]\ninput f in [-1, 1]\n"
                     "output u in [-2, 2]\nu = 2^-40 * (a + b + c + d + e + f + 1)^" +
                     std::to_string(state.range(0)) + "\n";
  for (auto _ : state)
    benchmark::DoNotOptimize(shiftlaw::compileLawText("expansion.law", text, {}));
}
BENCHMARK(compileExpansion)->Arg(8)->Arg(10)->Arg(12)->Unit(benchmark::kMillisecond);

// 100 terms per output = 200 terms in all; then 200 per output; sbq (1) or 5-decimal (0) values.
BENCHMARK(compileGenerated)
    ->Args({100, 1})
    ->Args({100, 0})
    ->Args({200, 1})
    ->Unit(benchmark::kMillisecond);

} // namespace

BENCHMARK_MAIN();
