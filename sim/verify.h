// verify: proves a compiled design directory against itself and against the exact law.
//
// Verilates <top>.v with the streaming harness of rtl_templates/harness/ (the core cosim
// shares, verify_main.cpp, and a ports.h filled from the tape; cached by content hash under
// DIR/.verify/), compiles <top>.c separately as C99, and drives the corners of the input box
// plus N seeded random vectors through RTL and C (with in_valid bubbles). Checks, per vector:
// RTL == tape interpreter == C bit for bit; the RTL output appears exactly latency_cycles edges
// after the vector was accepted; and |fixed - clip(L_impl(xq))| <= error_bound.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

namespace shiftlaw::sim {

struct VerifyOptions {
  uint64_t vectors = 100000;
  uint64_t seed = 1;
  std::ostream* log = nullptr; ///< progress and tool output summaries
};

struct VerifyResult {
  bool passed = false;
  uint64_t vectorsChecked = 0, corners = 0;
  double errorBound = 0;
  double maxObservedError = 0;
  std::string failure; ///< the first failing vector, fully described
};

/// Throws UserError for a directory that is not a compiled design (exit 2); a failed check
/// is a result with passed == false (exit 1).
VerifyResult verifyDesign(const std::string& dir, const VerifyOptions& options);

} // namespace shiftlaw::sim
