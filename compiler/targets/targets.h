// The target table: everything shiftlaw knows about an FPGA family, in one row per target
// (reference/fpga.md: what yosys 0.23 and nextpnr really do). compile reads the DSP ports and
// the pre-adder, synth the yosys command, the DSP count and the place-and-route device, and
// the CLI offers the names as --target's choices; nothing else lists targets.
#pragma once

#include <string>
#include <vector>

namespace shiftlaw {

/// The block RAM a target's RAMs and ROMs map to, as far as shiftlaw relies on it.
enum class BlockRamKind {
  None,     ///< no block RAM counted: tables and delay lines stay in logic for all we claim
  Ice40Ebr, ///< iCE40 4 Kbit EBRs: yosys maps the ring-buffer delay lines and the tables
  Inferred, ///< the vendor flow infers RAMs of its own (xc7 RAMB, ECP5 DP16KD), not counted
};

struct TargetCaps {
  std::string name = {};
  std::string family =
      {};             ///< generic, ice40, xilinx, ecp5: for display; behaviour reads the fields
  int dspBlocks = -1; ///< DSP multipliers on the part (-1: unlimited / not applicable)
  int mulWidthA = 64; ///< widest signed operand one DSP multiplies (64: no limit)
  int mulWidthB = 64;
  bool preAdder = false;       ///< (A + B) * C packed by yosys into the DSP (synth counts them)
  bool postAdder = false;      ///< (.) + D packed
  std::string yosysSynth = {}; ///< the yosys synthesis command
  /// nextpnr place and route: the program, its device and package ("" when synth does not
  /// place this target), and the icetime device for the cross-check.
  std::string nextpnr = {}, nextpnrDevice = {}, package = {};
  /// yosys commands that read its own simulation models of the target's cells, so that a
  /// synthesised netlist flattens into Verilator's Verilog (verify --netlist); "" when the
  /// netlist holds yosys's internal gates only. Cells the models leave as an empty shell are
  /// listed in cellsWithoutModel.
  std::string cellModels = {};
  std::vector<std::string> cellsWithoutModel = {};
  int logicCells = -1; ///< LCs / LUTs on the part (-1: not one part)
  int blockRams = -1;  ///< 4 Kbit EBRs on the part, for the function tables (-1: not one part)
  std::string summary = {};
  BlockRamKind blockRam = BlockRamKind::None;
  /// The rtl_templates/ pin file of the serial wrapper synth places the design in ("" when
  /// synth does not place it, so it needs no wrapper).
  std::string serialPins = {};
  /// The clock a design is quoted at when nothing else gives one: the serial wrapper's clk,
  /// the place-and-route target, and the latency cosim and the report print (the UP5K
  /// boards' 12 MHz oscillator).
  double clockMhz = 12;

  bool places() const { return !nextpnrDevice.empty(); }
  /// Long delay lines go to block RAM (the Verilog's ring buffer is known to map there).
  bool delayLinesInBlockRam() const { return blockRam == BlockRamKind::Ice40Ebr && blockRams > 0; }
  /// The report counts the function tables' block RAMs (EBRs) per table.
  bool countsBlockRams() const { return blockRam == BlockRamKind::Ice40Ebr; }
};

/// The table, in the order the docs and --target's choices list it.
const std::vector<TargetCaps>& allTargets();
/// The row called `name`; throws UserError (E-usage) naming the table's targets otherwise.
const TargetCaps& targetCaps(const std::string& name);
/// Every target's name, in table order (--target's choices).
std::vector<std::string> targetNames();

} // namespace shiftlaw
