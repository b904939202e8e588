// The law as a mathematical object: what is computed, independent of how (Halide's split).
//
// Inputs are the raw signals. Stages are affine normalisation lets kept as their own values
// (e.g. x = (cos th - 0.73484) / 0.57159), because implementing them once is cheaper and more
// exact than expanding their non-dyadic coefficients into every term. Each output is a sparse
// polynomial over "variables": the inputs followed by the stages.
#pragma once

#include "support/diagnostics.h"
#include "compiler/law/polynomial.h"

#include <optional>
#include <string>
#include <vector>

namespace shiftlaw {

/// A two's-complement fixed-point format: `width` bits including the sign, `frac` of them
/// after the binary point; the integer v means v * 2^-frac.
struct FixFormat {
  int width = 0;
  int frac = 0;
  bool operator==(const FixFormat&) const = default;
};

struct Signal {
  std::string name;
  mpq_class lo, hi;
  std::optional<FixFormat> format; ///< as declared; otherwise chosen by the compiler
  SourceLoc loc;
  const SourceFile* file = nullptr;
};

struct Stage {
  std::string name;
  Polynomial affine; ///< over the inputs, degree <= 1
  SourceLoc loc;
};

struct LawOutput {
  Signal signal;
  Polynomial poly;  ///< over the variables (inputs, then stages)
  std::string text; ///< the assignment as written
};

struct Law {
  std::string source; ///< file name, for headers and reports
  std::vector<Signal> inputs;
  std::vector<Stage> stages;
  std::vector<LawOutput> outputs;
  std::vector<std::string> statements; ///< the law's source statements, for the Verilog header
  std::vector<std::string> warnings;   ///< formatted (formatWarning), in source order

  size_t numVars() const { return inputs.size() + stages.size(); }
  std::vector<std::string> varNames() const;
  /// Each output as a polynomial over the raw inputs (stages substituted).
  std::vector<Polynomial> expandedOutputs() const;
};

/// Limits that keep absurd input from exhausting time or memory.
struct LawLimits {
  int maxDegree = 16;
  size_t maxTerms = 50000;
  int maxInputs = 64;
  int maxConstantPower = 256;
};

struct ParsedLaw;
/// Resolves names, orders lets, folds everything exactly and checks the declarations.
/// `inlineLets` expands every let (no stages).
Law analyzeLaw(const ParsedLaw& parsed, bool inlineLets = false, LawLimits limits = {});

} // namespace shiftlaw
