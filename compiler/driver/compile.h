// compile(): law file -> compiled design, in named steps, each callable and tested on its own:
//
//   analyzeLawText    parse + analyze: the exact law and the module name
//   planPorts         every port's fixed-point format and every output's error target
//   chooseCoefficients  the coefficient grid, and the law as implemented on it (L_impl)
//   passOptionsFor    every pass's options, from the plan and the target (and the tiling)
//   searchPrecision   the internal precision G: the smallest whose proven bound meets the
//                     targets, measured on the registry's Phase::Lower prefix
//   runAndProve       the pass registry (compiler/passes/registry.cpp: the one list of
//                     passes, in order), the bound proven between its two phases
//   emit + report     Verilog, C, tape, IR text, report.json
//
// compileLawText runs them in order. The IR verifier runs after every pass. A caller that
// needs only the exact law (a float controller) calls exactLaw, which stops after the
// coefficients.
#pragma once

#include "compiler/frontend/dialects.h"
#include "compiler/ir/ir.h"
#include "compiler/law/coefficients.h"
#include "compiler/law/implement.h"
#include "compiler/passes/passes.h"
#include "compiler/passes/registry.h"
#include "compiler/targets/targets.h"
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
  std::string gappa;             ///< <top>.g: the bound as a claim for Gappa ("" when not modelled)
  std::string gappaSkipped;      ///< why there is no <top>.g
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

// ---- The steps, in the order compileLawText runs them ----

/// Parsed and analysed: the exact law and the module it becomes.
struct AnalyzedLaw {
  std::string name; ///< the law's file name, as diagnostics and the generated headers give it
  std::string top;  ///< the module name: options.top, or one made from the file name
  /// The text as read: the law's locations (its warnings and errors) point into it, so it
  /// lives as long as the law. Its files are on the heap: moving the AnalyzedLaw keeps them.
  ParsedLaw source;
  Law law;
};
/// Throws UserError for a malformed law, a bad --top or an unknown --print-after pass.
AnalyzedLaw analyzeLawText(const std::string& name, const std::string& text,
                           const CompileOptions& options);

/// The ports' formats and each output's error target.
struct PortPlan {
  std::vector<FixFormat> inputFormats, outputFormats;
  std::vector<double> targets; ///< per output: --max-error, or one ulp of its own format
  std::vector<std::string> warnings;
};
PortPlan planPorts(const Law& law, const CompileOptions& options);

/// The coefficients as implemented: the coarsest grid for `keep` coefficients whose rounding
/// moves the outputs by at most a quarter of the tightest target.
struct CoefficientChoice {
  int keepFrac = 0;
  ImplementedLaw impl;
  std::vector<double> errors; ///< per output: |L_impl - L|, bounded
  double worst() const;
};
CoefficientChoice chooseCoefficients(const Law& law, const CompileOptions& options,
                                     const PortPlan& plan);

/// L and L_impl, exact, without building a design: the float controller's law.
runtime::ExpandedLaw exactLaw(const std::string& name, const std::string& text,
                              const CompileOptions& options);

/// Every pass's options from the plan and the target; plans the tiling (which does not depend
/// on the precision) once. The result points into `coeffs`, which must outlive it.
passes::PassOptions passOptionsFor(const AnalyzedLaw& law, const CoefficientChoice& coeffs,
                                   const PortPlan& plan, const TargetCaps& target,
                                   const CompileOptions& options);

/// The internal precision the final compile runs at.
struct PrecisionChoice {
  int internalFrac = 0;
  /// Wide products split onto the DSP ports (the narrowed ones could not meet the targets).
  bool splitWide = false;
  /// The targets allocate-precision spends: the plan's, or each output's best reachable bound
  /// when the default target (one ulp) is out of reach.
  std::vector<double> targets;
  std::vector<std::string> warnings;
};
/// Throws UserError (E-width, E-precision) when no precision fits 64 bits or meets a
/// --max-error the user gave.
PrecisionChoice searchPrecision(const passes::PassOptions& passOptions, const PortPlan& plan,
                                const TargetCaps& target, const CompileOptions& options);
/// passOptions set up for the final compile at `choice`.
void applyPrecision(passes::PassOptions& passOptions, const PrecisionChoice& choice,
                    const TargetCaps& target, const CompileOptions& options);

/// The final module and the bound proven on it.
struct ProvenModule {
  ir::Module module;
  std::vector<double> bound; ///< per output, proven between the registry's two phases
  std::vector<passes::BoundBox> worstBoxes;
  passes::PassStats stats;
  double errorBound() const;
};
/// Runs the registry's passes (watched as options say: --print-after, --time-passes), proving
/// the bound after Phase::Lower (the Phase::Finish passes are bit-exact).
ProvenModule runAndProve(const passes::PassOptions& passOptions, const CompileOptions& options,
                         std::vector<PassRecord>* records);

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
