// The law as a mathematical object: what is computed, independent of how (Halide's split).
//
// Inputs are the raw signals. Functions are the sin/cos/tanh applications the law makes, each
// once however often it is written (sin(th) in two outputs is one variable). Stages are affine
// normalisation lets kept as their own values (e.g. x = (cos th - 0.73484) / 0.57159), because
// implementing them once is cheaper and more exact than expanding their non-dyadic
// coefficients into every term. Each output is a sparse polynomial over "variables": the
// inputs, then the functions, then the stages. The inputs and functions are the "base"
// variables; stages and function arguments are polynomials over them.
#pragma once

#include "compiler/law/functions.h"
#include "compiler/law/polynomial.h"
#include "support/diagnostics.h"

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

/// f(argument), one base variable of the law.
struct FunctionUse {
  MathFunction function;
  Polynomial argument; ///< over the base variables; only those before this one appear
  std::string name;    ///< PySINDy-style, for reports and law files: "sin(th)", "cos(2 th + -0.3)"
  std::string ident;   ///< for hardware names: "sin_th"
  SourceLoc loc;
  const SourceFile* file = nullptr;
};

struct Stage {
  std::string name;
  Polynomial affine; ///< over the base variables, degree <= 1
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
  std::vector<FunctionUse> functions;
  std::vector<Stage> stages;
  std::vector<LawOutput> outputs;
  std::vector<std::string> statements; ///< the law's source statements, for the Verilog header
  std::vector<std::string> warnings;   ///< formatted (formatWarning), in source order

  size_t numBaseVars() const { return inputs.size() + functions.size(); }
  size_t numVars() const { return numBaseVars() + stages.size(); }
  /// Readable names (functions as "sin(th)"), and identifier-safe ones (functions as "sin_th").
  std::vector<std::string> varNames() const;
  std::vector<std::string> varIdents() const;
  /// Each output as a polynomial over the base variables (stages substituted).
  std::vector<Polynomial> expandedOutputs() const;
  /// max |v| over the input box for every base variable (|f| <= 1 for the three functions).
  std::vector<mpq_class> baseMagnitudes() const;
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
