// Per-target capability tables (reference/fpga.md: what yosys 0.23 and nextpnr really do).
#pragma once

#include <string>
#include <vector>

namespace shiftlaw {

struct TargetCaps {
  std::string name;
  int dspBlocks; ///< DSP multipliers on the part (-1: unlimited / not applicable)
  int mulWidthA; ///< widest signed operand one DSP multiplies (64: no limit)
  int mulWidthB;
  bool preAdder;          ///< (A + B) * C packed by yosys into the DSP
  bool postAdder;         ///< (.) + D packed
  std::string yosysSynth; ///< the yosys synthesis command, "" for generic
  std::string summary;
};

/// generic, ice40up5k, ice40hx8k, xc7, ecp5; throws UserError for others.
const TargetCaps& targetCaps(const std::string& name);
const std::vector<TargetCaps>& allTargets();

} // namespace shiftlaw
