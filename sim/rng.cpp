#include "sim/rng.h"

namespace shiftlaw::sim {

namespace {
constexpr uint32_t kInitA = 0x43b0d7e5, kMultA = 0x931e8875, kInitB = 0x8b51f9dd,
                   kMultB = 0x58f38ded, kMixMultL = 0xca01f9dd, kMixMultR = 0x4973f715;
constexpr int kXShift = 16;

uint32_t mix(uint32_t x, uint32_t y) {
  uint32_t r = kMixMultL * x - kMixMultR * y;
  return r ^ (r >> kXShift);
}
} // namespace

SeedSequence::SeedSequence(uint64_t seed) {
  // Entropy: the seed as little-endian 32-bit words (seed 0 gives one word, 0).
  uint32_t words[2] = {static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32)};
  int numWords = (seed >> 32) ? 2 : 1;
  uint32_t hashConst = kInitA;
  auto hashmix = [&hashConst](uint32_t v) {
    v ^= hashConst;
    hashConst *= kMultA;
    v *= hashConst;
    return v ^ (v >> kXShift);
  };
  for (int i = 0; i < 4; ++i)
    pool_[i] = hashmix(i < numWords ? words[i] : 0);
  for (int src = 0; src < 4; ++src)
    for (int dst = 0; dst < 4; ++dst)
      if (src != dst) pool_[dst] = mix(pool_[dst], hashmix(pool_[src]));
}

std::array<uint64_t, 4> SeedSequence::generateState64() const {
  uint32_t hashConst = kInitB;
  uint32_t w[8];
  for (int i = 0; i < 8; ++i) {
    uint32_t v = pool_[i % 4];
    v ^= hashConst;
    hashConst *= kMultB;
    v *= hashConst;
    w[i] = v ^ (v >> kXShift);
  }
  std::array<uint64_t, 4> out;
  for (int k = 0; k < 4; ++k)
    out[k] = uint64_t(w[2 * k]) | (uint64_t(w[2 * k + 1]) << 32);
  return out;
}

namespace {
constexpr unsigned __int128 kMultiplier =
    (static_cast<unsigned __int128>(0x2360ED051FC65DA4ULL) << 64) | 0x4385DF649FCCF645ULL;
}

Pcg64::Pcg64(const SeedSequence& seq) {
  std::array<uint64_t, 4> s = seq.generateState64();
  unsigned __int128 initState = (static_cast<unsigned __int128>(s[0]) << 64) | s[1];
  unsigned __int128 initSeq = (static_cast<unsigned __int128>(s[2]) << 64) | s[3];
  inc_ = (initSeq << 1) | 1;
  state_ = 0;
  step();
  state_ += initState;
  step();
}

void Pcg64::step() {
  state_ = state_ * kMultiplier + inc_;
}

uint64_t Pcg64::next64() {
  step();
  uint64_t hi = static_cast<uint64_t>(state_ >> 64), lo = static_cast<uint64_t>(state_);
  unsigned rot = static_cast<unsigned>(state_ >> 122);
  uint64_t x = hi ^ lo;
  return (x >> rot) | (x << ((64 - rot) & 63));
}

} // namespace shiftlaw::sim
