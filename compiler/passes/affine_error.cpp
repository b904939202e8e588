#include "compiler/passes/affine_error.h"

#include "compiler/passes/interval.h"

#include <algorithm>

namespace shiftlaw::passes {

using namespace interval;

RealInterval AffineError::range() const {
  RealInterval r = rest;
  for (const Term& t : terms)
    r = add(r, hullZero(t.coeff)); // g b with b in [0, 1]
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
