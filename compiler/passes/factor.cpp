// factor: multivariate Horner forms and their multiply counts (compiler/passes/factor.h).
#include "compiler/passes/factor.h"

#include <algorithm>
#include <functional>
#include <map>
#include <optional>

namespace shiftlaw::passes {

namespace {

void collectMonomials(const Factored& f, std::set<Monomial>& out) {
  for (const auto& [m, c] : f.terms)
    if (degree(m) >= 2) out.insert(m);
  for (const auto& s : f.steps)
    collectMonomials(*s.inner, out);
}

int hornerSteps(const Factored& f) {
  int n = 0;
  for (const auto& s : f.steps) {
    bool constant =
        s.inner->steps.empty() && std::all_of(s.inner->terms.begin(), s.inner->terms.end(),
                                              [](const auto& t) { return degree(t.first) == 0; });
    n += (constant ? 0 : 1) + hornerSteps(*s.inner);
  }
  return n;
}

size_t bestVariable(const Polynomial& p, int& count) {
  size_t best = 0;
  count = 0;
  for (size_t v = 0; v < p.numVars(); ++v) {
    int c = 0;
    for (const auto& [m, coeff] : p.terms())
      if (m[v] > 0 && degree(m) >= 2) ++c;
    if (c > count) count = c, best = v;
  }
  return best;
}

/// Greedy from a given first variable (or the greedy choice when `first` is npos).
std::unique_ptr<Factored> greedy(Polynomial p, size_t first) {
  auto f = std::make_unique<Factored>();
  bool useFirst = first != static_cast<size_t>(-1);
  while (true) {
    int count = 0;
    size_t v = bestVariable(p, count);
    if (useFirst) {
      v = first;
      useFirst = false;
      count = 0;
      for (const auto& [m, c] : p.terms())
        if (m[v] > 0 && degree(m) >= 2) ++count;
    }
    if (count < 2) break;
    Polynomial quotient(p.numVars()), rest(p.numVars());
    for (const auto& [m, c] : p.terms()) {
      if (m[v] > 0 && degree(m) >= 2) {
        Monomial q = m;
        --q[v];
        quotient.addTerm(q, c);
      } else {
        rest.addTerm(m, c);
      }
    }
    f->steps.push_back({v, greedy(quotient, static_cast<size_t>(-1))});
    p = rest;
  }
  for (const auto& [m, c] : p.terms())
    f->terms.push_back({m, c});
  return f;
}

} // namespace

Monomial lowerHalf(const Monomial& m) {
  Monomial half(m.size(), 0);
  int want = degree(m) / 2;
  for (size_t k = 0; k < m.size() && want > 0; ++k) {
    int take = std::min<int>(m[k], want);
    half[k] = static_cast<uint16_t>(take);
    want -= take;
  }
  return half;
}

int productDagSize(const std::set<Monomial>& monomials, size_t numVars) {
  // Mirrors build-dataflow: degree-1 products exist; each monomial from the cheapest split into
  // two existing factors, else the half split, recursively; memoised.
  std::map<Monomial, int> built; // monomial -> depth
  for (size_t v = 0; v < numVars; ++v) {
    Monomial m(numVars, 0);
    m[v] = 1;
    built[m] = 0;
  }
  int muls = 0;
  std::function<void(const Monomial&)> build = [&](const Monomial& m) {
    if (built.count(m) || degree(m) == 0) return;
    auto depthOf = [&](const Monomial& f) {
      auto it = built.find(f);
      return it == built.end() ? -1 : it->second;
    };
    std::optional<std::pair<Monomial, Monomial>> best = bestExistingSplit(m, depthOf);
    if (!best) {
      Monomial half = lowerHalf(m), rest = quotient(m, half);
      build(half);
      build(rest);
      best = {half, rest};
    }
    built[m] = std::max(built[best->first], built[best->second]) + 1;
    ++muls;
  };
  // In graded order, as build-dataflow meets them.
  std::vector<Monomial> sorted(monomials.begin(), monomials.end());
  std::sort(sorted.begin(), sorted.end(), MonomialOrder{});
  for (const auto& m : sorted)
    build(m);
  return muls;
}

int countMultiplies(const std::vector<const Factored*>& outputs, size_t numVars) {
  std::set<Monomial> monomials;
  int steps = 0;
  for (const Factored* f : outputs) {
    collectMonomials(*f, monomials);
    steps += hornerSteps(*f);
  }
  return steps + productDagSize(monomials, numVars);
}

std::set<Monomial> flatMonomials(const std::vector<const Factored*>& outputs) {
  std::set<Monomial> monomials;
  for (const Factored* f : outputs)
    collectMonomials(*f, monomials);
  return monomials;
}

int multiplyDepth(const Factored& f) {
  int depth = 0;
  for (const auto& [m, c] : f.terms)
    depth = std::max(depth, degree(m) >= 2 ? 1 : 0);
  for (const auto& s : f.steps)
    depth = std::max(depth, 1 + multiplyDepth(*s.inner));
  return depth;
}

std::unique_ptr<Factored> factorFlat(const Polynomial& p) {
  auto f = std::make_unique<Factored>();
  for (const auto& [m, c] : p.terms())
    f->terms.push_back({m, c});
  return f;
}

std::unique_ptr<Factored> factorHorner(const Polynomial& p) {
  std::unique_ptr<Factored> best = greedy(p, static_cast<size_t>(-1));
  // Each restart costs a full greedy factoring: beyond a few thousand terms (where one
  // multiply more or less no longer decides anything) the greedy choice alone is kept.
  if (p.terms().size() > kHornerRestartTerms) return best;
  int bestCost = countMultiplies({best.get()}, p.numVars());
  for (size_t v = 0; v < p.numVars(); ++v) {
    std::unique_ptr<Factored> f = greedy(p, v);
    int cost = countMultiplies({f.get()}, p.numVars());
    if (cost < bestCost || (cost == bestCost && multiplyDepth(*f) < multiplyDepth(*best))) {
      best = std::move(f);
      bestCost = cost;
    }
  }
  return best;
}

} // namespace shiftlaw::passes
