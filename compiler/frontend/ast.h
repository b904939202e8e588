// The syntax tree every dialect parses into.
//
// Expressions live in an arena and refer to each other by index. Sums and products are n-ary
// (a flat list of signed or inverted operands), so a file with a million terms is a wide tree,
// not a million-deep one, and nothing that walks it can overflow the stack.
#pragma once

#include "support/diagnostics.h"

#include <gmpxx.h>

#include <optional>
#include <string>
#include <vector>

namespace shiftlaw {

using ExprId = uint32_t;

struct Expr {
  enum class Kind { Number, Name, Sum, Product, Power, Call };
  Kind kind;
  SourceLoc loc;
  mpq_class value;            ///< Number
  std::string name;           ///< Name; Call: the function ("sin")
  std::vector<ExprId> args;   ///< Sum, Product: operands; Power: {base}; Call: {argument}
  std::vector<bool> inverted; ///< Sum: operand is subtracted; Product: operand is a divisor
  int exponent = 0;           ///< Power
  SourceLoc exponentLoc;      ///< Power: where the exponent was written

  static Expr make(Kind k, SourceLoc at) {
    Expr e;
    e.kind = k;
    e.loc = at;
    return e;
  }
};

struct RangeAst {
  ExprId lo, hi;
  SourceLoc loc;
};

struct FormatAst {
  int width, frac;
  SourceLoc loc;
};

/// An `input`, `output` or `let` declaration, or an output assignment.
struct Statement {
  enum class Kind { Input, Output, Let, Assign };
  Kind kind;
  std::string name;
  SourceLoc loc; ///< of the name
  std::optional<RangeAst> range;
  std::optional<FormatAst> format;
  ExprId expr = 0;                    ///< Let and Assign
  std::string text;                   ///< the statement's source text, for reports and headers
  const SourceFile* origin = nullptr; ///< where it was written; null: the law file itself
};

/// A whole law as written, in any dialect.
struct LawAst {
  std::vector<Expr> exprs;
  std::vector<Statement> statements;

  ExprId add(Expr e) {
    exprs.push_back(std::move(e));
    return static_cast<ExprId>(exprs.size() - 1);
  }
};

} // namespace shiftlaw
