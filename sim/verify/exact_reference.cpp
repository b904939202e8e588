#include "sim/verify/exact_reference.h"

#include "runtime/math_function_mpfr.h"
#include "support/mpfr_real.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace shiftlaw::sim {

namespace {

constexpr int kRealBits = 512;

/// One MPFR variable at kRealBits, for the evaluation of a law with functions.
struct Real : MpfrReal {
  Real() : MpfrReal(kRealBits) {}
};

long double toLongDouble(const mpq_class& q) {
  // Numerator and denominator each to a double's 53 bits (any size), then one division.
  long e = 0;
  double d = mpz_get_d_2exp(&e, q.get_num_mpz_t());
  long f = 0;
  double g = mpz_get_d_2exp(&f, q.get_den_mpz_t());
  return std::ldexp(static_cast<long double>(d) / static_cast<long double>(g),
                    static_cast<int>(e - f));
}

long double power(long double x, int e) {
  long double p = 1;
  for (int k = 0; k < e; ++k)
    p *= x;
  return p;
}

} // namespace

ExactReference::ExactReference(const runtime::ExpandedLaw& law,
                               const std::vector<int>& inputFracs) {
  inputFracs_ = inputFracs;
  if (!law.implementedFunctions.empty()) {
    auto terms = [&](const runtime::LawPolynomial& p) {
      std::vector<RealTerm> out;
      for (const auto& t : p) {
        if (t.exponents.size() != law.numVars())
          throw std::runtime_error("law_impl.json: exponent vector of the wrong length");
        mpq_class c(t.coefficient);
        c.canonicalize();
        out.push_back({t.exponents, c});
      }
      return out;
    };
    for (const auto& f : law.implementedFunctions)
      functions_.push_back({*functionByName(f.function), terms(f.argument)});
    auto fastTerms = [](const std::vector<RealTerm>& poly) {
      std::vector<FastTerm> out;
      for (const RealTerm& t : poly)
        out.push_back({t.exponents, toLongDouble(t.coefficient)});
      return out;
    };
    for (const RealFunction& f : functions_)
      fastFunctions_.push_back({f.function, fastTerms(f.argument)});
    for (size_t k = 0; k < law.outputs.size(); ++k) {
      realOutputs_.push_back(terms(law.implemented[k]));
      Output o;
      o.lo = mpq_class(law.outputs[k].lo);
      o.hi = mpq_class(law.outputs[k].hi);
      o.lo.canonicalize();
      o.hi.canonicalize();
      fastOutputs_.push_back(
          {fastTerms(realOutputs_.back()), toLongDouble(o.lo), toLongDouble(o.hi)});
      outputs_.push_back(std::move(o));
    }
    return;
  }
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
    // Inputs are taken as their integers there, so a term's coefficient carries 2^-(its scale).
    FastOutput fast{{}, toLongDouble(o.lo), toLongDouble(o.hi)};
    for (const Term& t : o.terms) {
      mpq_class c(t.mantissa, 1);
      mpz_class den = 1;
      mpz_mul_2exp(den.get_mpz_t(), den.get_mpz_t(), static_cast<unsigned long>(scale - t.shift));
      c /= den;
      fast.terms.push_back({t.exponents, toLongDouble(c)});
    }
    fastOutputs_.push_back(std::move(fast));
    outputs_.push_back(std::move(o));
  }
}

double ExactReference::realError(size_t k, const int64_t* xq, int64_t fixedOut, int outFrac) const {
  size_t n = inputFracs_.size();
  std::vector<Real> vars(n + functions_.size());
  for (size_t i = 0; i < n; ++i)
    mpfr_set_si_2exp(vars[i].v, static_cast<long>(xq[i]), -inputFracs_[i], MPFR_RNDN); // exact
  Real term, power, sum, c;
  auto evaluate = [&](const std::vector<RealTerm>& poly, mpfr_t out) {
    mpfr_set_zero(out, 1);
    for (const RealTerm& t : poly) {
      mpfr_set_q(term.v, t.coefficient.get_mpq_t(), MPFR_RNDN);
      for (size_t v = 0; v < t.exponents.size(); ++v) {
        if (t.exponents[v] == 0) continue;
        mpfr_pow_ui(power.v, vars[v].v, static_cast<unsigned long>(t.exponents[v]), MPFR_RNDN);
        mpfr_mul(term.v, term.v, power.v, MPFR_RNDN);
      }
      mpfr_add(out, out, term.v, MPFR_RNDN);
    }
  };
  for (size_t j = 0; j < functions_.size(); ++j) {
    Real& value = vars[n + j];
    evaluate(functions_[j].argument, sum.v);
    evaluateFunction(functions_[j].function, value.v, sum.v);
  }
  evaluate(realOutputs_[k], sum.v);
  const Output& o = outputs_[k];
  mpfr_set_q(c.v, o.lo.get_mpq_t(), MPFR_RNDD);
  if (mpfr_less_p(sum.v, c.v)) mpfr_set_q(sum.v, o.lo.get_mpq_t(), MPFR_RNDN);
  mpfr_set_q(c.v, o.hi.get_mpq_t(), MPFR_RNDU);
  if (mpfr_greater_p(sum.v, c.v)) mpfr_set_q(sum.v, o.hi.get_mpq_t(), MPFR_RNDN);
  mpfr_set_si_2exp(c.v, static_cast<long>(fixedOut), -outFrac, MPFR_RNDN); // exact
  mpfr_sub(c.v, c.v, sum.v, MPFR_RNDN);
  mpfr_abs(c.v, c.v, MPFR_RNDN);
  // A few hundred roundings at 512 bits of values below 2^64: far under 2^-400.
  return std::nextafter(mpfr_get_d(c.v, MPFR_RNDU) + std::ldexp(1.0, -400), INFINITY);
}

double ExactReference::error(size_t k, const int64_t* xq, int64_t fixedOut, int outFrac) const {
  if (!functions_.empty()) return realError(k, xq, fixedOut, outFrac);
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

double ExactReference::approximateError(size_t k, const int64_t* xq, int64_t fixedOut,
                                        int outFrac) const {
  // A polynomial law's coefficients carry its scale, so its variables are the inputs' integers;
  // a law with functions reads the inputs' values, then each function of its argument.
  thread_local std::vector<long double> vars;
  size_t n = inputFracs_.size();
  vars.resize(n + fastFunctions_.size());
  auto evaluate = [&](const std::vector<FastTerm>& poly) {
    long double s = 0;
    for (const FastTerm& t : poly) {
      long double term = t.coefficient;
      for (size_t v = 0; v < t.exponents.size(); ++v)
        term *= power(vars[v], t.exponents[v]);
      s += term;
    }
    return s;
  };
  for (size_t i = 0; i < n; ++i)
    vars[i] = fastFunctions_.empty() ? static_cast<long double>(xq[i])
                                     : std::ldexp(static_cast<long double>(xq[i]), -inputFracs_[i]);
  for (size_t j = 0; j < fastFunctions_.size(); ++j) {
    long double a = evaluate(fastFunctions_[j].second);
    vars[n + j] = evaluateFunction(fastFunctions_[j].first, a);
  }
  const FastOutput& o = fastOutputs_[k];
  long double sum = std::clamp(evaluate(o.terms), o.lo, o.hi);
  return static_cast<double>(
      std::fabs(std::ldexp(static_cast<long double>(fixedOut), -outFrac) - sum));
}

} // namespace shiftlaw::sim
