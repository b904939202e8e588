#include "compiler/targets/targets.h"

#include "support/diagnostics.h"

#include <fmt/format.h>

namespace shiftlaw {

const std::vector<TargetCaps>& allTargets() {
  static const std::vector<TargetCaps> targets = {
      {"generic", "generic", -1, 64, 64, false, false, "synth", "", "", "", -1, -1,
       "behavioural Verilog, no DSP limits"},
      {"ice40up5k", "ice40", 8, 16, 16, false, true, "synth_ice40 -dsp", "nextpnr-ice40", "up5k",
       "sg48", 5280, 30,
       "Lattice iCE40 UltraPlus UP5K: 8 SB_MAC16 (16x16 signed, post-adder, no pre-adder), 5280 "
       "LCs, 30 EBRs"},
      {"ice40hx8k", "ice40", 0, 64, 64, false, false, "synth_ice40", "", "", "", 7680, 32,
       "Lattice iCE40 HX8K: no DSPs, multipliers in fabric, 7680 LCs, 32 EBRs"},
      {"xc7", "xilinx", -1, 25, 18, true, true, "synth_xilinx -family xc7", "", "", "", -1, -1,
       "Xilinx 7-series DSP48E1: 25x18 signed with pre-adder and post-adder"},
      {"ecp5", "ecp5", -1, 18, 18, false, false, "synth_ecp5", "", "", "", -1, -1,
       "Lattice ECP5 MULT18X18D: 18x18 signed, multiply only in yosys 0.23"},
  };
  return targets;
}

std::vector<std::string> targetNames() {
  std::vector<std::string> names;
  for (const auto& t : allTargets())
    names.push_back(t.name);
  return names;
}

const TargetCaps& targetCaps(const std::string& name) {
  for (const auto& t : allTargets())
    if (t.name == name) return t;
  std::vector<std::string> names = targetNames();
  std::string last = names.back();
  names.pop_back();
  userError(
      nullptr, {}, "E-usage",
      fmt::format("unknown --target '{}' (expected {} or {})", name, fmt::join(names, ", "), last));
}

} // namespace shiftlaw
