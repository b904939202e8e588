#include "trainer/sindy/library.h"

#include "runtime/math_function.h"
#include "support/diagnostics.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <sstream>

namespace shiftlaw::sindy {

std::string featureName(const std::vector<int>& e, const std::vector<std::string>& inputs) {
  std::string name;
  for (size_t i = 0; i < e.size(); ++i) {
    if (e[i] == 0) continue;
    if (!name.empty()) name += " ";
    name += inputs[i];
    if (e[i] > 1) name += fmt::format("^{}", e[i]);
  }
  return name.empty() ? "1" : name;
}

Library Library::polynomial(const std::vector<std::string>& inputs, int degree, bool interaction,
                            bool bias) {
  if (degree < 1 || degree > 12)
    userError(nullptr, {}, "E-usage", fmt::format("library degree {} (expected 1..12)", degree));
  Library lib;
  lib.inputs_ = inputs;
  int n = static_cast<int>(inputs.size());
  for (int k = bias ? 0 : 1; k <= degree; ++k) {
    // combinations_with_replacement(range(n), k), in lexicographic order.
    std::vector<int> combo(static_cast<size_t>(k), 0);
    std::function<void(int, int)> rec = [&](int pos, int start) {
      if (pos == k) {
        std::vector<int> e(static_cast<size_t>(n), 0);
        for (int v : combo)
          ++e[static_cast<size_t>(v)];
        int distinct = 0;
        for (int x : e)
          distinct += x > 0;
        if (interaction || distinct <= 1)
          lib.features_.push_back(Feature::ofMonomial(e, featureName(e, inputs)));
        return;
      }
      for (int v = start; v < n; ++v) {
        combo[static_cast<size_t>(pos)] = v;
        rec(pos + 1, v);
      }
    };
    rec(0, 0);
  }
  return lib;
}

namespace {

/// Splits at `sep` outside parentheses: "sin(2*x)*y" at '*' is {"sin(2*x)", "y"}.
std::vector<std::string> splitTopLevel(const std::string& text, char sep) {
  std::vector<std::string> out{""};
  int depth = 0;
  for (char c : text) {
    depth += c == '(' ? 1 : c == ')' ? -1 : 0;
    if (c == sep && depth == 0)
      out.emplace_back();
    else
      out.back() += c;
  }
  return out;
}

std::string trimmed(std::string s) {
  s.erase(0, s.find_first_not_of(' '));
  s.erase(s.find_last_not_of(' ') + 1);
  return s;
}

std::string numberText(double v) {
  return fmt::format("{}", v);
}

} // namespace

size_t Library::functionIndex(const FunctionVar& f) {
  for (size_t k = 0; k < functions_.size(); ++k)
    if (functions_[k] == f) return inputs_.size() + k;
  functions_.push_back(f);
  return inputs_.size() + functions_.size() - 1;
}

std::vector<std::string> Library::lawNames() const {
  std::vector<std::string> out = inputs_;
  for (const auto& f : functions_)
    out.push_back(f.lawText);
  return out;
}

Library Library::terms(const std::vector<std::string>& inputs, const std::string& list) {
  Library lib;
  lib.inputs_ = inputs;
  auto inputIndex = [&](const std::string& name, const std::string& term) {
    auto it = std::find(inputs.begin(), inputs.end(), name);
    if (it == inputs.end())
      userError(nullptr, {}, "E-usage",
                fmt::format("--library terms: '{}' in '{}' is not an input ({})", name, term,
                            fmt::join(inputs, ", ")));
    return static_cast<size_t>(it - inputs.begin());
  };
  // Each term as (variable, power) factors; exponent vectors are sized once every function
  // the list uses is known.
  std::vector<std::vector<std::pair<size_t, int>>> parsed;
  std::vector<std::string> written;
  for (std::string term : splitTopLevel(list, ',')) {
    term = trimmed(term);
    std::vector<std::pair<size_t, int>> factors;
    bool any = false;
    for (std::string factor : splitTopLevel(term, '*')) {
      factor = trimmed(factor);
      if (factor == "1") {
        any = true;
        continue;
      }
      int power = 1;
      if (auto caret = factor.rfind('^');
          caret != std::string::npos && factor.find(')', caret) == std::string::npos) {
        try {
          size_t used = 0;
          power = std::stoi(factor.substr(caret + 1), &used);
          if (used != factor.size() - caret - 1 || power < 1 || power > 12) throw 0;
        } catch (...) {
          userError(nullptr, {}, "E-usage",
                    fmt::format("--library terms: bad power in '{}'", factor));
        }
        factor = trimmed(factor.substr(0, caret));
      }
      size_t var;
      if (auto open = factor.find('('); open != std::string::npos) {
        // sin(x), cos(2*x), tanh(0.5 x): a function of k times one input.
        std::string fn = factor.substr(0, open);
        if (!functionByName(fn))
          userError(nullptr, {}, "E-usage",
                    fmt::format("--library terms: '{}' is not one of {}", fn, functionNameList()));
        if (factor.back() != ')')
          userError(nullptr, {}, "E-usage",
                    fmt::format("--library terms: '{}' does not end with ')'", factor));
        std::string arg = trimmed(factor.substr(open + 1, factor.size() - open - 2));
        double scale = 1;
        size_t cut = arg.find_first_of("* ");
        if (cut != std::string::npos) {
          try {
            size_t used = 0;
            scale = std::stod(arg.substr(0, cut), &used);
            if (used != cut || !std::isfinite(scale) || scale == 0) throw 0;
          } catch (...) {
            userError(nullptr, {}, "E-usage",
                      fmt::format("--library terms: expected {}(k*input) in '{}'", fn, factor));
          }
          arg = trimmed(arg.substr(cut + 1));
          if (!arg.empty() && arg[0] == '*') arg = trimmed(arg.substr(1));
        }
        size_t in = inputIndex(arg, term);
        std::string k = numberText(scale);
        FunctionVar f{fn, in, scale,
                      scale == 1 ? fmt::format("{}({})", fn, inputs[in])
                                 : fmt::format("{}({} {})", fn, k, inputs[in]),
                      scale == 1 ? fmt::format("{}({})", fn, inputs[in])
                                 : fmt::format("{}({}*{})", fn, k, inputs[in])};
        var = lib.functionIndex(f);
      } else {
        var = inputIndex(factor, term);
      }
      factors.push_back({var, power});
      any = true;
    }
    if (!any) userError(nullptr, {}, "E-usage", "--library terms: an empty term");
    parsed.push_back(std::move(factors));
    written.push_back(term);
  }
  std::set<std::vector<int>> seen;
  std::vector<std::string> names = inputs;
  for (const auto& f : lib.functions_)
    names.push_back(f.name);
  for (size_t t = 0; t < parsed.size(); ++t) {
    std::vector<int> e(lib.numVars(), 0);
    for (auto [var, power] : parsed[t])
      e[var] += power;
    if (!seen.insert(e).second)
      userError(nullptr, {}, "E-usage",
                fmt::format("--library terms: '{}' is listed twice", written[t]));
    lib.features_.push_back(Feature::ofMonomial(e, featureName(e, names)));
  }
  if (lib.features_.empty()) userError(nullptr, {}, "E-usage", "--library terms: no terms");
  return lib;
}

Library Library::fourier(const std::vector<std::string>& inputs, int frequencies) {
  Library lib;
  lib.inputs_ = inputs;
  for (int k = 1; k <= frequencies; ++k)
    for (size_t i = 0; i < inputs.size(); ++i)
      for (const char* fn : {functionName(MathFunction::Sin), functionName(MathFunction::Cos)})
        lib.functions_.push_back({fn, i, static_cast<double>(k),
                                  fmt::format("{}({} {})", fn, k, inputs[i]),
                                  k == 1 ? fmt::format("{}({})", fn, inputs[i])
                                         : fmt::format("{}({}*{})", fn, k, inputs[i])});
  for (size_t f = 0; f < lib.functions_.size(); ++f) {
    std::vector<int> e(lib.numVars(), 0);
    e[inputs.size() + f] = 1;
    lib.features_.push_back(Feature::ofMonomial(e, lib.functions_[f].name));
  }
  return lib;
}

namespace {

/// A polynomial under construction: exponents -> coefficient.
using Poly = std::map<std::vector<int>, double>;

Poly times(const Poly& a, const Poly& b) {
  Poly out;
  for (const auto& [ea, ca] : a)
    for (const auto& [eb, cb] : b) {
      std::vector<int> e = ea;
      for (size_t i = 0; i < e.size(); ++i)
        e[i] += eb[i];
      out[e] += ca * cb;
    }
  return out;
}

Poly plus(Poly a, const Poly& b, double scale = 1) {
  for (const auto& [e, c] : b)
    a[e] += scale * c;
  return a;
}

Poly atom(size_t inputs, long which) { // 1 (which < 0) or x_which
  std::vector<int> e(inputs, 0);
  if (which >= 0) e[static_cast<size_t>(which)] = 1;
  return {{e, 1.0}};
}

Feature ofPoly(const Poly& p, std::string name) {
  Feature f;
  f.name = std::move(name);
  for (const auto& [e, c] : p)
    if (c != 0) f.terms.push_back({c, e});
  if (f.monomial()) f.exponents = f.terms[0].exponents;
  return f;
}

int parseCount(const std::string& spec, const std::string& text, int lo, int hi) {
  try {
    size_t used = 0;
    int v = std::stoi(text, &used);
    if (used == text.size() && v >= lo && v <= hi) return v;
  } catch (...) {
  }
  userError(nullptr, {}, "E-usage",
            fmt::format("--library '{}': expected a number in {}..{}", spec, lo, hi));
}

} // namespace

Feature Feature::ofMonomial(std::vector<int> exponents, std::string name) {
  Feature f;
  f.terms.push_back({1.0, exponents});
  f.exponents = std::move(exponents);
  f.name = std::move(name);
  return f;
}

Library Library::angles(const std::vector<std::string>& inputs, int frequencies) {
  Library lib;
  lib.inputs_ = inputs;
  auto pairs = lib.trigPairs();
  if (pairs.empty())
    userError(nullptr, {}, "E-usage",
              fmt::format("--library angles: needs a (cos_X, sin_X) input pair (inputs: {})",
                          fmt::join(inputs, ", ")));
  size_t n = inputs.size();
  std::vector<Poly> cosK(pairs.size()), sinK(pairs.size());
  for (size_t p = 0; p < pairs.size(); ++p) // k = 0: cos 0 = 1, sin 0 = 0
    cosK[p] = atom(n, -1), sinK[p] = {};
  for (int k = 1; k <= frequencies; ++k)
    for (size_t p = 0; p < pairs.size(); ++p) {
      auto [c, s] = pairs[p];
      Poly cx = atom(n, static_cast<long>(c)), sx = atom(n, static_cast<long>(s));
      // cos(kX) = cos((k-1)X) c - sin((k-1)X) s; sin(kX) = sin((k-1)X) c + cos((k-1)X) s
      Poly nextCos = plus(times(cosK[p], cx), times(sinK[p], sx), -1);
      Poly nextSin = plus(times(sinK[p], cx), times(cosK[p], sx));
      cosK[p] = nextCos, sinK[p] = nextSin;
      std::string angle = inputs[c].substr(3);
      if (!angle.empty() && angle[0] == '_') angle = angle.substr(1);
      if (angle.empty()) angle = "x";
      lib.features_.push_back(ofPoly(sinK[p], fmt::format("sin({} {})", k, angle)));
      lib.features_.push_back(ofPoly(cosK[p], fmt::format("cos({} {})", k, angle)));
    }
  return lib;
}

Library Library::hardware(const std::vector<std::string>& inputs, int depth) {
  Library lib;
  lib.inputs_ = inputs;
  size_t n = inputs.size();
  struct Named {
    Poly p;
    std::string name;
  };
  std::vector<Named> atoms{{atom(n, -1), "1"}};
  for (size_t i = 0; i < n; ++i)
    atoms.push_back({atom(n, static_cast<long>(i)), inputs[i]});
  std::set<Poly> seen;
  std::vector<Named> previous = atoms; // what A ranges over at this depth
  for (int d = 1; d <= depth; ++d) {
    std::vector<Named> level;
    for (size_t a = 0; a < previous.size(); ++a)
      for (size_t b = d == 1 ? a : 0; b < atoms.size(); ++b)
        for (size_t c = 1; c < atoms.size(); ++c)
          for (const Named& dd : atoms) {
            const Named& av = previous[a];
            const Named& bv = atoms[b];
            Poly p = plus(times(plus(av.p, bv.p), atoms[c].p), dd.p);
            std::erase_if(p, [](const auto& kv) { return kv.second == 0; });
            if (p.empty() || !seen.insert(p).second) continue;
            std::string left = d == 1 ? av.name : "(" + av.name + ")";
            level.push_back(
                {p, fmt::format("({} + {})*{} + {}", left, bv.name, atoms[c].name, dd.name)});
          }
    for (const Named& f : level)
      lib.features_.push_back(ofPoly(f.p, f.name));
    if (lib.features_.size() > 5000)
      userError(nullptr, {}, "E-usage",
                fmt::format("--library hw:{}: over 5000 features; use a smaller depth", depth));
    previous = std::move(level);
  }
  return lib;
}

Library Library::concat(const Library& a, const Library& b) {
  Library lib = a;
  // b's functions join a's (each once); every exponent vector then spans all of them.
  std::vector<size_t> mapB;
  for (size_t i = 0; i < b.inputs_.size(); ++i)
    mapB.push_back(i);
  for (const auto& f : b.functions_)
    mapB.push_back(lib.functionIndex(f));
  auto widen = [&](Feature f, const std::vector<size_t>* map) {
    for (Term& t : f.terms) {
      std::vector<int> e(lib.numVars(), 0);
      for (size_t v = 0; v < t.exponents.size(); ++v)
        e[map ? (*map)[v] : v] += t.exponents[v];
      t.exponents = e;
    }
    if (f.monomial()) f.exponents = f.terms[0].exponents;
    return f;
  };
  lib.features_.clear();
  std::set<std::vector<std::pair<std::vector<int>, double>>> seen;
  auto key = [](const Feature& f) {
    std::vector<std::pair<std::vector<int>, double>> k;
    for (const Term& t : f.terms)
      k.push_back({t.exponents, t.coefficient});
    std::sort(k.begin(), k.end());
    return k;
  };
  for (const Feature& f : a.features_) {
    Feature w = widen(f, nullptr);
    if (seen.insert(key(w)).second) lib.features_.push_back(w);
  }
  for (const Feature& f : b.features_) {
    Feature w = widen(f, &mapB);
    if (seen.insert(key(w)).second) lib.features_.push_back(w);
  }
  return lib;
}

Library Library::parse(const std::vector<std::string>& inputs, const std::string& spec) {
  if (auto plus = spec.find('+'); plus != std::string::npos && spec.rfind("terms:", 0) != 0)
    return concat(parse(inputs, spec.substr(0, plus)), parse(inputs, spec.substr(plus + 1)));
  if (spec.rfind("fourier:", 0) == 0)
    return fourier(inputs, parseCount(spec, spec.substr(8), 1, 12));
  if (spec.rfind("angles:", 0) == 0) return angles(inputs, parseCount(spec, spec.substr(7), 1, 12));
  if (spec.rfind("hw:", 0) == 0) return hardware(inputs, parseCount(spec, spec.substr(3), 1, 3));
  if (spec.rfind("poly:", 0) == 0) {
    std::string rest = spec.substr(5);
    bool interaction = true;
    if (auto colon = rest.find(':'); colon != std::string::npos) {
      if (rest.substr(colon + 1) != "nointeraction")
        userError(nullptr, {}, "E-usage", fmt::format("--library '{}': unknown option", spec));
      interaction = false;
      rest = rest.substr(0, colon);
    }
    try {
      size_t used = 0;
      int d = std::stoi(rest, &used);
      if (used != rest.size()) throw 0;
      return polynomial(inputs, d, interaction);
    } catch (const UserError&) {
      throw;
    } catch (...) {
      userError(nullptr, {}, "E-usage", fmt::format("--library '{}': expected poly:DEGREE", spec));
    }
  }
  if (spec.rfind("terms:", 0) == 0) return terms(inputs, spec.substr(6));
  userError(nullptr, {}, "E-usage",
            fmt::format("--library '{}': expected poly:D, poly:D:nointeraction, terms:LIST, "
                        "fourier:K, angles:K or hw:D (several joined by +)",
                        spec));
}

std::vector<std::string> Library::names() const {
  std::vector<std::string> out;
  for (const auto& f : features_)
    out.push_back(f.name);
  return out;
}

std::vector<std::pair<size_t, size_t>> Library::trigPairs() const {
  std::vector<std::pair<size_t, size_t>> pairs;
  for (size_t c = 0; c < inputs_.size(); ++c) {
    if (inputs_[c].rfind("cos", 0) != 0) continue;
    std::string partner = "sin" + inputs_[c].substr(3);
    for (size_t s = 0; s < inputs_.size(); ++s)
      if (inputs_[s] == partner) pairs.push_back({c, s});
  }
  return pairs;
}

Library Library::withoutRedundant(const Eigen::MatrixXd& x, double tol) const {
  Library kept;
  kept.inputs_ = inputs_;
  kept.functions_ = functions_;
  auto pairs = trigPairs();
  Eigen::MatrixXd theta = evaluate(x);
  Eigen::MatrixXd basis(theta.rows(), 0); // orthonormal columns of the kept features
  for (size_t f = 0; f < features_.size(); ++f) {
    bool identity = false; // (for monomials; other features go by the numerical test)
    for (auto [c, s] : pairs)
      identity |= features_[f].monomial() && features_[f].exponents[c] >= 2;
    if (identity) continue;
    Eigen::VectorXd col = theta.col(static_cast<long>(f));
    double norm = col.norm();
    if (norm == 0) continue;
    Eigen::VectorXd r = col;
    for (int pass = 0; pass < 2; ++pass) // twice: classical Gram-Schmidt loses orthogonality
      r -= basis * (basis.transpose() * r);
    if (r.norm() <= tol * norm) continue;
    basis.conservativeResize(Eigen::NoChange, basis.cols() + 1);
    basis.col(basis.cols() - 1) = r / r.norm();
    kept.features_.push_back(features_[f]);
  }
  return kept;
}

Eigen::MatrixXd Library::variables(const Eigen::MatrixXd& x) const {
  Eigen::MatrixXd v(x.rows(), static_cast<long>(numVars()));
  v.leftCols(x.cols()) = x;
  for (size_t k = 0; k < functions_.size(); ++k) {
    const FunctionVar& f = functions_[k];
    Eigen::ArrayXd arg = f.scale * x.col(static_cast<long>(f.input)).array();
    // Eigen's own (vectorised) sin, cos and tanh: the fits are computed with them.
    Eigen::ArrayXd value;
    switch (*functionByName(f.function)) {
    case MathFunction::Sin:
      value = arg.sin();
      break;
    case MathFunction::Cos:
      value = arg.cos();
      break;
    case MathFunction::Tanh:
      value = arg.tanh();
      break;
    }
    v.col(static_cast<long>(inputs_.size() + k)) = value.matrix();
  }
  return v;
}

Eigen::MatrixXd Library::evaluate(const Eigen::MatrixXd& x) const {
  Eigen::MatrixXd vars = functions_.empty() ? x : variables(x);
  Eigen::MatrixXd theta(x.rows(), static_cast<long>(features_.size()));
  for (size_t f = 0; f < features_.size(); ++f) {
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(x.rows());
    for (const Term& t : features_[f].terms) {
      Eigen::VectorXd col = Eigen::VectorXd::Ones(x.rows());
      for (size_t i = 0; i < numVars(); ++i)
        for (int p = 0; p < t.exponents[i]; ++p)
          col = col.cwiseProduct(vars.col(static_cast<long>(i)));
      sum += features_[f].monomial() ? col : t.coefficient * col;
    }
    theta.col(static_cast<long>(f)) = sum;
  }
  return theta;
}

std::vector<Term> expand(const Library& library, const Eigen::VectorXd& coef) {
  Poly p;
  for (size_t f = 0; f < library.size(); ++f) {
    double c = coef(static_cast<long>(f));
    if (c == 0) continue;
    for (const Term& t : library.features()[f].terms)
      p[t.exponents] += c * t.coefficient;
  }
  std::vector<Term> out;
  for (const auto& [e, c] : p)
    if (c != 0) out.push_back({c, e});
  return out;
}

} // namespace shiftlaw::sindy
