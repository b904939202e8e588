// Which names may appear in generated code. One table for every layer that names things: sema
// (port names), the driver (the module name) and the backend (internal signals), so a name
// accepted in one place cannot break another (`module module (`).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace shiftlaw {

/// A keyword of Verilog-2005, SystemVerilog-2017 (Verilator's default language), C99 or C++,
/// or a name the C model's own code uses (int64_t, the SL_ macros).
bool isTargetKeyword(std::string_view name);

/// A fixed name of the generated module: its control ports (clk, rst, in_valid, ...) and the
/// signals every design may declare (valid_sr, state, out_valid_r, dspK_a/b/p, _unused_ok).
bool isBackendName(std::string_view name);

/// Every keyword isTargetKeyword knows, sorted (for tests and docs).
std::vector<std::string> targetKeywords();

/// Either of the above: a law's port cannot be called this.
inline bool isReservedIdentifier(std::string_view name) {
  return isTargetKeyword(name) || isBackendName(name);
}

} // namespace shiftlaw
