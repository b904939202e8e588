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
  int defaultWidth = 16; ///< port width when neither a format nor --frac-bits is given
  std::string top;       ///< module name; default: from the law file's name
  bool inlineLets = false;
  std::vector<std::string> printAfter; ///< pass names, or "all"
  bool timePasses = false;
  std::ostream* log = nullptr; ///< where --print-after and --time-passes write
};

using passes::PassRecord;

struct CompiledDesign {
  std::string top;
  ir::Module module;
  std::string verilog, cHeader, cSource, tapeJson, implJson, reportJson, irText;
  double errorBound = 0, coeffError = 0;
  int latency = 0, internalFrac = 0, initiationInterval = 1;
  std::vector<PassRecord> passes;
  std::vector<std::string> warnings; ///< formatted; also in report.json ("warnings")
};

/// The names of the registry's passes, in order (for --print-after validation and docs).
const std::vector<std::string>& passNames();

CompiledDesign compileLaw(const std::string& path, const CompileOptions& options);
CompiledDesign compileLawText(const std::string& name, const std::string& text,
                              const CompileOptions& options);

/// Writes <top>.v, <top>.c, <top>.h, <top>.ir, model.json, law_impl.json and report.json into
/// `dir` (created if needed). Each file is written to a temporary name and renamed, so a reader
/// never sees a partial file.
void writeDesign(const CompiledDesign& design, const std::string& dir);

} // namespace shiftlaw
