#include "trainer/sindy/library.h"

#include "support/diagnostics.h"

#include <fmt/format.h>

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

Library Library::terms(const std::vector<std::string>& inputs, const std::string& list) {
  Library lib;
  lib.inputs_ = inputs;
  std::stringstream s(list);
  std::string term;
  std::set<std::vector<int>> seen;
  while (std::getline(s, term, ',')) {
    std::vector<int> e(inputs.size(), 0);
    std::stringstream t(term);
    std::string factor;
    bool any = false;
    while (std::getline(t, factor, '*')) {
      factor.erase(0, factor.find_first_not_of(' '));
      factor.erase(factor.find_last_not_of(' ') + 1);
      if (factor == "1") {
        any = true;
        continue;
      }
      int power = 1;
      if (auto caret = factor.find('^'); caret != std::string::npos) {
        try {
          size_t used = 0;
          power = std::stoi(factor.substr(caret + 1), &used);
          if (used != factor.size() - caret - 1 || power < 1 || power > 12) throw 0;
        } catch (...) {
          userError(nullptr, {}, "E-usage",
                    fmt::format("--library terms: bad power in '{}'", factor));
        }
        factor = factor.substr(0, caret);
      }
      auto it = std::find(inputs.begin(), inputs.end(), factor);
      if (it == inputs.end())
        userError(nullptr, {}, "E-usage",
                  fmt::format("--library terms: '{}' is not an input ({})", factor,
                              fmt::join(inputs, ", ")));
      e[static_cast<size_t>(it - inputs.begin())] += power;
      any = true;
    }
    if (!any) userError(nullptr, {}, "E-usage", "--library terms: an empty term");
    if (!seen.insert(e).second)
      userError(nullptr, {}, "E-usage", fmt::format("--library terms: '{}' is listed twice", term));
    lib.features_.push_back(Feature::ofMonomial(e, featureName(e, inputs)));
  }
  if (lib.features_.empty()) userError(nullptr, {}, "E-usage", "--library terms: no terms");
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

Library Library::fourier(const std::vector<std::string>& inputs, int frequencies) {
  Library lib;
  lib.inputs_ = inputs;
  auto pairs = lib.trigPairs();
  if (pairs.empty())
    userError(nullptr, {}, "E-usage",
              fmt::format("--library fourier: needs a (cos_X, sin_X) input pair (inputs: {})",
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
  std::set<std::vector<std::pair<std::vector<int>, double>>> seen;
  auto key = [](const Feature& f) {
    std::vector<std::pair<std::vector<int>, double>> k;
    for (const Term& t : f.terms)
      k.push_back({t.exponents, t.coefficient});
    std::sort(k.begin(), k.end());
    return k;
  };
  for (const Feature& f : a.features_)
    seen.insert(key(f));
  for (const Feature& f : b.features_)
    if (seen.insert(key(f)).second) lib.features_.push_back(f);
  return lib;
}

Library Library::parse(const std::vector<std::string>& inputs, const std::string& spec) {
  if (auto plus = spec.find('+'); plus != std::string::npos && spec.rfind("terms:", 0) != 0)
    return concat(parse(inputs, spec.substr(0, plus)), parse(inputs, spec.substr(plus + 1)));
  if (spec.rfind("fourier:", 0) == 0)
    return fourier(inputs, parseCount(spec, spec.substr(8), 1, 12));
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
                        "fourier:K or hw:D (several joined by +)",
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

Eigen::MatrixXd Library::evaluate(const Eigen::MatrixXd& x) const {
  Eigen::MatrixXd theta(x.rows(), static_cast<long>(features_.size()));
  for (size_t f = 0; f < features_.size(); ++f) {
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(x.rows());
    for (const Term& t : features_[f].terms) {
      Eigen::VectorXd col = Eigen::VectorXd::Ones(x.rows());
      for (size_t i = 0; i < inputs_.size(); ++i)
        for (int p = 0; p < t.exponents[i]; ++p)
          col = col.cwiseProduct(x.col(static_cast<long>(i)));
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
