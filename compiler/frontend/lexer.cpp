#include "compiler/frontend/lexer.h"

#include <fmt/format.h>

#include <cctype>

namespace shiftlaw {

const char* tokName(Tok t) {
  switch (t) {
  case Tok::End:
    return "end of input";
  case Tok::Newline:
    return "end of line";
  case Tok::Ident:
    return "name";
  case Tok::Number:
    return "number";
  case Tok::Plus:
    return "'+'";
  case Tok::Minus:
    return "'-'";
  case Tok::Star:
    return "'*'";
  case Tok::Slash:
    return "'/'";
  case Tok::Caret:
    return "'^'";
  case Tok::LParen:
    return "'('";
  case Tok::RParen:
    return "')'";
  case Tok::LBracket:
    return "'['";
  case Tok::RBracket:
    return "']'";
  case Tok::Comma:
    return "','";
  case Tok::Equals:
    return "'='";
  case Tok::Colon:
    return "':'";
  case Tok::Quote:
    return "'''";
  }
  return "?";
}

namespace {
bool isIdentStart(char c) {
  return std::isalpha(static_cast<unsigned char>(c)) || c == '_';
}
bool isIdentChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
}
bool isDigit(char c) {
  return c >= '0' && c <= '9';
}
} // namespace

std::vector<Token> lex(const SourceFile& file, size_t offset, size_t length) {
  const std::string& s = file.text();
  size_t end = offset + length;
  std::vector<Token> out;
  int depth = 0;
  size_t i = offset;
  auto push = [&](Tok kind, size_t begin, size_t len) {
    out.push_back({kind, s.substr(begin, len), file.locate(begin)});
  };
  while (i < end) {
    char c = s[i];
    if (c == '#') {
      while (i < end && s[i] != '\n')
        ++i;
    } else if (c == '\n') {
      if (depth == 0 && (out.empty() || out.back().kind != Tok::Newline)) push(Tok::Newline, i, 1);
      ++i;
    } else if (c == ' ' || c == '\t' || c == '\r') {
      ++i;
    } else if (isIdentStart(c)) {
      size_t b = i;
      while (i < end && isIdentChar(s[i]))
        ++i;
      push(Tok::Ident, b, i - b);
    } else if (isDigit(c) || (c == '.' && i + 1 < end && isDigit(s[i + 1]))) {
      // digits [. digits] [(e|E) [+-] digits]; anything glued on afterwards is malformed.
      size_t b = i;
      while (i < end && isDigit(s[i]))
        ++i;
      if (i < end && s[i] == '.') {
        ++i;
        while (i < end && isDigit(s[i]))
          ++i;
      }
      if (i < end && (s[i] == 'e' || s[i] == 'E')) {
        size_t e = i + 1;
        if (e < end && (s[e] == '+' || s[e] == '-')) ++e;
        if (e >= end || !isDigit(s[e]))
          userError(
              &file, file.locate(b), "E-number",
              fmt::format("malformed number '{}': exponent has no digits", s.substr(b, e - b)));
        i = e;
        while (i < end && isDigit(s[i]))
          ++i;
      }
      if (i < end && (isIdentChar(s[i]) || s[i] == '.')) {
        size_t e = i;
        while (e < end && (isIdentChar(s[e]) || s[e] == '.'))
          ++e;
        userError(&file, file.locate(b), "E-number",
                  fmt::format("malformed number '{}'", s.substr(b, e - b)));
      }
      push(Tok::Number, b, i - b);
    } else {
      Tok kind;
      size_t len = 1;
      switch (c) {
      case '+':
        kind = Tok::Plus;
        break;
      case '-':
        kind = Tok::Minus;
        break;
      case '*':
        if (i + 1 < end && s[i + 1] == '*') {
          kind = Tok::Caret; // '**' is a power, as in Python
          len = 2;
        } else {
          kind = Tok::Star;
        }
        break;
      case '/':
        kind = Tok::Slash;
        break;
      case '^':
        kind = Tok::Caret;
        break;
      case '(':
        kind = Tok::LParen;
        ++depth;
        break;
      case ')':
        kind = Tok::RParen;
        --depth;
        break;
      case '[':
        kind = Tok::LBracket;
        ++depth;
        break;
      case ']':
        kind = Tok::RBracket;
        --depth;
        break;
      case ',':
        kind = Tok::Comma;
        break;
      case '=':
        kind = Tok::Equals;
        break;
      case ':':
        kind = Tok::Colon;
        break;
      case '\'':
        kind = Tok::Quote;
        break;
      default: {
        unsigned char u = static_cast<unsigned char>(c);
        std::string shown =
            (u >= 32 && u < 127) ? fmt::format("'{}'", c) : fmt::format("byte 0x{:02x}", u);
        userError(&file, file.locate(i), "E-char", fmt::format("unexpected character {}", shown));
      }
      }
      if (depth < 0) depth = 0; // the parser reports the unbalanced ')'
      push(kind, i, len);
      i += len;
    }
  }
  out.push_back({Tok::End, "", file.locate(end > 0 && end <= s.size() ? end : s.size())});
  return out;
}

} // namespace shiftlaw
