// Small text helpers for messages people read.
#pragma once

#include <string>
#include <string_view>

namespace shiftlaw {

/// "1 cycle", "2 cycles", "0 episodes": a count with its noun in the right number.
inline std::string plural(long long n, std::string_view noun) {
  std::string s = std::to_string(n) + " " + std::string(noun);
  if (n != 1) s += noun.size() > 0 && (noun.back() == 's' || noun.back() == 'x') ? "es" : "s";
  return s;
}

} // namespace shiftlaw
