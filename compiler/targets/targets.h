// The target table: everything shiftlaw knows about an FPGA family, in one row per target
// (reference/fpga.md: what yosys 0.23 and nextpnr really do). compile reads the DSP ports and
// the pre-adder, synth the yosys command, the DSP count and the place-and-route device, and
// the CLI offers the names as --target's choices; nothing else lists targets.
#pragma once

#include <string>
#include <vector>

namespace shiftlaw {

struct TargetCaps {
  std::string name;
  std::string family; ///< generic, ice40, xilinx, ecp5: the ice40 ones sit in a serial wrapper
  int dspBlocks;      ///< DSP multipliers on the part (-1: unlimited / not applicable)
  int mulWidthA;      ///< widest signed operand one DSP multiplies (64: no limit)
  int mulWidthB;
  bool preAdder;          ///< (A + B) * C packed by yosys into the DSP (synth counts them)
  bool postAdder;         ///< (.) + D packed
  std::string yosysSynth; ///< the yosys synthesis command
  /// nextpnr place and route: the program, its device and package ("" when synth does not
  /// place this target), and the icetime device for the cross-check.
  std::string nextpnr, nextpnrDevice, package;
  int logicCells; ///< LCs / LUTs on the part (-1: not one part)
  int blockRams;  ///< 4 Kbit EBRs on the part, for the function tables (-1: not one part)
  std::string summary;

  bool places() const { return !nextpnrDevice.empty(); }
};

/// The table, in the order the docs and --target's choices list it.
const std::vector<TargetCaps>& allTargets();
/// The row called `name`; throws UserError (E-usage) naming the table's targets otherwise.
const TargetCaps& targetCaps(const std::string& name);
/// Every target's name, in table order (--target's choices).
std::vector<std::string> targetNames();

} // namespace shiftlaw
