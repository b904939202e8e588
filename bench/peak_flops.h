// This core's float32 peak, measured rather than looked up: a loop of independent fused
// multiply-adds on the widest vectors the build targets (12 accumulators, more than the FMA
// latency x pipes in flight, so nothing waits), timed over a fixed count. On a Zen 5 core
// (2 FMA pipes x 16 lanes x 2 flops per cycle) it comes out at 64 flops per cycle times the
// clock it boosts to. The throughput benchmarks quote their GFLOP/s as a fraction of it.
#pragma once

#include <chrono>

#if defined(__AVX512F__) || defined(__FMA__)
#include <immintrin.h>
#endif

namespace shiftlaw::bench {

struct Peak {
  double gflops = 0; ///< 0 when the build has no FMA to measure
  const char* isa = "none";
  int lanes = 0; ///< floats per vector
};

inline Peak measurePeak() {
  constexpr long kIterations = 50'000'000;
  constexpr int kChains = 12;
  Peak p;
  auto start = std::chrono::steady_clock::now();
  float sink = 0;
#if defined(__AVX512F__)
  __m512 acc[kChains];
  const __m512 b = _mm512_set1_ps(0.999f), c = _mm512_set1_ps(1e-3f);
  for (int i = 0; i < kChains; ++i)
    acc[i] = _mm512_set1_ps(static_cast<float>(i));
  for (long k = 0; k < kIterations; ++k)
    for (int i = 0; i < kChains; ++i)
      acc[i] = _mm512_fmadd_ps(acc[i], b, c);
  for (int i = 0; i < kChains; ++i)
    sink += _mm512_reduce_add_ps(acc[i]);
  p.isa = "AVX-512 FMA", p.lanes = 16;
#elif defined(__FMA__)
  __m256 acc[kChains];
  const __m256 b = _mm256_set1_ps(0.999f), c = _mm256_set1_ps(1e-3f);
  for (int i = 0; i < kChains; ++i)
    acc[i] = _mm256_set1_ps(static_cast<float>(i));
  for (long k = 0; k < kIterations; ++k)
    for (int i = 0; i < kChains; ++i)
      acc[i] = _mm256_fmadd_ps(acc[i], b, c);
  for (int i = 0; i < kChains; ++i) {
    alignas(32) float lane[8];
    _mm256_store_ps(lane, acc[i]);
    for (float v : lane)
      sink += v;
  }
  p.isa = "AVX2 FMA", p.lanes = 8;
#else
  return p;
#endif
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  volatile float keep = sink; // the loop's result is used, so it is not removed
  (void)keep;
  p.gflops = 2.0 * p.lanes * kChains * static_cast<double>(kIterations) / seconds / 1e9;
  return p;
}

} // namespace shiftlaw::bench
