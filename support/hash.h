// One stable content hash for every cache key in the project (build caches, stage manifests).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace shiftlaw {

/// FNV-1a's loop over 64 bits: stable across runs, machines and compilers (a cache key, not a
/// digest against adversaries). The offset basis is the one the project's caches were keyed
/// with from the start (FNV's published basis has one more digit, ...6037): changing it would
/// orphan every stage manifest and build cache on disk for no gain.
constexpr uint64_t contentHash(std::string_view text) {
  uint64_t h = 1469598103934665603ULL;
  for (char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ULL;
  }
  return h;
}

/// contentHash as 16 lower-case hex digits, the form cache directories and manifests use.
std::string contentHashHex(std::string_view text);

} // namespace shiftlaw
