// Controllers a plant can be closed with: the law in floating point, and the compiled law
// bit-exact (the tape). The RTL controller is in rtl_model.h.
//
// Both see the plant's float32 observation and produce the action vector (one value per law
// output). Port quantisation, used by the fixed and RTL controllers alike: each observation is
// multiplied by 2^F, rounded to the nearest integer (ties to even), and saturated to the port's
// W-bit range; the design itself then saturates it to the declared range. Each output integer
// v becomes the action v * 2^-F.
#pragma once

#include "runtime/law_impl.h"
#include "runtime/tape.h"

#include <cstdint>
#include <string>
#include <vector>

namespace shiftlaw::sim {

/// A polynomial in double precision: sum of c * prod x_i^e_i, then clipped to [lo, hi].
struct FloatPolynomial {
  struct Term {
    double coefficient;
    std::vector<int> exponents;
  };
  std::vector<Term> terms;
  double lo, hi;
};

/// clip(L(clamp(obs))) in double: the law as written (or as implemented), inputs clamped to
/// their declared ranges like the hardware's.
class FloatLaw {
public:
  FloatLaw(std::vector<FloatPolynomial> outputs,
           std::vector<std::pair<double, double>> inputRanges);
  /// Reads law_impl.json's "requested" (L as written) or "polynomials" (L_impl).
  static FloatLaw fromLawImpl(const runtime::ExpandedLaw& law, bool implemented);
  void act(const float* obs, double* action);
  /// act() without the scratch table, for a law shared between threads (the same bits).
  void evaluate(const float* obs, double* action) const;
  /// The law at an observation in double (no float32 rounding of it): what a linearisation
  /// differentiates (sim/analysis).
  void evaluate(const double* obs, double* action) const;
  size_t numInputs() const { return ranges_.size(); }
  const std::vector<FloatPolynomial>& outputs() const { return outputs_; }
  const std::vector<std::pair<double, double>>& inputRanges() const { return ranges_; }
  size_t numOutputs() const { return outputs_.size(); }
  int clampedInputs(const float* obs) const;

  /// sin/cos/tanh of a polynomial over the inputs and earlier functions (law_impl.json's).
  struct FloatFunction {
    std::string function;
    std::vector<FloatPolynomial::Term> argument;
  };
  void setFunctions(std::vector<FloatFunction> functions) { functions_ = std::move(functions); }

private:
  /// A law with functions: the variables (clamped inputs, then function values), then each
  /// output over them, the same arithmetic in act() and evaluate().
  template <typename Obs> void evaluateWithFunctions(const Obs* obs, double* action) const;
  template <typename Obs> void evaluateAs(const Obs* obs, double* action) const;

  std::vector<FloatFunction> functions_;
  std::vector<FloatPolynomial> outputs_;
  std::vector<std::pair<double, double>> ranges_;
  int maxDegree_ = 0;
  std::vector<double> powers_; // [input][degree]
};

/// How many of the observations lie outside their ports' declared ranges (the law sees them
/// clamped).
int inputsOutside(const std::vector<runtime::PortFormat>& ports, const float* obs);

/// Port quantisation (see the file comment).
int64_t quantizeInput(double v, const runtime::PortFormat& p);
double dequantizeOutput(int64_t v, const runtime::PortFormat& p);

/// The compiled law, bit-exact, through the tape interpreter.
class FixedLaw {
public:
  explicit FixedLaw(runtime::Tape tape);
  void act(const float* obs, double* action);
  /// The port integers of the last act() (cosim compares them with the RTL).
  const std::vector<int64_t>& lastInputs() const { return in_; }
  const std::vector<int64_t>& lastOutputs() const { return out_; }
  const runtime::Tape& tape() const { return tape_; }
  int clampedInputs(const float* obs) const { return inputsOutside(tape_.inputs, obs); }

private:
  runtime::Tape tape_;
  std::vector<int64_t> in_, out_, scratch_;
};

} // namespace shiftlaw::sim
