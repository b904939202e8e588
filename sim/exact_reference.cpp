#include "sim/exact_reference.h"

#include <cmath>
#include <stdexcept>

namespace shiftlaw::sim {

ExactReference::ExactReference(const runtime::ExpandedLaw& law,
                               const std::vector<int>& inputFracs) {
  for (size_t k = 0; k < law.outputs.size(); ++k) {
    Output o;
    o.lo = mpq_class(law.outputs[k].lo);
    o.hi = mpq_class(law.outputs[k].hi);
    o.lo.canonicalize();
    o.hi.canonicalize();
    // Term value = c * prod (X_i 2^-F_i)^e_i with c = m / 2^d: an integer over 2^(d + sum e F).
    std::vector<std::pair<Term, long>> raw;
    long scale = 0;
    for (const auto& t : law.implemented[k]) {
      Term term;
      term.exponents = t.exponents;
      if (term.exponents.size() != inputFracs.size())
        throw std::runtime_error("law_impl.json: exponent vector of the wrong length");
      mpq_class c(t.coefficient);
      c.canonicalize();
      long d = static_cast<long>(mpz_sizeinbase(c.get_den().get_mpz_t(), 2)) - 1;
      if (mpz_popcount(c.get_den().get_mpz_t()) != 1)
        throw std::runtime_error("law_impl.json: non-dyadic coefficient");
      term.mantissa = c.get_num();
      long s = d;
      for (size_t i = 0; i < inputFracs.size(); ++i)
        s += static_cast<long>(term.exponents[i]) * inputFracs[i];
      scale = std::max(scale, s);
      raw.push_back({term, s});
    }
    for (auto& [term, s] : raw) {
      term.shift = scale - s; // left shift to bring the term to the common scale
      o.terms.push_back(term);
    }
    o.scale = scale;
    outputs_.push_back(std::move(o));
  }
}

double ExactReference::error(size_t k, const int64_t* xq, int64_t fixedOut, int outFrac) const {
  const Output& o = outputs_[k];
  mpz_class sum = 0, term, power;
  for (const Term& t : o.terms) {
    term = t.mantissa;
    for (size_t i = 0; i < t.exponents.size(); ++i) {
      if (t.exponents[i] == 0) continue;
      mpz_class x(static_cast<long>(xq[i]));
      mpz_pow_ui(power.get_mpz_t(), x.get_mpz_t(), static_cast<unsigned long>(t.exponents[i]));
      term *= power;
    }
    mpz_mul_2exp(term.get_mpz_t(), term.get_mpz_t(), static_cast<unsigned long>(t.shift));
    sum += term;
  }
  mpq_class exact(sum, 1);
  mpz_class den = 1;
  mpz_mul_2exp(den.get_mpz_t(), den.get_mpz_t(), static_cast<unsigned long>(o.scale));
  exact /= den;
  if (exact < o.lo) exact = o.lo;
  if (exact > o.hi) exact = o.hi;
  mpq_class fixed(static_cast<long>(fixedOut));
  if (outFrac >= 0) {
    mpz_class d = 1;
    mpz_mul_2exp(d.get_mpz_t(), d.get_mpz_t(), static_cast<unsigned long>(outFrac));
    fixed /= d;
  } else {
    mpz_class d = 1;
    mpz_mul_2exp(d.get_mpz_t(), d.get_mpz_t(), static_cast<unsigned long>(-outFrac));
    fixed *= d;
  }
  mpq_class diff = abs(fixed - exact);
  double v = diff.get_d(); // truncates toward zero
  if (mpq_class(v) < diff) v = std::nextafter(v, INFINITY);
  return v;
}

} // namespace shiftlaw::sim
