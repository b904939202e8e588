// Recursive-descent parser for law expressions and native .law statements.
//
// Grammar (native dialect; '^' and '**' both mean power):
//   file    := (stmt? NEWLINE)* END
//   stmt    := ('input' | 'output') NAME 'in' range format? | 'let' NAME '=' expr | NAME '=' expr
//   range   := '[' expr ',' expr ']'          (constant expressions)
//   format  := 'fix' '(' INT ',' INT ')'
//   expr    := term (('+' | '-') term)*
//   term    := unary (('*' | '/') unary)*     (juxtaposition multiplies in the pysindy dialect)
//   unary   := ('-' | '+') unary | power
//   power   := primary (('^' | '**') ['-' | '+'] INT)?
//   primary := NUMBER | NAME | FUNC '(' expr ')' | '(' expr ')'
//   FUNC    := 'sin' | 'cos' | 'tanh'              (radians; any other NAME '(' is an error)
// Nesting deeper than kMaxNesting is rejected, so no input can exhaust the stack.
#pragma once

#include "compiler/frontend/ast.h"
#include "compiler/frontend/lexer.h"

namespace shiftlaw {

class ExprParser {
public:
  static constexpr int kMaxNesting = 200;

  ExprParser(const SourceFile& file, std::vector<Token> tokens, LawAst& ast,
             bool juxtapositionMultiplies = false)
      : file_(file), toks_(std::move(tokens)), ast_(ast), juxtapose_(juxtapositionMultiplies) {}

  ExprId parseExpr();
  const Token& peek(size_t ahead = 0) const;
  const Token& next();
  bool accept(Tok kind);
  const Token& expect(Tok kind, const char* what);
  [[noreturn]] void fail(const Token& at, std::string_view code, std::string_view message) const;
  const SourceFile& file() const { return file_; }
  LawAst& ast() { return ast_; }
  /// Parses a number token exactly (E-number on failure).
  mpq_class numberValue(const Token& t) const;
  /// '[' expr ',' expr ']'
  RangeAst parseRange();
  /// 'fix' '(' INT ',' INT ')'
  FormatAst parseFormat();
  /// Parses an optionally signed integer literal.
  long parseSignedInt(const char* what);

private:
  ExprId parseTerm();
  ExprId parseUnary();
  ExprId parsePower();
  ExprId parsePrimary();
  ExprId parseCall(const Token& name);
  bool startsPrimary(Tok t) const;
  void enter(const Token& at);

  const SourceFile& file_;
  std::vector<Token> toks_;
  size_t pos_ = 0;
  LawAst& ast_;
  bool juxtapose_;
  int depth_ = 0;
};

/// Parses a native .law file.
LawAst parseNativeLaw(const SourceFile& file);

} // namespace shiftlaw
