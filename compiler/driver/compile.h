// compile(): law file -> compiled design.
//
//   parse + analyze -> implement coefficients -> choose formats and internal precision
//   -> the pass registry (compiler/passes/registry.cpp: the one list of passes, in order)
//   -> emit (Verilog, C, tape, report)
// The IR verifier runs after every pass. Precision: the smallest internal frac G whose proven
// error_bound meets the target (--max-error, or one output ulp by default), measured on the
// registry's Phase::Lower prefix.
#pragma once

#include "compiler/frontend/dialects.h"
#include "compiler/ir/ir.h"
#include "compiler/law/coefficients.h"
#include "compiler/passes/registry.h"
#include "runtime/law_impl.h"
#include "runtime/tape.h"

#include <nlohmann/json.hpp>

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace shiftlaw {

struct CompileOptions {
  FrontendOptions frontend;
  CoeffPolicy coeffs;
  std::string target = "generic";
  std::optional<int> dsp; ///< share the multiplies among this many DSPs (II > 1); else pipeline
  std::optional<double> maxError;
  std::optional<int> fracBits;
  /// sin and cos: tables, the shift-add CORDIC, or auto (tables while the part's block RAM
  /// holds them).
  passes::BuildOptions::Functions functions = passes::BuildOptions::Functions::Auto;
  /// allocate-precision: fraction bits per internal rounding; false: one global G.
  bool perNodePrecision = true;
  int defaultWidth = 16; ///< port width when neither a format nor --frac-bits is given
  std::string top;       ///< module name; default: from the law file's name
  bool inlineLets = false;
  std::vector<std::string> printAfter; ///< pass names, or "all"
  bool timePasses = false;
  std::ostream* log = nullptr; ///< where --print-after and --time-passes write
};

using passes::PassRecord;

/// A compile's result as data. The text artifacts are text by nature; the tape, the expanded
/// law and the report are structures, serialised only by writeDesign (so an in-process caller,
/// such as the student search, uses them without a JSON round trip).
struct CompiledDesign {
  std::string top;
  ir::Module module;
  std::string verilog, cHeader, cSource, irText;
  runtime::Tape tape;            ///< model.json: the bit-exact model
  runtime::ExpandedLaw law;      ///< law_impl.json: L and L_impl, exact
  nlohmann::ordered_json report; ///< report.json (DESIGN 1.3)
  double errorBound = 0, coeffError = 0;
  int latency = 0, internalFrac = 0, initiationInterval = 1;
  int dspMultiplies = 0; ///< DSP multipliers the design needs (report.json ops.dsp_mults)
  std::vector<PassRecord> passes;
  std::vector<std::string> warnings; ///< formatted; also in report.json ("warnings")
};

/// The names of the registry's passes, in order (for --print-after validation and docs).
const std::vector<std::string>& passNames();

CompiledDesign compileLaw(const std::string& path, const CompileOptions& options);
CompiledDesign compileLawText(const std::string& name, const std::string& text,
                              const CompileOptions& options);

/// report.json's text, exactly as writeDesign writes it.
std::string reportText(const CompiledDesign& design);

/// Writes <top>.v, <top>.c, <top>.h, <top>.ir, model.json, law_impl.json and report.json into
/// `dir` (created if needed). Each file is written to a temporary name and renamed, so a reader
/// never sees a partial file.
void writeDesign(const CompiledDesign& design, const std::string& dir);

} // namespace shiftlaw
