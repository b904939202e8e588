// verify: proves a compiled design directory against itself and against the exact law.
//
// Verilates <top>.v with the streaming harness of rtl_templates/harness/ (the core cosim
// shares, verify_main.cpp, and a ports.h filled from the tape; cached by content hash under
// DIR/.verify/), compiles <top>.c separately as C99, and drives the corners of the input box
// plus N seeded random vectors through RTL and C (with in_valid bubbles). Checks, per vector:
// RTL == tape interpreter == C bit for bit; the RTL output appears exactly latency_cycles edges
// after the vector was accepted; and |fixed - clip(L_impl(xq))| <= error_bound. Then a targeted
// search (sim/verify/worst_input.h) hunts the input with the largest error from the worst random
// ones; its witness goes through RTL and C as well, and must be within the bound too. With
// --netlist, the same vectors and the witness go through the netlist yosys synthesises for the
// target, flattened through its own cell models (sim/rtl/netlist.h), with the same checks.
// Where the design has a Gappa script (<top>.g) and gappa is installed, Gappa proves the bound
// independently of the compiler's analysis (sim/verify/certificate.h).
#pragma once

#include "sim/verify/certificate.h"

#include <algorithm>
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace shiftlaw::sim {

struct VerifyOptions {
  uint64_t vectors = 100000;
  uint64_t seed = 1;
  /// Error evaluations for the targeted search of the worst input (sim/verify/worst_input.h), which
  /// starts from the worst random vectors; 0: random vectors only.
  uint64_t search = 2000000;
  /// Also the synthesised netlist (sim/rtl/netlist.h) on the same vectors, for
  /// `netlistTarget` (empty: the target the design was compiled for).
  bool netlist = false;
  std::string netlistTarget;
  /// A netlist in the target's cells to check in place of yosys's synthesis of the core (one a
  /// board designer's own flow made, or edited): its path; empty: synthesise.
  std::string netlistFile;
  /// Also Gappa on the design's <top>.g (sim/verify/certificate.h), where both exist.
  bool certificate = true;
  /// And the same claim with every bound halved, which must not be proved (a second gappa run).
  bool certificateHalved = false;
  std::ostream* log = nullptr; ///< progress and tool output summaries
};

/// verify --netlist: what ran, and what it found.
struct NetlistCheck {
  std::string target;
  std::string source; ///< the yosys command that synthesised it, or the netlist file checked
  std::string cells;  ///< the netlist's cells (SimulationNetlist::describeCells)
  std::vector<std::string> unmodelled; ///< cell types yosys has no simulation model of
  bool simulated = false;              ///< false: a cell has no model (unmodelled)
  bool passed = false;
  uint64_t vectors = 0;
  double seconds = 0; ///< synthesis, flattening, the harness's build and the run
  std::string failure;
};

struct VerifyResult {
  bool passed = false;
  uint64_t vectorsChecked = 0, corners = 0;
  double errorBound = 0;
  double maxObservedError = 0; ///< over the corners and random vectors
  /// The targeted search: its worst error (>= maxObservedError), the witness input that has it
  /// (checked through RTL and C too) and at which output, described.
  double searchedError = 0;
  std::string witness;
  uint64_t searchEvaluations = 0;
  /// error_bound over the worst error found: how much the proof may overstate.
  double boundOverWorst() const {
    double worst = std::max(maxObservedError, searchedError);
    return worst > 0 ? errorBound / worst : 0;
  }
  std::string failure;                   ///< the first failing vector, fully described
  std::optional<NetlistCheck> netlist;   ///< with VerifyOptions::netlist
  std::optional<GappaCheck> certificate; ///< with VerifyOptions::certificate
};

/// Throws UserError for a directory that is not a compiled design (exit 2); a failed check
/// is a result with passed == false (exit 1).
VerifyResult verifyDesign(const std::string& dir, const VerifyOptions& options);

} // namespace shiftlaw::sim
