#include "support/hash.h"

#include <fmt/format.h>

namespace shiftlaw {

std::string contentHashHex(std::string_view text) {
  return fmt::format("{:016x}", contentHash(text));
}

} // namespace shiftlaw
