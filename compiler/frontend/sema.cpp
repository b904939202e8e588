// Semantic analysis: LawAst -> Law.
//
// Phases: (1) collect declarations (duplicates, ranges, formats); (2) fold every let over the
// inputs, in dependency order, reporting cycles; (3) decide which lets stay stages; (4) fold
// each output's assignment over the variables; (5) check every output is defined once.
#include "compiler/frontend/dialects.h"
#include "compiler/law/identifiers.h"
#include "compiler/law/law.h"

#include <fmt/format.h>

#include <algorithm>

#include <map>
#include <set>

namespace shiftlaw {

std::vector<std::string> Law::varNames() const {
  std::vector<std::string> names;
  for (const auto& in : inputs)
    names.push_back(in.name);
  for (const auto& f : functions)
    names.push_back(f.name);
  for (const auto& st : stages)
    names.push_back(st.name);
  return names;
}

std::vector<std::string> Law::varIdents() const {
  std::vector<std::string> names = varNames();
  for (size_t j = 0; j < functions.size(); ++j)
    names[inputs.size() + j] = functions[j].ident;
  return names;
}

std::vector<Polynomial> Law::expandedOutputs() const {
  size_t n = numBaseVars();
  std::vector<Polynomial> values;
  for (size_t i = 0; i < n; ++i)
    values.push_back(Polynomial::variable(n, i));
  for (const auto& st : stages)
    values.push_back(st.affine);
  std::vector<Polynomial> out;
  for (const auto& o : outputs)
    out.push_back(o.poly.substitute(values));
  return out;
}

std::vector<mpq_class> Law::baseMagnitudes() const {
  std::vector<mpq_class> out;
  for (const auto& in : inputs)
    out.push_back(std::max(abs(in.lo), abs(in.hi)));
  for (size_t j = 0; j < functions.size(); ++j)
    out.push_back(1); // |sin|, |cos|, |tanh| <= 1
  return out;
}

namespace {

size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j)
    row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t prev = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t cur = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, prev + (a[i - 1] != b[j - 1])});
      prev = cur;
    }
  }
  return row[b.size()];
}

class Analyzer {
public:
  Analyzer(const ParsedLaw& parsed, bool inlineLets, LawLimits limits)
      : p_(parsed), ast_(parsed.ast), inlineLets_(inlineLets), limits_(limits) {}

  Law run() {
    collectDeclarations();
    numInputs_ = law_.inputs.size();
    // Every function call written gets a base variable slot of its own while folding; the
    // slots are merged (equal calls) and compacted (unused ones) once everything is folded.
    for (ExprId id = 0; id < ast_.exprs.size(); ++id)
      if (ast_.exprs[id].kind == Expr::Kind::Call)
        callSlot_[id] = calls_.size(), calls_.emplace_back();
    baseVars_ = numInputs_ + calls_.size();
    for (size_t i = 0; i < lets_.size(); ++i)
      foldLet(i, {}); // declaration order: no deep chains
    markUsedLets();
    chooseStages();
    foldOutputs();
    finishFunctions();
    law_.source = p_.file->path();
    for (const auto& st : ast_.statements)
      if (!st.origin) law_.statements.push_back(st.text);
    return std::move(law_);
  }

private:
  const SourceFile* fileOf(const Statement& st) const {
    return st.origin ? st.origin : p_.file.get();
  }
  [[noreturn]] void fail(const Statement& st, SourceLoc loc, std::string_view code,
                         std::string_view msg) const {
    userError(fileOf(st), loc, code, msg);
  }

  void collectDeclarations() {
    std::map<std::string, const Statement*> declared;
    for (const auto& st : ast_.statements) {
      if (st.kind == Statement::Kind::Assign) continue;
      if (auto it = declared.find(st.name); it != declared.end()) {
        const Statement& prev = *it->second;
        fail(st, st.loc, "E-duplicate",
             fmt::format("'{}' is declared twice (first at {}:{}:{})", st.name,
                         fileOf(prev)->path(), prev.loc.line, prev.loc.col));
      }
      declared[st.name] = &st;
      switch (st.kind) {
      case Statement::Kind::Input:
        if (law_.inputs.size() >= static_cast<size_t>(limits_.maxInputs))
          fail(st, st.loc, "E-limit", fmt::format("more than {} inputs", limits_.maxInputs));
        inputIndex_[st.name] = law_.inputs.size();
        law_.inputs.push_back(signal(st));
        break;
      case Statement::Kind::Output:
        outputIndex_[st.name] = law_.outputs.size();
        law_.outputs.push_back({signal(st), Polynomial(), ""});
        outputStatement_.push_back(&st);
        break;
      case Statement::Kind::Let:
        letIndex_[st.name] = lets_.size();
        lets_.push_back(Let{&st, Let::State::Pending, Polynomial(), -1});
        break;
      case Statement::Kind::Assign:
        break;
      }
    }
  }

  /// Port names become Verilog and C identifiers: keywords and the fixed ports are taken.
  void checkPortName(const Statement& st) {
    if (isTargetKeyword(st.name))
      fail(st, st.loc, "E-reserved-name",
           fmt::format("'{}' cannot name a port: it is a Verilog, SystemVerilog or C keyword",
                       st.name));
    if (isBackendName(st.name))
      fail(st, st.loc, "E-reserved-name",
           fmt::format("'{}' cannot name a port: the generated module uses that name itself",
                       st.name));
    if (st.name.rfind("__", 0) == 0 || st.name.size() > 48)
      fail(st, st.loc, "E-reserved-name",
           fmt::format("'{}' cannot name a port: names may not start with '__' or exceed 48 "
                       "characters",
                       st.name));
  }

  Signal signal(const Statement& st) {
    checkPortName(st);
    Signal s;
    s.name = st.name;
    s.loc = st.loc;
    s.file = fileOf(st);
    const RangeAst& r = *st.range;
    s.lo = constantValue(st, r.lo, "a range bound");
    s.hi = constantValue(st, r.hi, "a range bound");
    if (abs(s.lo) > 1e15 || abs(s.hi) > 1e15)
      fail(st, r.loc, "E-range",
           fmt::format("range of '{}' is not finite enough (|bound| > 1e15)", st.name));
    if (s.lo >= s.hi)
      fail(st, r.loc, "E-range",
           fmt::format("range of '{}' is empty: [{}, {}] needs lo < hi", st.name, exactText(s.lo),
                       exactText(s.hi)));
    if (st.format) {
      const FormatAst& f = *st.format;
      if (f.width < 2 || f.width > 32)
        fail(st, f.loc, "E-format",
             fmt::format("fix({}, {}): width must be 2..32 bits", f.width, f.frac));
      if (f.frac < -32 || f.frac > 48)
        fail(st, f.loc, "E-format",
             fmt::format("fix({}, {}): fraction bits must be -32..48", f.width, f.frac));
      mpq_class maxValue = (pow2(f.width - 1) - 1) * pow2(-f.frac);
      mpq_class minValue = -pow2(f.width - 1) * pow2(-f.frac);
      if (s.hi > maxValue || s.lo < minValue)
        fail(st, f.loc, "E-format-narrow",
             fmt::format("fix({}, {}) holds [{}, {}], too narrow for the range [{}, {}] of '{}'",
                         f.width, f.frac, exactText(minValue), exactText(maxValue), exactText(s.lo),
                         exactText(s.hi), st.name));
      s.format = FixFormat{f.width, f.frac};
    }
    return s;
  }

  mpq_class constantValue(const Statement& st, ExprId e, const char* what) {
    Polynomial p = fold(st, e, 0, Scope::Constants);
    if (!p.isConstant())
      fail(st, ast_.exprs[e].loc, "E-range", fmt::format("{} must be a constant", what));
    return p.constantTerm();
  }

  enum class Scope { Constants, Inputs, Variables };

  /// The polynomial an expression denotes. Inputs scope: over the inputs, lets inlined.
  /// Variables scope: over inputs + stages. Recursion depth is bounded by the parser's nesting.
  Polynomial fold(const Statement& st, ExprId id, size_t numVars, Scope scope) {
    const Expr& e = ast_.exprs[id];
    switch (e.kind) {
    case Expr::Kind::Number:
      return Polynomial::constant(numVars, e.value);
    case Expr::Kind::Name:
      return name(st, e, numVars, scope);
    case Expr::Kind::Sum: {
      Polynomial acc(numVars);
      for (size_t i = 0; i < e.args.size(); ++i) {
        Polynomial term = fold(st, e.args[i], numVars, scope);
        for (const auto& [m, c] : term.terms())
          acc.addTerm(m, e.inverted[i] ? mpq_class(-c) : c);
        checkSize(st, e.loc, acc);
      }
      return acc;
    }
    case Expr::Kind::Product: {
      Polynomial acc = Polynomial::constant(numVars, 1);
      for (size_t i = 0; i < e.args.size(); ++i) {
        Polynomial factor = fold(st, e.args[i], numVars, scope);
        if (e.inverted[i]) {
          const Expr& divisor = ast_.exprs[e.args[i]];
          if (!factor.isConstant())
            fail(st, divisor.loc, "E-div-nonconst", "division by a non-constant expression");
          if (factor.constantTerm() == 0) fail(st, divisor.loc, "E-div-zero", "division by zero");
          acc = acc.scaled(1 / factor.constantTerm());
        } else {
          checkProduct(st, e.args[i], acc, factor);
          acc = acc * factor;
        }
        checkSize(st, e.loc, acc);
      }
      return acc;
    }
    case Expr::Kind::Power: {
      Polynomial base = fold(st, e.args[0], numVars, scope);
      if (base.isConstant()) {
        mpq_class b = base.constantTerm();
        if (std::abs(e.exponent) > limits_.maxConstantPower)
          fail(st, e.exponentLoc, "E-degree",
               fmt::format("constant power {} is absurd (limit {})", e.exponent,
                           limits_.maxConstantPower));
        if (b == 0 && e.exponent < 0)
          fail(st, e.exponentLoc, "E-div-zero", "0 to a negative power");
        mpq_class r = 1;
        for (int k = 0; k < std::abs(e.exponent); ++k)
          r *= b;
        if (e.exponent < 0) r = 1 / r;
        return Polynomial::constant(numVars, r);
      }
      if (e.exponent < 0)
        fail(st, e.exponentLoc, "E-power",
             fmt::format("negative power {} of a non-constant: laws are polynomials", e.exponent));
      if (static_cast<long>(base.degree()) * e.exponent > limits_.maxDegree)
        fail(st, e.exponentLoc, "E-degree",
             fmt::format("degree {} exceeds the limit of {}", base.degree() * e.exponent,
                         limits_.maxDegree));
      Polynomial r = Polynomial::constant(numVars, 1);
      for (int k = 0; k < e.exponent; ++k) {
        r = r * base;
        checkSize(st, e.loc, r);
      }
      return r;
    }
    case Expr::Kind::Call:
      return call(st, id, numVars, scope);
    }
    SHIFTLAW_ASSERT(false, "unknown expression kind");
  }

  /// f(argument): a constant for a constant argument, else the call's base variable slot.
  Polynomial call(const Statement& st, ExprId id, size_t numVars, Scope scope) {
    const Expr& e = ast_.exprs[id];
    MathFunction f = *functionByName(e.name); // the parser admits known functions only
    Polynomial arg = scope == Scope::Constants ? fold(st, e.args[0], 0, scope)
                                               : fold(st, e.args[0], baseVars_, Scope::Inputs);
    if (arg.isConstant()) {
      // Folded here to the nearest multiple of 2^-60: the constant is then an ordinary
      // coefficient (dyadic, so `keep` takes it as it is), 2^-61 from f's true value.
      mpq_class v = functionValue(f, arg.constantTerm()) * pow2(60);
      mpz_class r;
      mpz_fdiv_q(r.get_mpz_t(), mpq_class(v + mpq_class(1, 2)).get_num_mpz_t(),
                 mpq_class(v + mpq_class(1, 2)).get_den_mpz_t());
      return Polynomial::constant(numVars, mpq_class(r) * pow2(-60));
    }
    if (scope == Scope::Constants) fail(st, e.loc, "E-range", "a range bound must be a constant");
    if (arg.degree() > limits_.maxDegree)
      fail(st, e.loc, "E-degree",
           fmt::format("degree {} exceeds the limit of {}", arg.degree(), limits_.maxDegree));
    size_t slot = callSlot_.at(id);
    CallUse& use = calls_[slot];
    if (!use.folded) {
      use = {f, std::move(arg), fileOf(st), e.loc, true};
      callOrder_.push_back(slot); // post-order: every call inside the argument came first
    }
    return Polynomial::variable(numVars, numInputs_ + slot);
  }

  void checkProduct(const Statement& st, ExprId at, const Polynomial& a, const Polynomial& b) {
    if (a.degree() + b.degree() > limits_.maxDegree)
      fail(st, ast_.exprs[at].loc, "E-degree",
           fmt::format("degree {} exceeds the limit of {}", a.degree() + b.degree(),
                       limits_.maxDegree));
    if (a.terms().size() * b.terms().size() > limits_.maxTerms * 4)
      fail(st, ast_.exprs[at].loc, "E-limit",
           fmt::format("expanding this product makes more than {} terms", limits_.maxTerms));
  }

  void checkSize(const Statement& st, SourceLoc loc, const Polynomial& p) {
    if (p.terms().size() > limits_.maxTerms)
      fail(st, loc, "E-limit",
           fmt::format("the law expands to more than {} terms", limits_.maxTerms));
  }

  Polynomial name(const Statement& st, const Expr& e, size_t numVars, Scope scope) {
    if (scope == Scope::Constants) {
      if (inputIndex_.count(e.name) || letIndex_.count(e.name))
        fail(st, e.loc, "E-range", fmt::format("'{}' is not a constant", e.name));
      unknownName(st, e);
    }
    if (auto it = inputIndex_.find(e.name); it != inputIndex_.end())
      return Polynomial::variable(numVars, it->second);
    if (auto it = letIndex_.find(e.name); it != letIndex_.end()) {
      Let& let = lets_[it->second];
      if (scope == Scope::Inputs) {
        Polynomial value = foldLet(it->second, e.loc);
        // The let being folded is one level deeper than every let it uses.
        if (!active_.empty()) {
          int& depth = lets_[active_.back()].depth;
          depth = std::max(depth, lets_[it->second].depth + 1);
        }
        return value;
      }
      if (let.stage >= 0) return Polynomial::variable(numVars, baseVars_ + let.stage);
      return lift(let.value, numVars);
    }
    if (outputIndex_.count(e.name))
      fail(st, e.loc, "E-output-as-value",
           fmt::format("'{}' is an output; outputs cannot be used in expressions (use a let)",
                       e.name));
    unknownName(st, e);
  }

  [[noreturn]] void unknownName(const Statement& st, const Expr& e) {
    std::string best;
    size_t bestDist = 3;
    auto consider = [&](const std::string& n) {
      size_t d = editDistance(n, e.name);
      if (d < bestDist) bestDist = d, best = n;
    };
    for (auto& [n, i] : inputIndex_)
      consider(n);
    for (auto& [n, i] : letIndex_)
      consider(n);
    std::string hint = p_.portsFromFlags ? " (inputs and their ranges come from --inputs)" : "";
    if (functionByName(e.name))
      hint = fmt::format(" ({} is a function: write {}(EXPR))", e.name, e.name);
    fail(st, e.loc, "E-unknown-name",
         best.empty() ? fmt::format("unknown name '{}'{}", e.name, hint)
                      : fmt::format("unknown name '{}'; did you mean '{}'?{}", e.name, best, hint));
  }

  /// Re-expresses a polynomial over the base variables as one over all variables (stages
  /// unused).
  Polynomial lift(const Polynomial& overInputs, size_t numVars) {
    Polynomial out(numVars);
    for (const auto& [m, c] : overInputs.terms()) {
      Monomial wide(numVars, 0);
      std::copy(m.begin(), m.end(), wide.begin());
      out.addTerm(wide, c);
    }
    return out;
  }

  /// The longest chain of lets that use lets (a let of inputs only is depth 1).
  static constexpr int kMaxLetDepth = 500;

  struct Let {
    const Statement* st;
    enum class State { Pending, Active, Done } state = State::Pending;
    Polynomial value; ///< over the base variables
    int stage = -1;
    int depth = 1;
    bool used = false; ///< some output reaches it
  };

  Polynomial foldLet(size_t index, SourceLoc usedAt) {
    Let& let = lets_[index];
    if (let.state == Let::State::Done) return let.value;
    if (let.state == Let::State::Active) {
      std::string cycle = let.st->name;
      for (auto it = active_.rbegin(); it != active_.rend(); ++it) {
        cycle = lets_[*it].st->name + " -> " + cycle;
        if (*it == index) break;
      }
      (void)usedAt;
      fail(*let.st, let.st->loc, "E-let-cycle", fmt::format("let cycle: {}", cycle));
    }
    let.state = Let::State::Active;
    active_.push_back(index);
    Polynomial value = fold(*let.st, let.st->expr, baseVars_, Scope::Inputs);
    active_.pop_back();
    Let& done = lets_[index]; // reference stays valid: lets_ is not resized here
    if (done.depth > kMaxLetDepth)
      fail(*done.st, done.st->loc, "E-nesting",
           fmt::format("lets refer to lets more than {} levels deep", kMaxLetDepth));
    done.value = std::move(value);
    done.state = Let::State::Done;
    return done.value;
  }

  /// Lets that no output reaches are warned about and get no hardware (no stage).
  void markUsedLets() {
    std::vector<size_t> work;
    auto visit = [&](ExprId root) {
      std::vector<ExprId> stack{root};
      while (!stack.empty()) {
        const Expr& e = ast_.exprs[stack.back()];
        stack.pop_back();
        if (e.kind == Expr::Kind::Name) {
          auto it = letIndex_.find(e.name);
          if (it != letIndex_.end() && !lets_[it->second].used) {
            lets_[it->second].used = true;
            work.push_back(it->second);
          }
        }
        for (ExprId a : e.args)
          stack.push_back(a);
      }
    };
    for (const auto& st : ast_.statements)
      if (st.kind == Statement::Kind::Assign) visit(st.expr);
    while (!work.empty()) {
      size_t let = work.back();
      work.pop_back();
      visit(lets_[let].st->expr);
    }
    for (const auto& let : lets_)
      if (!let.used)
        law_.warnings.push_back(formatWarning(
            fileOf(*let.st), let.st->loc, "W-unused-let",
            fmt::format("let '{}' is not used by any output (it is left out of the design)",
                        let.st->name)));
  }

  /// A let stays a stage when it is affine and not a plain dyadic scaling of one input (which
  /// costs nothing to expand).
  void chooseStages() {
    if (inlineLets_) return;
    for (auto& let : lets_) {
      if (!let.used) continue;
      const Polynomial& v = let.value;
      if (v.degree() != 1) continue;
      bool simpleScaling = v.terms().size() == 1 && isDyadic(v.terms().begin()->second);
      if (simpleScaling) continue;
      let.stage = static_cast<int>(law_.stages.size());
      law_.stages.push_back({let.st->name, v, let.st->loc});
    }
  }

  void foldOutputs() {
    size_t numVars = baseVars_ + law_.stages.size();
    std::vector<bool> defined(law_.outputs.size(), false);
    for (const auto& st : ast_.statements) {
      if (st.kind != Statement::Kind::Assign) continue;
      auto it = outputIndex_.find(st.name);
      if (it == outputIndex_.end()) {
        if (inputIndex_.count(st.name) || letIndex_.count(st.name))
          fail(
              st, st.loc, "E-undeclared-output",
              fmt::format("'{}' is not an output; only declared outputs can be assigned", st.name));
        fail(st, st.loc, "E-undeclared-output",
             p_.portsFromFlags
                 ? fmt::format("equation for '{}', which --outputs does not name (add it: "
                               "--outputs \"{}=[lo,hi]\")",
                               st.name, st.name)
                 : fmt::format("assignment to undeclared output '{}' (declare it: output {} in "
                               "[lo, hi])",
                               st.name, st.name));
      }
      if (defined[it->second])
        fail(st, st.loc, "E-duplicate", fmt::format("output '{}' is assigned twice", st.name));
      defined[it->second] = true;
      LawOutput& out = law_.outputs[it->second];
      out.poly = fold(st, st.expr, numVars, Scope::Variables);
      out.text = st.text;
    }
    for (size_t i = 0; i < law_.outputs.size(); ++i) {
      if (defined[i]) continue;
      const Statement& decl = *outputStatement_[i];
      fail(decl, decl.loc, "E-undefined-output",
           p_.portsFromFlags
               ? fmt::format("--outputs names '{}', but the file has no equation for it", decl.name)
               : fmt::format("output '{}' is declared but never assigned", decl.name));
    }
    if (law_.outputs.empty())
      userError(p_.file.get(), {}, "E-undefined-output",
                "the law declares no output (a law needs 'output NAME in [lo, hi]' and "
                "'NAME = EXPR')");
  }

  /// The text of a polynomial for a function's name: "th", "2 th - 0.3", "x y + 1".
  static std::string polynomialText(const Polynomial& p, const std::vector<std::string>& names) {
    // A decimal where the value has one (0.3), else the exact fraction (1/3).
    auto number = [](const mpq_class& q) {
      mpz_class scale = 1;
      for (int digits = 0; digits <= 12; ++digits, scale *= 10) {
        mpq_class scaled = q * scale;
        if (scaled.get_den() != 1) continue;
        std::string text = scaled.get_num().get_str();
        if (digits == 0) return text;
        text.insert(0, static_cast<size_t>(std::max(0, digits + 1 - static_cast<int>(text.size()))),
                    '0');
        text.insert(text.size() - static_cast<size_t>(digits), ".");
        return text;
      }
      return exactText(q);
    };
    // The constant last: "2 th - 0.3".
    std::vector<std::pair<Monomial, mpq_class>> terms(p.terms().begin(), p.terms().end());
    std::stable_partition(terms.begin(), terms.end(),
                          [](const auto& t) { return degree(t.first) > 0; });
    std::string out;
    for (const auto& [m, c] : terms) {
      bool negative = c < 0;
      mpq_class mag = abs(c);
      std::string mono = degree(m) == 0 ? "" : monomialName(m, names);
      std::string term = mono.empty() ? number(mag) : mag == 1 ? mono : number(mag) + " " + mono;
      if (out.empty())
        out = negative ? "-" + term : term;
      else
        out += (negative ? " - " : " + ") + term;
    }
    return out;
  }

  /// Merges equal calls (same function of the same argument), drops those no output reaches,
  /// and renumbers every polynomial onto inputs, functions, stages.
  void finishFunctions() {
    size_t numCalls = calls_.size();
    if (numCalls == 0) return;
    std::vector<bool> needed(numCalls, false);
    auto mark = [&](const Polynomial& p) {
      for (const auto& [m, c] : p.terms())
        for (size_t j = 0; j < numCalls; ++j)
          if (m[numInputs_ + j]) needed[j] = true;
    };
    for (const auto& out : law_.outputs)
      mark(out.poly);
    for (const auto& stage : law_.stages)
      mark(stage.affine);
    for (auto it = callOrder_.rbegin(); it != callOrder_.rend(); ++it) // users before uses
      if (needed[*it]) mark(calls_[*it].argument);
    // Canonical functions in post-order, so each argument's own functions are numbered first.
    std::vector<size_t> canonical(numCalls, SIZE_MAX);
    std::map<std::string, size_t> byKey;
    std::vector<size_t> kept;
    for (size_t slot : callOrder_) {
      if (!needed[slot]) continue;
      Polynomial arg = remap(calls_[slot].argument, canonical, numCalls);
      std::string key = std::string(functionName(calls_[slot].function)) + "|";
      for (const auto& [m, c] : arg.terms())
        key += fmt::format("{}:{};", fmt::join(m, ","), c.get_str());
      if (auto found = byKey.find(key); found != byKey.end()) {
        canonical[slot] = found->second;
        continue;
      }
      canonical[slot] = kept.size();
      byKey[key] = kept.size();
      kept.push_back(slot);
    }
    // Names need the final variable list: inputs, then the functions in order.
    std::vector<std::string> names, idents;
    for (const auto& in : law_.inputs)
      names.push_back(in.name), idents.push_back(in.name);
    for (size_t j = 0; j < kept.size(); ++j) {
      const CallUse& use = calls_[kept[j]];
      FunctionUse f;
      f.function = use.function;
      f.argument = remap(use.argument, canonical, kept.size());
      f.loc = use.loc;
      f.file = use.file;
      // Names see the functions numbered so far (an argument uses earlier ones only).
      std::vector<std::string> argNames = names, argIdents = idents;
      argNames.resize(numInputs_ + kept.size(), "?");
      argIdents.resize(numInputs_ + kept.size(), "f");
      f.name =
          fmt::format("{}({})", functionName(f.function), polynomialText(f.argument, argNames));
      std::string ident = functionName(f.function);
      for (size_t v = 0; v < numInputs_ + j; ++v)
        for (const auto& [m, c] : f.argument.terms())
          if (m[v]) {
            ident += "_" + argIdents[v];
            break;
          }
      // Unique, so reports and hardware names tell sin(th) from sin(2 th).
      std::string base = ident;
      for (int k = 2; std::find(idents.begin(), idents.end(), ident) != idents.end(); ++k)
        ident = fmt::format("{}_{}", base, k);
      f.ident = ident;
      names.push_back(f.name);
      idents.push_back(f.ident);
      law_.functions.push_back(std::move(f));
    }
    for (auto& stage : law_.stages)
      stage.affine = remap(stage.affine, canonical, kept.size());
    for (auto& out : law_.outputs)
      out.poly = remap(out.poly, canonical, kept.size());
  }

  /// A polynomial over (inputs, call slots, stages) renumbered onto (inputs, the first
  /// `numFunctions` canonical functions, stages).
  Polynomial remap(const Polynomial& p, const std::vector<size_t>& canonical,
                   size_t numFunctions) const {
    size_t extra = p.numVars() - baseVars_;
    size_t newVars = numInputs_ + numFunctions + extra;
    Polynomial out(newVars);
    for (const auto& [m, c] : p.terms()) {
      Monomial w(newVars, 0);
      for (size_t v = 0; v < m.size(); ++v) {
        if (!m[v]) continue;
        size_t to;
        if (v < numInputs_)
          to = v;
        else if (v < baseVars_) {
          size_t k = canonical[v - numInputs_];
          SHIFTLAW_ASSERT(k != SIZE_MAX, "a polynomial uses a call that was not numbered");
          to = numInputs_ + k;
        } else
          to = numInputs_ + numFunctions + (v - baseVars_);
        w[to] = static_cast<uint16_t>(w[to] + m[v]);
      }
      out.addTerm(w, c);
    }
    return out;
  }

  struct CallUse {
    MathFunction function = MathFunction::Sin;
    Polynomial argument; ///< over the base variables (inputs, call slots)
    const SourceFile* file = nullptr;
    SourceLoc loc;
    bool folded = false;
  };

  const ParsedLaw& p_;
  const LawAst& ast_;
  bool inlineLets_;
  LawLimits limits_;
  Law law_;
  size_t numInputs_ = 0;
  size_t baseVars_ = 0; ///< inputs and call slots: the space lets and arguments are folded over
  std::map<ExprId, size_t> callSlot_;
  std::vector<CallUse> calls_;
  std::vector<size_t> callOrder_; ///< call slots in the order their folding finished
  std::map<std::string, size_t> inputIndex_, outputIndex_, letIndex_;
  std::vector<const Statement*> outputStatement_;
  std::vector<Let> lets_;
  std::vector<size_t> active_;
};

} // namespace

Law analyzeLaw(const ParsedLaw& parsed, bool inlineLets, LawLimits limits) {
  return Analyzer(parsed, inlineLets, limits).run();
}

} // namespace shiftlaw
