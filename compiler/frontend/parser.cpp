#include "compiler/frontend/parser.h"

#include "compiler/law/functions.h"
#include "compiler/law/polynomial.h"

#include <fmt/format.h>

namespace shiftlaw {

namespace {
struct DepthGuard {
  int& depth;
  ~DepthGuard() { --depth; }
};
} // namespace

const Token& ExprParser::peek(size_t ahead) const {
  size_t i = std::min(pos_ + ahead, toks_.size() - 1);
  return toks_[i];
}

const Token& ExprParser::next() {
  const Token& t = toks_[pos_];
  if (pos_ + 1 < toks_.size()) ++pos_;
  return t;
}

bool ExprParser::accept(Tok kind) {
  if (peek().kind != kind) return false;
  next();
  return true;
}

void ExprParser::fail(const Token& at, std::string_view code, std::string_view message) const {
  userError(&file_, at.loc, code, message);
}

const Token& ExprParser::expect(Tok kind, const char* what) {
  if (peek().kind != kind) {
    const Token& t = peek();
    std::string found = t.kind == Tok::Ident || t.kind == Tok::Number
                            ? fmt::format("'{}'", t.text)
                            : std::string(tokName(t.kind));
    if (kind == Tok::RParen)
      fail(t, "E-paren",
           fmt::format("unbalanced parentheses: expected ')' {}, found {}", what, found));
    fail(t, "E-syntax", fmt::format("expected {} {}, found {}", tokName(kind), what, found));
  }
  return next();
}

mpq_class ExprParser::numberValue(const Token& t) const {
  mpq_class v;
  if (!parseExactDecimal(t.text, v))
    fail(t, "E-number", fmt::format("number '{}' is out of range", t.text));
  return v;
}

long ExprParser::parseSignedInt(const char* what) {
  bool negative = false;
  if (peek().kind == Tok::Minus || peek().kind == Tok::Plus) negative = next().kind == Tok::Minus;
  const Token& t = peek();
  if (t.kind != Tok::Number) fail(t, "E-power", fmt::format("expected an integer {}", what));
  next();
  mpq_class v = numberValue(t);
  if (v.get_den() != 1)
    fail(t, "E-power", fmt::format("{} must be an integer, found '{}'", what, t.text));
  if (abs(v) > 100000) fail(t, "E-degree", fmt::format("{} '{}' is absurdly large", what, t.text));
  long value = v.get_num().get_si();
  return negative ? -value : value;
}

RangeAst ExprParser::parseRange() {
  RangeAst r;
  r.loc = expect(Tok::LBracket, "to start the range").loc;
  r.lo = parseExpr();
  expect(Tok::Comma, "between the range's bounds");
  r.hi = parseExpr();
  expect(Tok::RBracket, "to close the range");
  return r;
}

FormatAst ExprParser::parseFormat() {
  const Token& fix = expect(Tok::Ident, "(fix)");
  if (fix.text != "fix") fail(fix, "E-syntax", "expected 'fix(W, F)'");
  FormatAst f;
  f.loc = fix.loc;
  expect(Tok::LParen, "after 'fix'");
  f.width = static_cast<int>(parseSignedInt("format width"));
  expect(Tok::Comma, "between the width and the fraction bits");
  f.frac = static_cast<int>(parseSignedInt("format fraction bits"));
  expect(Tok::RParen, "to close 'fix('");
  return f;
}

void ExprParser::enter(const Token& at) {
  if (++depth_ > kMaxNesting)
    fail(at, "E-nesting", fmt::format("expression nested more than {} levels deep", kMaxNesting));
}

// Nesting counts parentheses and unary signs, the only ways to nest: each adds one level (and
// five stack frames, so kMaxNesting levels stay far from the stack's end).
ExprId ExprParser::parseExpr() {
  SourceLoc loc = peek().loc;
  ExprId first = parseTerm();
  if (peek().kind != Tok::Plus && peek().kind != Tok::Minus) return first;
  Expr sum = Expr::make(Expr::Kind::Sum, loc);
  sum.args.push_back(first);
  sum.inverted.push_back(false);
  while (peek().kind == Tok::Plus || peek().kind == Tok::Minus) {
    bool minus = next().kind == Tok::Minus;
    sum.args.push_back(parseTerm());
    sum.inverted.push_back(minus);
  }
  return ast_.add(std::move(sum));
}

bool ExprParser::startsPrimary(Tok t) const {
  return t == Tok::Number || t == Tok::Ident || t == Tok::LParen;
}

ExprId ExprParser::parseTerm() {
  SourceLoc loc = peek().loc;
  ExprId first = parseUnary();
  auto continues = [&] {
    Tok t = peek().kind;
    return t == Tok::Star || t == Tok::Slash || (juxtapose_ && startsPrimary(t));
  };
  if (!continues()) return first;
  Expr product = Expr::make(Expr::Kind::Product, loc);
  product.args.push_back(first);
  product.inverted.push_back(false);
  while (continues()) {
    bool divide = false;
    if (peek().kind == Tok::Star || peek().kind == Tok::Slash) divide = next().kind == Tok::Slash;
    product.args.push_back(parseUnary());
    product.inverted.push_back(divide);
  }
  return ast_.add(std::move(product));
}

ExprId ExprParser::parseUnary() {
  const Token& t = peek();
  if (t.kind == Tok::Minus || t.kind == Tok::Plus) {
    enter(t);
    DepthGuard guard{depth_};
    bool minus = next().kind == Tok::Minus;
    ExprId operand = parseUnary();
    if (!minus) return operand;
    Expr neg = Expr::make(Expr::Kind::Sum, t.loc);
    neg.args.push_back(operand);
    neg.inverted.push_back(true);
    return ast_.add(std::move(neg));
  }
  return parsePower();
}

ExprId ExprParser::parsePower() {
  ExprId base = parsePrimary();
  if (peek().kind != Tok::Caret) return base;
  next(); // '^' or '**'
  Expr power = Expr::make(Expr::Kind::Power, ast_.exprs[base].loc);
  power.args.push_back(base);
  bool parenthesised = accept(Tok::LParen);
  power.exponentLoc = peek().loc;
  power.exponent = static_cast<int>(parseSignedInt("power"));
  if (parenthesised) expect(Tok::RParen, "after the power");
  if (peek().kind == Tok::Caret)
    fail(peek(), "E-syntax", "chained powers are ambiguous: write (a^b)^c");
  return ast_.add(std::move(power));
}

ExprId ExprParser::parsePrimary() {
  const Token& t = peek();
  switch (t.kind) {
  case Tok::Number: {
    next();
    Expr e = Expr::make(Expr::Kind::Number, t.loc);
    e.value = numberValue(t);
    return ast_.add(std::move(e));
  }
  case Tok::Ident: {
    next();
    if (peek().kind == Tok::LParen) return parseCall(t);
    Expr e = Expr::make(Expr::Kind::Name, t.loc);
    e.name = t.text;
    return ast_.add(std::move(e));
  }
  case Tok::LParen: {
    enter(t);
    DepthGuard guard{depth_};
    Token open = next();
    ExprId inner = parseExpr();
    if (peek().kind != Tok::RParen)
      fail(open, "E-paren",
           fmt::format("unbalanced parentheses: this '(' is never closed (found {} at {}:{})",
                       peek().kind == Tok::Ident || peek().kind == Tok::Number
                           ? fmt::format("'{}'", peek().text)
                           : std::string(tokName(peek().kind)),
                       peek().loc.line, peek().loc.col));
    next();
    return inner;
  }
  case Tok::RParen:
    fail(t, "E-paren", "unbalanced parentheses: ')' without a matching '('");
  case Tok::Newline:
  case Tok::End:
    fail(t, "E-syntax", "expression ends too early");
  default:
    fail(t, "E-syntax",
         fmt::format("expected a number, a name or '(', found {}",
                     t.kind == Tok::Ident ? t.text : tokName(t.kind)));
  }
}

ExprId ExprParser::parseCall(const Token& name) {
  if (!functionByName(name.text))
    fail(name, "E-function",
         fmt::format("'{}(...)' is not a function a law can use (it can use {})", name.text,
                     functionNameList()));
  const Token& open = peek();
  enter(open);
  DepthGuard guard{depth_};
  next(); // '('
  Expr call = Expr::make(Expr::Kind::Call, name.loc);
  call.name = name.text;
  if (peek().kind == Tok::RParen)
    fail(peek(), "E-syntax", fmt::format("{}() needs an argument", name.text));
  call.args.push_back(parseExpr());
  if (peek().kind == Tok::Comma)
    fail(peek(), "E-syntax", fmt::format("{}(...) takes one argument", name.text));
  if (peek().kind != Tok::RParen)
    fail(open, "E-paren",
         fmt::format("unbalanced parentheses: this '(' of {}( is never closed", name.text));
  next();
  return ast_.add(std::move(call));
}

namespace {

bool isKeyword(const std::string& s) {
  return s == "input" || s == "output" || s == "let" || s == "in" || s == "fix";
}

std::string statementText(const SourceFile& file, SourceLoc from, SourceLoc to) {
  std::string out;
  for (uint32_t l = from.line; l <= to.line && l > 0; ++l) {
    std::string_view line = file.line(l);
    size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    if (!out.empty()) out += ' ';
    out += line;
  }
  // One line of text, single-spaced, for headers and reports.
  std::string collapsed;
  for (char c : out) {
    bool space = c == ' ' || c == '\t' || c == '\r';
    if (space && (collapsed.empty() || collapsed.back() == ' ')) continue;
    collapsed += space ? ' ' : c;
  }
  while (!collapsed.empty() && collapsed.back() == ' ')
    collapsed.pop_back();
  return collapsed;
}

class NativeParser {
public:
  NativeParser(const SourceFile& file, LawAst& ast)
      : p_(file, lex(file, 0, file.text().size()), ast) {}

  void run() {
    while (p_.peek().kind != Tok::End) {
      if (p_.accept(Tok::Newline)) continue;
      SourceLoc start = p_.peek().loc;
      Statement st = statement();
      SourceLoc stop = p_.peek().loc;
      if (p_.peek().kind != Tok::Newline && p_.peek().kind != Tok::End) {
        const Token& t = p_.peek();
        if (t.kind == Tok::RParen) p_.fail(t, "E-paren", "unbalanced parentheses: extra ')'");
        p_.fail(t, "E-syntax",
                fmt::format("unexpected {} after the statement",
                            t.kind == Tok::Ident || t.kind == Tok::Number
                                ? fmt::format("'{}'", t.text)
                                : tokName(t.kind)));
      }
      st.text = statementText(p_.file(), start,
                              stop.line > start.line && stop.col == 1 ? SourceLoc{stop.line - 1, 1}
                                                                      : stop);
      p_.ast().statements.push_back(std::move(st));
    }
  }

private:
  const Token& name(const char* what) {
    const Token& t = p_.expect(Tok::Ident, what);
    if (isKeyword(t.text))
      p_.fail(t, "E-syntax", fmt::format("'{}' is a reserved word and cannot be a name", t.text));
    return t;
  }

  Statement statement() {
    const Token& first = p_.peek();
    if (first.kind == Tok::Ident && (first.text == "input" || first.text == "output")) {
      p_.next();
      Statement st;
      st.kind = first.text == "input" ? Statement::Kind::Input : Statement::Kind::Output;
      const Token& n = name("after the declaration keyword");
      st.name = n.text;
      st.loc = n.loc;
      const Token& in = p_.peek();
      if (in.kind != Tok::Ident || in.text != "in")
        p_.fail(in, "E-syntax", fmt::format("expected 'in [lo, hi]' after '{}'", st.name));
      p_.next();
      st.range = range();
      if (p_.peek().kind == Tok::Ident && p_.peek().text == "fix") st.format = format();
      return st;
    }
    if (first.kind == Tok::Ident && first.text == "let") {
      p_.next();
      Statement st;
      st.kind = Statement::Kind::Let;
      const Token& n = name("after 'let'");
      st.name = n.text;
      st.loc = n.loc;
      p_.expect(Tok::Equals, "after the let's name");
      st.expr = p_.parseExpr();
      return st;
    }
    if (first.kind == Tok::Ident) {
      Statement st;
      st.kind = Statement::Kind::Assign;
      const Token& n = name("");
      st.name = n.text;
      st.loc = n.loc;
      p_.expect(Tok::Equals, fmt::format("after '{}' (an output assignment)", n.text).c_str());
      st.expr = p_.parseExpr();
      return st;
    }
    p_.fail(first, "E-syntax", "expected 'input', 'output', 'let' or an output assignment");
  }

  RangeAst range() { return p_.parseRange(); }
  FormatAst format() { return p_.parseFormat(); }

  ExprParser p_;
};

} // namespace

LawAst parseNativeLaw(const SourceFile& file) {
  LawAst ast;
  NativeParser(file, ast).run();
  return ast;
}

} // namespace shiftlaw
