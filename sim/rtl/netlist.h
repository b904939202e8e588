// The design as yosys builds it, in a form Verilator runs (verify --netlist).
//
// synth's own flow (TargetCaps::yosysSynth) maps the core into the target's cells: SB_MAC16,
// SB_LUT4 and SB_RAM40_4K on iCE40, DSP48E1 and LUT6 on xc7. yosys then reads its own
// simulation models of those cells (TargetCaps::cellModels, share/yosys/<family>/cells_sim.v:
// Verilator rejects that file's syntax, yosys does not) and flattens them into the netlist, so
// what is left is plain Verilog of yosys's internal cells: the synthesised netlist, bit for bit,
// as far as the models are true to the silicon. verify then runs it through the same harness,
// vectors and comparisons as the RTL. A cell with no model (yosys 0.23 has none for xc7's
// RAMB18E1 or ECP5's MULT18X18D) is named, and that netlist is not simulated.
#pragma once

#include "compiler/targets/targets.h"

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace shiftlaw::sim {

struct SimulationNetlist {
  std::string target;
  std::string vendorVerilog;              ///< the synthesised netlist, in the target's cells
  std::map<std::string, int> vendorCells; ///< its cells by type
  std::string verilog; ///< flattened through the cell models: what Verilator runs
  /// Cell types left in `verilog` for want of a model (then it cannot be simulated).
  std::map<std::string, int> unmodelled;
  bool simulatable() const { return unmodelled.empty(); }
  /// "7 SB_MAC16, 3 SB_RAM40_4K, 567 SB_LUT4, ..." (most numerous first after the DSPs and RAMs).
  std::string describeCells() const;
};

/// Synthesises `rtl` (the core, module `top`) with `target`'s yosys flow and flattens it
/// through the cell models; cached under `cacheRoot` by the content of everything that goes in.
/// Throws UserError (E-tool) when yosys fails, with its log's path.
SimulationNetlist synthesiseForSimulation(const std::string& rtl, const std::string& top,
                                          const TargetCaps& target,
                                          const std::filesystem::path& cacheRoot);

/// Only the second half: a netlist in `target`'s cells (as synthesised, or edited) flattened
/// through the models, in `work`.
SimulationNetlist modelNetlist(const std::string& vendorVerilog, const std::string& top,
                               const TargetCaps& target, const std::filesystem::path& work);

} // namespace shiftlaw::sim
