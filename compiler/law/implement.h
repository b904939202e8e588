// Coefficient implementation: which constant the hardware multiplies by, for every term.
//
// Term coefficients follow the --coeffs policy. Stage (normalisation) and function-argument
// coefficients and `keep`
// coefficients that are not dyadic are rounded to a 2^-keepFracBits grid; dyadic values (SBQ
// and CSD laws) are kept exactly. coeffError() bounds the effect on the outputs rigorously.
#pragma once

#include "compiler/law/coefficients.h"
#include "compiler/law/law.h"

namespace shiftlaw {

struct TermChoice {
  size_t output;
  std::string monomial;
  mpq_class requested, implemented;
};

struct ImplementedLaw {
  Law law; ///< the same law with implemented (dyadic) coefficients: L_impl
  std::vector<TermChoice> terms;
};

ImplementedLaw implementCoefficients(const Law& law, const CoeffPolicy& policy, int keepFracBits);

/// One coefficient as implementCoefficients implements an output's: the policy's value, or for
/// `keep` a non-dyadic constant rounded to keepFracBits fraction bits.
mpq_class implementOne(const mpq_class& c, const CoeffPolicy& policy, int keepFracBits);

/// max over the input box of |clip(L_impl(x)) - clip(L(x))|, per output, bounded above exactly:
/// sum over the expanded difference polynomial of |d_m| * max|m(x)|, plus, where a function's
/// argument was rounded, what that moves each term by (sup|f'| times the argument's change).
std::vector<double> coeffError(const Law& requested, const Law& implemented);

/// max |m(x)| over the input box for a monomial over the base variables, given each one's
/// magnitude bound (Law::baseMagnitudes).
mpq_class monomialBound(const Monomial& m, const std::vector<mpq_class>& magnitudes);

} // namespace shiftlaw
