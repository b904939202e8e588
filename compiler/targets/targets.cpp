#include "compiler/targets/targets.h"

#include "support/diagnostics.h"

#include <fmt/format.h>

namespace shiftlaw {

const std::vector<TargetCaps>& allTargets() {
  static const std::vector<TargetCaps> targets = {
      {.name = "generic",
       .family = "generic",
       .dspBlocks = -1,
       .mulWidthA = 64,
       .mulWidthB = 64,
       .preAdder = false,
       .postAdder = false,
       .yosysSynth = "synth",
       .logicCells = -1,
       .blockRams = -1,
       .summary = "behavioural Verilog, no DSP limits"},
      {.name = "ice40up5k",
       .family = "ice40",
       .dspBlocks = 8,
       .mulWidthA = 16,
       .mulWidthB = 16,
       .preAdder = false,
       .postAdder = true,
       .yosysSynth = "synth_ice40 -dsp",
       .nextpnr = "nextpnr-ice40",
       .nextpnrDevice = "up5k",
       .package = "sg48",
       // EQUIV leaves SB_SPRAM256KA a shell: its model's 16384-entry initial loop alone takes
       // yosys half a minute, and shiftlaw never instantiates it.
       .cellModels = "read_verilog -D EQUIV +/ice40/cells_sim.v",
       .cellsWithoutModel = {"SB_SPRAM256KA"},
       .logicCells = 5280,
       .blockRams = 30,
       .summary = "Lattice iCE40 UltraPlus UP5K: 8 SB_MAC16 (16x16 signed, post-adder, no "
                  "pre-adder), 5280 LCs, 30 EBRs",
       .blockRam = BlockRamKind::Ice40Ebr,
       .serialPins = "up5k_sg48.pcf"},
      {.name = "ice40hx8k",
       .family = "ice40",
       .dspBlocks = 0,
       .mulWidthA = 64,
       .mulWidthB = 64,
       .preAdder = false,
       .postAdder = false,
       .yosysSynth = "synth_ice40",
       // EQUIV leaves SB_SPRAM256KA a shell: its model's 16384-entry initial loop alone takes
       // yosys half a minute, and shiftlaw never instantiates it.
       .cellModels = "read_verilog -D EQUIV +/ice40/cells_sim.v",
       .cellsWithoutModel = {"SB_SPRAM256KA"},
       .logicCells = 7680,
       .blockRams = 32,
       .summary = "Lattice iCE40 HX8K: no DSPs, multipliers in fabric, 7680 LCs, 32 EBRs",
       .blockRam = BlockRamKind::Ice40Ebr},
      {.name = "xc7",
       .family = "xilinx",
       .dspBlocks = -1,
       .mulWidthA = 25,
       .mulWidthB = 18,
       .preAdder = true,
       .postAdder = true,
       .yosysSynth = "synth_xilinx -family xc7",
       // cells_xtra.v declares the cells cells_sim.v has no model of (they stay black boxes).
       .cellModels = "read_verilog -lib +/xilinx/cells_xtra.v; read_verilog -overwrite "
                     "+/xilinx/cells_sim.v",
       .logicCells = -1,
       .blockRams = -1,
       .summary = "Xilinx 7-series DSP48E1: 25x18 signed with pre-adder and post-adder",
       .blockRam = BlockRamKind::Inferred},
      {.name = "ecp5",
       .family = "ecp5",
       .dspBlocks = -1,
       .mulWidthA = 18,
       .mulWidthB = 18,
       .preAdder = false,
       .postAdder = false,
       .yosysSynth = "synth_ecp5",
       .cellModels = "read_verilog -lib +/ecp5/cells_bb.v; read_verilog -overwrite "
                     "+/ecp5/cells_sim.v",
       .logicCells = -1,
       .blockRams = -1,
       .summary = "Lattice ECP5 MULT18X18D: 18x18 signed, multiply only in yosys 0.23",
       .blockRam = BlockRamKind::Inferred},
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
