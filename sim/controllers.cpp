#include "sim/controllers.h"

#include <gmpxx.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace shiftlaw::sim {

FloatLaw::FloatLaw(std::vector<FloatPolynomial> outputs,
                   std::vector<std::pair<double, double>> inputRanges)
    : outputs_(std::move(outputs)), ranges_(std::move(inputRanges)) {
  for (const auto& o : outputs_)
    for (const auto& t : o.terms)
      for (int e : t.exponents)
        maxDegree_ = std::max(maxDegree_, e);
  powers_.assign(ranges_.size() * static_cast<size_t>(maxDegree_ + 1), 1.0);
}

FloatLaw FloatLaw::fromLawImpl(const runtime::ExpandedLaw& law, bool implemented) {
  const auto& polys = implemented ? law.implemented : law.requested;
  std::vector<std::pair<double, double>> ranges;
  for (const auto& in : law.inputs) {
    mpq_class lo(in.lo), hi(in.hi);
    lo.canonicalize();
    hi.canonicalize();
    ranges.push_back({lo.get_d(), hi.get_d()});
  }
  std::vector<FloatPolynomial> outs;
  for (size_t k = 0; k < polys.size(); ++k) {
    FloatPolynomial p;
    mpq_class lo(law.outputs[k].lo), hi(law.outputs[k].hi);
    lo.canonicalize();
    hi.canonicalize();
    p.lo = lo.get_d();
    p.hi = hi.get_d();
    for (const auto& t : polys[k]) {
      mpq_class c(t.coefficient);
      c.canonicalize();
      p.terms.push_back({c.get_d(), t.exponents});
    }
    outs.push_back(std::move(p));
  }
  FloatLaw out(std::move(outs), std::move(ranges));
  std::vector<FloatFunction> functions;
  for (const auto& f : implemented ? law.implementedFunctions : law.requestedFunctions) {
    FloatFunction fn{f.function, {}};
    for (const auto& t : f.argument) {
      mpq_class c(t.coefficient);
      c.canonicalize();
      fn.argument.push_back({c.get_d(), t.exponents});
    }
    functions.push_back(std::move(fn));
  }
  out.setFunctions(std::move(functions));
  return out;
}

template <typename Obs> void FloatLaw::evaluateWithFunctions(const Obs* obs, double* action) const {
  std::vector<double> vars;
  for (size_t i = 0; i < ranges_.size(); ++i)
    vars.push_back(std::clamp(static_cast<double>(obs[i]), ranges_[i].first, ranges_[i].second));
  auto polynomial = [&](const std::vector<FloatPolynomial::Term>& terms) {
    double sum = 0;
    for (const auto& t : terms) {
      double term = t.coefficient;
      for (size_t v = 0; v < t.exponents.size(); ++v)
        for (int d = 0; d < t.exponents[v]; ++d)
          term *= vars[v];
      sum += term;
    }
    return sum;
  };
  for (const auto& f : functions_)
    vars.push_back(runtime::lawFunctionValue(f.function, polynomial(f.argument)));
  for (size_t k = 0; k < outputs_.size(); ++k)
    action[k] = std::clamp(polynomial(outputs_[k].terms), outputs_[k].lo, outputs_[k].hi);
}

void FloatLaw::act(const float* obs, double* action) {
  if (!functions_.empty()) return evaluateWithFunctions(obs, action);
  size_t stride = static_cast<size_t>(maxDegree_ + 1);
  for (size_t i = 0; i < ranges_.size(); ++i) {
    double x = std::clamp(static_cast<double>(obs[i]), ranges_[i].first, ranges_[i].second);
    double* p = &powers_[i * stride];
    for (int d = 1; d <= maxDegree_; ++d)
      p[d] = p[d - 1] * x;
  }
  for (size_t k = 0; k < outputs_.size(); ++k) {
    double sum = 0;
    for (const auto& t : outputs_[k].terms) {
      double term = t.coefficient;
      for (size_t i = 0; i < t.exponents.size(); ++i)
        term *= powers_[i * stride + static_cast<size_t>(t.exponents[i])];
      sum += term;
    }
    action[k] = std::clamp(sum, outputs_[k].lo, outputs_[k].hi);
  }
}

template <typename Obs> void FloatLaw::evaluateAs(const Obs* obs, double* action) const {
  if (!functions_.empty()) return evaluateWithFunctions(obs, action);
  for (size_t k = 0; k < outputs_.size(); ++k) {
    double sum = 0;
    for (const auto& t : outputs_[k].terms) {
      double term = t.coefficient;
      for (size_t i = 0; i < t.exponents.size(); ++i) {
        double x = std::clamp(static_cast<double>(obs[i]), ranges_[i].first, ranges_[i].second);
        double power = 1; // built as act()'s table is: 1, x, x x, ...
        for (int d = 0; d < t.exponents[i]; ++d)
          power *= x;
        term *= power;
      }
      sum += term;
    }
    action[k] = std::clamp(sum, outputs_[k].lo, outputs_[k].hi);
  }
}

void FloatLaw::evaluate(const float* obs, double* action) const {
  evaluateAs(obs, action);
}

void FloatLaw::evaluate(const double* obs, double* action) const {
  evaluateAs(obs, action);
}

int inputsOutside(const std::vector<runtime::PortFormat>& ports, const float* obs) {
  int n = 0;
  for (size_t i = 0; i < ports.size(); ++i)
    n += (obs[i] < ports[i].lo || obs[i] > ports[i].hi) ? 1 : 0;
  return n;
}

int FloatLaw::clampedInputs(const float* obs) const {
  int n = 0;
  for (size_t i = 0; i < ranges_.size(); ++i)
    n += (obs[i] < ranges_[i].first || obs[i] > ranges_[i].second) ? 1 : 0;
  return n;
}

int64_t quantizeInput(double v, const runtime::PortFormat& p) {
  // Scaling by 2^F is exact; the range test runs first, so the cast below is always defined.
  double lim = static_cast<double>(int64_t(1) << (p.width - 1));
  double scale = p.frac >= 0 ? static_cast<double>(int64_t(1) << p.frac)
                             : 1.0 / static_cast<double>(int64_t(1) << -p.frac);
  double scaled = std::nearbyint(v * scale); // ties to even (the default rounding mode)
  if (!(scaled >= -lim)) return static_cast<int64_t>(-lim); // also NaN -> the lower bound
  if (scaled > lim - 1) return static_cast<int64_t>(lim - 1);
  return static_cast<int64_t>(scaled);
}

double dequantizeOutput(int64_t v, const runtime::PortFormat& p) {
  double scale = p.frac >= 0 ? 1.0 / static_cast<double>(int64_t(1) << p.frac)
                             : static_cast<double>(int64_t(1) << -p.frac);
  return static_cast<double>(v) * scale;
}

FixedLaw::FixedLaw(runtime::Tape tape)
    : tape_(std::move(tape)), in_(tape_.inputs.size()), out_(tape_.outputs.size()),
      scratch_(tape_.numSlots) {}

void FixedLaw::act(const float* obs, double* action) {
  for (size_t i = 0; i < in_.size(); ++i)
    in_[i] = quantizeInput(obs[i], tape_.inputs[i]);
  tape_.run(in_.data(), out_.data(), scratch_.data());
  for (size_t k = 0; k < out_.size(); ++k)
    action[k] = dequantizeOutput(out_[k], tape_.outputs[k]);
}

} // namespace shiftlaw::sim
