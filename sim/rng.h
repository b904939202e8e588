// numpy-compatible random numbers: SeedSequence -> PCG64 -> uniform doubles, bit for bit as
// `numpy.random.Generator(PCG64(SeedSequence(seed)))`, which is what Gymnasium's
// reset(seed=k) uses. Constants and algorithm: reference/environments.md.
#pragma once

#include <array>
#include <cstdint>

namespace shiftlaw::sim {

/// numpy's SeedSequence (pool size 4) for a non-negative integer seed.
class SeedSequence {
public:
  explicit SeedSequence(uint64_t seed);
  const std::array<uint32_t, 4>& pool() const { return pool_; }
  /// generate_state(4, uint64): the words PCG64 is seeded with.
  std::array<uint64_t, 4> generateState64() const;

private:
  std::array<uint32_t, 4> pool_{};
};

/// numpy's PCG64 (XSL-RR 128/64).
class Pcg64 {
public:
  explicit Pcg64(const SeedSequence& seq);
  explicit Pcg64(uint64_t seed) : Pcg64(SeedSequence(seed)) {}
  uint64_t next64();
  /// Generator.random(): (next64 >> 11) * 2^-53.
  double nextDouble() { return static_cast<double>(next64() >> 11) * 0x1.0p-53; }
  /// Generator.uniform(lo, hi): lo + (hi - lo) * random().
  double uniform(double lo, double hi) { return lo + (hi - lo) * nextDouble(); }

private:
  void step();
  unsigned __int128 state_ = 0, inc_ = 0;
};

} // namespace shiftlaw::sim
