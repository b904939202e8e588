// The pass registry: the one list of the compiler's passes, in the order they run.
//
// Each row names a pass, says whether it keeps the numbers bit-exact or rounds, whether the
// precision search runs it (the search evaluates candidate precisions on the prefix of rows
// in Phase::Lower), when it applies, and its options with their defaults. The compile driver
// runs the table; --print-after names, tests/test_ir.cpp's RUN lines and docs/passes.md come
// from or are checked against it. Adding a pass: its file in compiler/passes/ (declared in
// passes.h) and one row in registry.cpp.
#pragma once

#include "compiler/passes/passes.h"

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace shiftlaw::passes {

/// Every pass's options, one member per pass that has any, each with its default.
struct PassOptions {
  /// build-dataflow: the implemented law (the pipeline's input) and how to build it.
  const Law* law = nullptr;
  BuildOptions build;
  struct {
    bool preAddIntoMul = false; ///< end mixed-sign trees feeding a mul in an add (DSP48E1)
  } balanceSums;
  struct {
    int widthA = 64, widthB = 64; ///< the DSP's signed port widths; 64: nothing to narrow
  } narrowMulOperands;
  struct {
    /// Each output's error target; empty: off (the precision search's candidates keep G).
    std::vector<double> targets;
    bool enabled = true; ///< --precision global turns it off
  } allocatePrecision;
  struct {
    int blockRams = 0; ///< 4-Kbit block RAMs left for delay lines; 0: none (flip-flops only)
  } delayLines;
  struct {
    int budget = 0; ///< share the muls among this many DSPs; 0: fully pipelined instead
  } scheduleDsp;
  struct {
    int portA = 0, portB = 0; ///< split products wider than these DSP ports; 0: never split
  } splitWideProducts;
  /// The rows after the schedule that decide how the Verilog builds the final module
  /// (saturate-on-load, early-compares, fuse-csigns, order-mul-operands). Off by default like
  /// every target-facing option here (64-bit ports, no block RAM, no split): a caller running
  /// the table on a module of its own gets one plain circuit per op. The driver turns them on
  /// for every target (no target needs the plain circuits; none is gated by a capability).
  struct {
    bool enabled = false;
  } shapeHardware;
  struct {
    int splitAbove = 12; ///< bits: an early compare of a wider operand is split in halves
  } earlyCompares;
};

/// What passes report back besides the module.
struct PassStats {
  int narrowedOperands = 0;  ///< narrow-mul-operands
  AllocationInfo allocation; ///< allocate-precision
  int latency = 0;           ///< pipeline, schedule-dsp: cycles from in_valid to out_valid
  long delayBits = 0, asapDelayBits = 0; ///< pipeline: delay-register bits, and ASAP's
  int delayLineBlocks = 0;               ///< delay-lines: block RAMs taken
};

enum class Phase {
  Lower, ///< builds and lowers the datapath: the precision search runs these rows
  Finish ///< widths, timing and DSP binding: only the final compile runs these
};

/// One integer option of a pass, settable by name (RUN lines: pass{key=value,...}).
struct PassParam {
  const char* key;
  const char* help;
  long (*get)(const PassOptions&);
  void (*set)(PassOptions&, long);
};

struct PassInfo {
  std::string name; ///< as in --print-after and docs/passes.md
  std::string file; ///< its source file in compiler/passes/
  bool exact;       ///< keeps every value bit-exact (else it rounds: error analysis covers it)
  Phase phase;
  std::string summary; ///< what it guarantees, one sentence (docs/passes.md)
  bool (*applies)(const PassOptions&);
  ir::Module (*run)(const ir::Module& in, const PassOptions& options, PassStats& stats);
  std::vector<PassParam> params;
};

/// The passes in the order they run.
const std::vector<PassInfo>& passRegistry();
/// The row named `name`, or null.
const PassInfo* findPass(const std::vector<PassInfo>& table, const std::string& name);

/// Sets option `key` of pass `pass` from text ("width-a=18"); throws UserError (E-usage) for an
/// unknown key or a value that is not an integer.
void setPassOption(const PassInfo& pass, PassOptions& options, const std::string& assignment);

/// How a run of the table is watched: IR printing, timing, a record per pass.
struct PassRecord {
  std::string name;
  size_t opsAfter;
  double millis;
};
struct PassWatch {
  bool verify = true;                  ///< the IR verifier after each pass
  std::vector<std::string> printAfter; ///< pass names, or "all"
  bool timePasses = false;
  std::ostream* log = nullptr;                ///< where printing and timing go
  std::vector<PassRecord>* records = nullptr; ///< appended per pass that ran
  std::string lastPrinted; ///< the IR after the previous pass, when printing ("(unchanged)")
};

/// Runs the rows of `table` in `phase` (or every row when nullopt) that apply, from `start`.
ir::Module runPasses(const std::vector<PassInfo>& table, std::optional<Phase> phase,
                     ir::Module start, const PassOptions& options, PassStats& stats,
                     PassWatch& watch);

} // namespace shiftlaw::passes
