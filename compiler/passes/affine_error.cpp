#include "compiler/passes/affine_error.h"

#include "compiler/passes/interval.h"

#include <algorithm>
#include <array>

namespace shiftlaw::passes {

using namespace interval;

RealInterval AffineError::range(const SymbolBits* bits) const {
  RealInterval r = rest;
  // The low bits of a value with known patterns, by value (a few; more are taken as free):
  // their coefficients, summed below over each pattern the value's bits can take.
  struct Group {
    uint32_t value;
    std::array<RealInterval, SymbolBits::kPatternBits> coeffs;
  };
  std::array<Group, 4> groups;
  size_t numGroups = 0;
  for (const Term& t : terms) {
    if (bits && t.symbol < bits->of.size() && bits->of[t.symbol].patterned) {
      const SymbolBits::Bit& b = bits->of[t.symbol];
      size_t g = 0;
      while (g < numGroups && groups[g].value != b.value)
        ++g;
      if (g == numGroups && numGroups < groups.size()) {
        groups[g].value = b.value;
        groups[g].coeffs.fill({0, 0});
        ++numGroups;
      }
      if (g < numGroups) {
        RealInterval& c = groups[g].coeffs[static_cast<size_t>(b.bit)];
        c = add(c, t.coeff);
        continue;
      }
    }
    r = add(r, hullZero(t.coeff)); // g b with b in [0, 1]
  }
  for (size_t g = 0; g < numGroups; ++g) {
    RealInterval reach{INFINITY, -INFINITY};
    for (uint32_t pattern : *bits->patterns.at(groups[g].value)) {
      RealInterval sum{0, 0};
      for (int b = 0; b < SymbolBits::kPatternBits; ++b)
        if (pattern >> b & 1) sum = add(sum, groups[g].coeffs[static_cast<size_t>(b)]);
      reach = {std::min(reach.lo, sum.lo), std::max(reach.hi, sum.hi)};
    }
    r = add(r, reach);
  }
  return r;
}

void AffineError::truncateTo(size_t most) {
  if (terms.size() <= most) return;
  auto magnitude = [](const Term& t) { return std::max(-t.coeff.lo, t.coeff.hi); };
  std::vector<Term> byMagnitude = terms;
  std::nth_element(byMagnitude.begin(), byMagnitude.begin() + static_cast<long>(most),
                   byMagnitude.end(), [&](const Term& a, const Term& b) {
                     double ma = magnitude(a), mb = magnitude(b);
                     return ma != mb ? ma > mb : a.symbol < b.symbol;
                   });
  for (auto t = byMagnitude.begin() + static_cast<long>(most); t != byMagnitude.end(); ++t)
    rest = add(rest, hullZero(t->coeff));
  byMagnitude.resize(most);
  std::sort(byMagnitude.begin(), byMagnitude.end(),
            [](const Term& a, const Term& b) { return a.symbol < b.symbol; });
  terms = std::move(byMagnitude);
}

AffineError operator+(const AffineError& a, const AffineError& b) {
  AffineError s;
  s.rest = add(a.rest, b.rest);
  s.terms.reserve(a.terms.size() + b.terms.size());
  auto i = a.terms.begin(), j = b.terms.begin();
  while (i != a.terms.end() || j != b.terms.end()) {
    if (j == b.terms.end() || (i != a.terms.end() && i->symbol < j->symbol)) {
      s.terms.push_back(*i++);
    } else if (i == a.terms.end() || j->symbol < i->symbol) {
      s.terms.push_back(*j++);
    } else {
      s.terms.push_back({i->symbol, add(i->coeff, j->coeff)});
      ++i, ++j;
    }
  }
  return s;
}

AffineError operator-(const AffineError& a) {
  AffineError n = a;
  n.rest = neg(n.rest);
  for (auto& t : n.terms)
    t.coeff = neg(t.coeff);
  return n;
}

AffineError operator*(const AffineError& a, RealInterval x) {
  AffineError p = a;
  p.rest = mul(p.rest, x);
  for (auto& t : p.terms)
    t.coeff = mul(t.coeff, x);
  return p;
}

} // namespace shiftlaw::passes
