#include "trainer/sindy/library.h"

#include "compiler/frontend/diagnostics.h"

#include <fmt/format.h>

#include <cmath>
#include <functional>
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
        if (interaction || distinct <= 1) lib.features_.push_back({e, featureName(e, inputs)});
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
    lib.features_.push_back({e, featureName(e, inputs)});
  }
  if (lib.features_.empty()) userError(nullptr, {}, "E-usage", "--library terms: no terms");
  return lib;
}

Library Library::parse(const std::vector<std::string>& inputs, const std::string& spec) {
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
  userError(
      nullptr, {}, "E-usage",
      fmt::format("--library '{}': expected poly:D, poly:D:nointeraction or terms:LIST", spec));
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
    bool identity = false;
    for (auto [c, s] : pairs)
      identity |= features_[f].exponents[c] >= 2;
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
    Eigen::VectorXd col = Eigen::VectorXd::Ones(x.rows());
    for (size_t i = 0; i < inputs_.size(); ++i)
      for (int p = 0; p < features_[f].exponents[i]; ++p)
        col = col.cwiseProduct(x.col(static_cast<long>(i)));
    theta.col(static_cast<long>(f)) = col;
  }
  return theta;
}

} // namespace shiftlaw::sindy
