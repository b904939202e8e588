// The three input dialects, all parsed into one LawAst.
//
//   law     : the native format (DESIGN 1.2), see parser.h.
//   pysindy : PySINDy 1.7.5 model.print() text, one equation a line:
//               (u0)' = 0.119 1 + -0.995 x1 + -1.204 x2 + -2.702 x0 x1
//             the left side names the output; factors multiply by juxtaposition.
//   seed    : the seed thesis's export files (reference/seed-pipeline.md): blocks
//             "Variant: NAME" with "Pre-Quantized" / "Quantized" sections of "Eq k: ..." lines,
//             each term "(|c| * feature)" read as c * (feature); output k is named u<k>.
//             Quantized values printed with 5 decimals are snapped back to the SBQ grid.
// For pysindy and seed input, ranges come from the --inputs / --outputs specs:
//   "x0=[-1,1],x1=[-1,1],x2=[-8,8]"   (optionally NAME=[lo,hi]:fix(W,F))
#pragma once

#include "compiler/frontend/ast.h"

#include <memory>
#include <string>

namespace shiftlaw {

enum class Dialect { Native, PySindy, Seed };

/// Parses "law", "pysindy" or "seed"; throws UserError otherwise.
Dialect parseDialect(const std::string& name);

struct FrontendOptions {
  Dialect dialect = Dialect::Native;
  std::string variant;               ///< seed: which variant (default: the first)
  std::string section = "quantized"; ///< seed: "quantized" or "pre-quantized"
  std::string inputs;                ///< --inputs spec
  std::string outputs;               ///< --outputs spec
};

/// Everything the frontend read: the AST plus the source files its locations point into.
struct ParsedLaw {
  std::unique_ptr<SourceFile> file;
  std::unique_ptr<SourceFile> inputSpec, outputSpec;
  LawAst ast;
  bool portsFromFlags = false; ///< pysindy/seed: ports come from --inputs/--outputs (for hints)
};

/// Reads `path` in the chosen dialect. Throws UserError with a location on bad input.
ParsedLaw parseLawFile(const std::string& path, const FrontendOptions& options);
/// The same for text already in memory (fuzzers, tests).
ParsedLaw parseLawText(const std::string& name, std::string text, const FrontendOptions& options);

} // namespace shiftlaw
