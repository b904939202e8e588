#include "compiler/frontend/dialects.h"

#include "compiler/frontend/parser.h"
#include "compiler/law/coefficients.h"

#include <fmt/format.h>

#include <set>

namespace shiftlaw {

Dialect parseDialect(const std::string& name) {
  if (name == "law" || name == "native") return Dialect::Native;
  if (name == "pysindy") return Dialect::PySindy;
  if (name == "seed") return Dialect::Seed;
  userError(nullptr, {}, "E-usage",
            fmt::format("unknown dialect '{}' (expected law, pysindy or seed)", name));
}

namespace {

/// Appends one Input or Output statement per "NAME=[lo,hi][:fix(W,F)]" entry of a spec.
void parseSpec(const SourceFile& spec, Statement::Kind kind, LawAst& ast) {
  ExprParser p(spec, lex(spec, 0, spec.text().size()), ast);
  while (p.peek().kind != Tok::End) {
    const Token& name = p.expect(Tok::Ident, "(a signal name)");
    Statement st;
    st.kind = kind;
    st.name = name.text;
    st.loc = name.loc;
    st.origin = &spec;
    p.expect(Tok::Equals, "after the signal name");
    st.range = p.parseRange();
    if (p.accept(Tok::Colon)) st.format = p.parseFormat();
    st.text = fmt::format("{} {}", kind == Statement::Kind::Input ? "input" : "output", st.name);
    ast.statements.push_back(std::move(st));
    if (!p.accept(Tok::Comma) && p.peek().kind != Tok::End)
      p.fail(p.peek(), "E-syntax", "expected ',' between entries");
  }
}

size_t lineOffset(const SourceFile& f, uint32_t line) {
  std::string_view l = f.line(line);
  return static_cast<size_t>(l.data() - f.text().data());
}

std::string trim(std::string_view s) {
  size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return "";
  size_t e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

void parsePySindy(const SourceFile& file, LawAst& ast) {
  uint32_t numLines = 1;
  for (char c : file.text())
    numLines += c == '\n';
  for (uint32_t line = 1; line <= numLines; ++line) {
    std::string_view text = file.line(line);
    size_t hash = text.find('#');
    if (trim(text.substr(0, hash)).empty()) continue;
    size_t offset = lineOffset(file, line);
    size_t length = hash == std::string_view::npos ? text.size() : hash;
    ExprParser p(file, lex(file, offset, length), ast, /*juxtapositionMultiplies=*/true);
    // Left side: (name)' or (name)[k+1] or plain name.
    bool paren = p.accept(Tok::LParen);
    const Token& name = p.expect(Tok::Ident, "(the equation's left side)");
    Statement st;
    st.kind = Statement::Kind::Assign;
    st.name = name.text;
    st.loc = name.loc;
    if (paren) {
      p.expect(Tok::RParen, "after the left side's name");
      if (p.accept(Tok::Quote)) {
      } else if (p.accept(Tok::LBracket)) {
        p.expect(Tok::Ident, "(k)");
        p.expect(Tok::Plus, "in [k+1]");
        p.expect(Tok::Number, "in [k+1]");
        p.expect(Tok::RBracket, "to close [k+1]");
      }
    }
    p.expect(Tok::Equals, "after the left side");
    st.expr = p.parseExpr();
    if (p.peek().kind == Tok::RParen)
      p.fail(p.peek(), "E-paren", "unbalanced parentheses: extra ')'");
    if (p.peek().kind != Tok::End)
      p.fail(p.peek(), "E-syntax", "unexpected text after the equation");
    st.text = trim(text.substr(0, length));
    ast.statements.push_back(std::move(st));
  }
}

/// One seed term "(c * feature)": c * (feature). The sign in front belongs to the caller.
ExprId parseSeedTerm(ExprParser& p, bool snap) {
  const Token& open = p.expect(Tok::LParen, "to start a term '(c * feature)'");
  const Token& num = p.expect(Tok::Number, "(the term's coefficient)");
  Expr coefficient = Expr::make(Expr::Kind::Number, num.loc);
  coefficient.value = p.numberValue(num);
  if (snap) coefficient.value = snapPrintedSbq(coefficient.value, num.text);
  ExprId c = p.ast().add(std::move(coefficient));
  p.expect(Tok::Star, "between the coefficient and the feature");
  ExprId feature = p.parseExpr();
  p.expect(Tok::RParen, "to close the term");
  Expr product = Expr::make(Expr::Kind::Product, open.loc);
  product.args = {c, feature};
  product.inverted = {false, false};
  return p.ast().add(std::move(product));
}

void parseSeed(const SourceFile& file, const FrontendOptions& options, LawAst& ast) {
  uint32_t numLines = 1;
  for (char c : file.text())
    numLines += c == '\n';
  bool wantQuantized = options.section == "quantized";
  if (!wantQuantized && options.section != "pre-quantized")
    userError(nullptr, {}, "E-usage",
              fmt::format("unknown --section '{}' (expected quantized or pre-quantized)",
                          options.section));
  std::vector<std::string> variants;
  std::string current;
  bool inWantedSection = false, selected = false, found = false;
  std::set<std::string> sectionsSeen;
  for (uint32_t line = 1; line <= numLines; ++line) {
    std::string text = trim(file.line(line));
    if (text.rfind("Variant:", 0) == 0) {
      current = trim(std::string_view(text).substr(8));
      variants.push_back(current);
      selected = options.variant.empty() ? variants.size() == 1 : current == options.variant;
      inWantedSection = false;
      continue;
    }
    if (text.find("Quantized Equations") != std::string::npos) {
      bool pre = text.find("Pre-Quantized") != std::string::npos;
      if (selected) sectionsSeen.insert(pre ? "pre-quantized" : "quantized");
      inWantedSection = selected && pre != wantQuantized;
      continue;
    }
    if (text.rfind("Eq", 0) != 0) continue;
    if (!inWantedSection) continue;
    found = true;
    std::string_view raw = file.line(line);
    size_t offset = lineOffset(file, line) + raw.find("Eq");
    ExprParser p(file, lex(file, offset, raw.size() - raw.find("Eq")), ast);
    p.expect(Tok::Ident, "");
    const Token& index = p.expect(Tok::Number, "after 'Eq'");
    p.expect(Tok::Colon, "after the equation number");
    Statement st;
    st.kind = Statement::Kind::Assign;
    st.name = "u" + index.text;
    st.loc = index.loc;
    Expr sum = Expr::make(Expr::Kind::Sum, p.peek().loc);
    bool minus = false;
    if (p.peek().kind == Tok::Minus || p.peek().kind == Tok::Plus)
      minus = p.next().kind == Tok::Minus;
    sum.args.push_back(parseSeedTerm(p, wantQuantized));
    sum.inverted.push_back(minus);
    while (p.peek().kind == Tok::Minus || p.peek().kind == Tok::Plus) {
      minus = p.next().kind == Tok::Minus;
      sum.args.push_back(parseSeedTerm(p, wantQuantized));
      sum.inverted.push_back(minus);
    }
    if (p.peek().kind != Tok::End)
      p.fail(p.peek(), "E-syntax", "expected '+ (c * feature)' or '- (c * feature)'");
    st.expr = ast.add(std::move(sum));
    st.text = trim(raw);
    ast.statements.push_back(std::move(st));
  }
  if (!found) {
    std::string wanted = options.variant.empty() ? std::string("the first variant")
                                                 : fmt::format("variant '{}'", options.variant);
    if (variants.empty())
      userError(&file, {}, "E-seed", "no 'Variant:' block found: is this a seed export file?");
    bool exists = options.variant.empty() ||
                  std::find(variants.begin(), variants.end(), options.variant) != variants.end();
    if (!exists)
      userError(&file, {}, "E-seed",
                fmt::format("no variant '{}' (the file has: {})", options.variant,
                            fmt::join(variants, ", ")));
    userError(&file, {}, "E-seed",
              fmt::format("{} has no {} equations (it has: {})", wanted, options.section,
                          sectionsSeen.empty() ? "none"
                                               : fmt::format("{}", fmt::join(sectionsSeen, ", "))));
  }
}

} // namespace

ParsedLaw parseLawText(const std::string& name, std::string text, const FrontendOptions& options) {
  ParsedLaw out;
  out.file = std::make_unique<SourceFile>(name, std::move(text));
  switch (options.dialect) {
  case Dialect::Native:
    out.ast = parseNativeLaw(*out.file);
    break;
  case Dialect::PySindy:
    parsePySindy(*out.file, out.ast);
    break;
  case Dialect::Seed:
    parseSeed(*out.file, options, out.ast);
    break;
  }
  if (options.dialect == Dialect::Native && (!options.inputs.empty() || !options.outputs.empty()))
    userError(nullptr, {}, "E-usage",
              "--inputs and --outputs give the port ranges of the pysindy and seed dialects; a "
              ".law file declares its ports itself (input NAME in [lo, hi])");
  out.portsFromFlags = options.dialect != Dialect::Native;
  if (options.dialect != Dialect::Native) {
    if (options.inputs.empty())
      userError(nullptr, {}, "E-usage", "the pysindy and seed dialects need --inputs (ranges)");
    if (options.outputs.empty())
      userError(nullptr, {}, "E-usage", "the pysindy and seed dialects need --outputs (ranges)");
  }
  // Declarations from the specs go first, as if written at the top of the file.
  LawAst specs;
  std::swap(specs.exprs, out.ast.exprs);
  std::vector<Statement> body = std::move(out.ast.statements);
  out.ast.statements.clear();
  out.ast.exprs = std::move(specs.exprs);
  if (!options.inputs.empty()) {
    out.inputSpec = std::make_unique<SourceFile>("--inputs", options.inputs);
    parseSpec(*out.inputSpec, Statement::Kind::Input, out.ast);
  }
  if (!options.outputs.empty()) {
    out.outputSpec = std::make_unique<SourceFile>("--outputs", options.outputs);
    parseSpec(*out.outputSpec, Statement::Kind::Output, out.ast);
  }
  for (auto& st : body)
    out.ast.statements.push_back(std::move(st));
  return out;
}

ParsedLaw parseLawFile(const std::string& path, const FrontendOptions& options) {
  SourceFile loaded = SourceFile::load(path);
  return parseLawText(path, loaded.text(), options);
}

} // namespace shiftlaw
