// The implemented law as data: every output of L_impl (what the hardware approximates) and of
// L (the law as written) expanded over the raw inputs (and the sin/cos/tanh terms the law
// applies to them), with exact rational coefficients.
//
// The compiler fills it, writes it as DIR/law_impl.json, and everything that evaluates a law
// outside the datapath (verify's exact reference, the float controllers, the naive synthesis
// baseline) reads this one struct through this one parser. Rationals are kept as GMP's text
// ("-3/8"), so the struct needs no big-number library and loses nothing.
#pragma once

#include <string>
#include <vector>

namespace shiftlaw::runtime {

struct LawSignal {
  std::string name;
  std::string lo, hi; ///< exact range, "p/q"
};

struct LawTerm {
  std::vector<int> exponents; ///< one per input
  std::string coefficient;    ///< exact, "p/q" (dyadic for L_impl)
};

using LawPolynomial = std::vector<LawTerm>;

/// sin, cos or tanh of a polynomial over the inputs and the functions before it: one more
/// variable of the law after the inputs (exponent vectors count inputs, then functions).
struct LawFunction {
  std::string function; ///< "sin", "cos", "tanh"
  LawPolynomial argument;
};

struct ExpandedLaw {
  std::vector<LawSignal> inputs, outputs;
  std::vector<LawPolynomial> implemented; ///< L_impl, one per output
  std::vector<LawPolynomial> requested;   ///< L as written, one per output
  std::vector<LawFunction> implementedFunctions, requestedFunctions; ///< the same in both but
                                                                     ///< for rounded arguments
  size_t numVars() const { return inputs.size() + implementedFunctions.size(); }
};

/// f(x) for a LawFunction's name, in double precision (the float controllers').
double lawFunctionValue(const std::string& function, double x);

/// DIR/law_impl.json ("shiftlaw-law-impl" version 1) and back. The reader checks the shape
/// (format, counts, exponent vector lengths) and throws std::runtime_error saying what is wrong.
std::string lawImplToJson(const ExpandedLaw& law);
ExpandedLaw lawImplFromJson(const std::string& text);

} // namespace shiftlaw::runtime
