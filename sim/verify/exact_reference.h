// The exact implemented law, clip(L_impl(xq)), for checking the hardware's error bound.
//
// law_impl.json holds each output of L_impl expanded over the raw inputs with dyadic
// coefficients. At a representable input vector every term is an integer over a power of two,
// so the whole sum is computed exactly in GMP integers at one common scale. A law with sin,
// cos or tanh is evaluated in MPFR at 512 bits instead (each function correctly rounded): its
// reference is then within 2^-400 of exact, and error() adds that much.
#pragma once

#include "runtime/law_impl.h"
#include "runtime/math_function.h"
#include "runtime/tape.h"

#include <gmpxx.h>

#include <string>
#include <vector>

namespace shiftlaw::sim {

class ExactReference {
public:
  /// From the expanded law's L_impl; `inputFracs` are the input ports' fraction bits. Throws
  /// std::runtime_error when a coefficient is not dyadic.
  ExactReference(const runtime::ExpandedLaw& law, const std::vector<int>& inputFracs);

  size_t numOutputs() const { return outputs_.size(); }
  /// |fixed output k (port integer with frac F) - clip(L_impl(xq))| as an upper-rounded double.
  double error(size_t k, const int64_t* xq, int64_t fixedOut, int outFrac) const;
  /// The same in long double arithmetic, its coefficients to 53 bits: within about 2^-50 of the
  /// largest term's magnitude of error(), and many times faster. For ranking inputs (the
  /// search), never for a reported error.
  double approximateError(size_t k, const int64_t* xq, int64_t fixedOut, int outFrac) const;

private:
  struct Term {
    std::vector<int> exponents;
    mpz_class mantissa;
    long shift; ///< the term's value is mantissa * prod(xq^e) * 2^-shift at the common scale
  };
  struct Output {
    std::vector<Term> terms;
    long scale; ///< the sum is an integer over 2^scale
    mpq_class lo, hi;
  };
  std::vector<Output> outputs_;

  // approximateError's copy of the law: each term's coefficient times its scale, in long double.
  struct FastTerm {
    std::vector<int> exponents;
    long double coefficient;
  };
  struct FastOutput {
    std::vector<FastTerm> terms;
    long double lo, hi;
  };
  std::vector<FastOutput> fastOutputs_;
  std::vector<std::pair<MathFunction, std::vector<FastTerm>>> fastFunctions_;

  // Laws with functions: every polynomial over (inputs, functions), evaluated in MPFR.
  struct RealTerm {
    std::vector<int> exponents;
    mpq_class coefficient;
  };
  struct RealFunction {
    MathFunction function;
    std::vector<RealTerm> argument;
  };
  std::vector<RealFunction> functions_;
  std::vector<std::vector<RealTerm>> realOutputs_;
  std::vector<int> inputFracs_;
  double realError(size_t k, const int64_t* xq, int64_t fixedOut, int outFrac) const;
};

} // namespace shiftlaw::sim
