// Lexer for law expressions and the native .law statements.
//
// Newlines end statements, except inside parentheses or brackets, so a long expression may
// be wrapped inside (...). '#' starts a comment to the end of the line.
#pragma once

#include "support/diagnostics.h"

#include <string>
#include <vector>

namespace shiftlaw {

enum class Tok {
  End,
  Newline,
  Ident,
  Number,
  Plus,
  Minus,
  Star,
  Slash,
  Caret,
  LParen,
  RParen,
  LBracket,
  RBracket,
  Comma,
  Equals,
  Colon,
  Quote
};

const char* tokName(Tok t);

struct Token {
  Tok kind;
  std::string text;
  SourceLoc loc;
};

/// Splits `text` (a slice of `file` starting at byte `offset`) into tokens. Throws UserError on
/// a malformed number or an unexpected character.
std::vector<Token> lex(const SourceFile& file, size_t offset, size_t length);

} // namespace shiftlaw
