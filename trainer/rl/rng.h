// The trainer's random numbers: a seeded 64-bit Mersenne Twister with its own uniform and
// Gaussian transforms (Box-Muller), so a seed replays bit for bit whatever the standard
// library's distributions do.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace shiftlaw::rl {

class Rng {
public:
  explicit Rng(uint64_t seed = 0) : engine_(seed) {}

  /// Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal (Box-Muller, the spare value kept for the next call).
  double normal() {
    if (haveSpare_) {
      haveSpare_ = false;
      return spare_;
    }
    double u1 = 1.0 - uniform(), u2 = uniform();
    double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2 * M_PI * u2);
    haveSpare_ = true;
    return r * std::cos(2 * M_PI * u2);
  }
  /// Uniform integer in [0, n).
  uint64_t below(uint64_t n) { return engine_() % n; }

private:
  std::mt19937_64 engine_;
  double spare_ = 0;
  bool haveSpare_ = false;
};

} // namespace shiftlaw::rl
