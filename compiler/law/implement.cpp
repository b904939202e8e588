#include "compiler/law/implement.h"

namespace shiftlaw {

mpq_class implementOne(const mpq_class& c, const CoeffPolicy& policy, int keepFracBits) {
  if (policy.enabled()) return policy.apply(c);
  return isDyadic(c) ? c : roundToGrid(c, keepFracBits);
}

ImplementedLaw implementCoefficients(const Law& law, const CoeffPolicy& policy, int keepFracBits) {
  ImplementedLaw out{law, {}};
  CoeffPolicy keep; // stages are normalisation constants: implemented as written
  for (auto& stage : out.law.stages) {
    Polynomial p(stage.affine.numVars());
    for (const auto& [m, c] : stage.affine.terms())
      p.addTerm(m, implementOne(c, keep, keepFracBits));
    stage.affine = p;
  }
  std::vector<std::string> names = law.varNames();
  for (size_t o = 0; o < out.law.outputs.size(); ++o) {
    Polynomial p(law.outputs[o].poly.numVars());
    for (const auto& [m, c] : law.outputs[o].poly.terms()) {
      mpq_class impl = implementOne(c, policy, keepFracBits);
      out.terms.push_back({o, monomialName(m, names), c, impl});
      p.addTerm(m, impl);
    }
    out.law.outputs[o].poly = p;
  }
  return out;
}

mpq_class monomialBound(const Monomial& m, const std::vector<Signal>& inputs) {
  mpq_class bound = 1;
  for (size_t i = 0; i < m.size(); ++i) {
    mpq_class mag = std::max(abs(inputs[i].lo), abs(inputs[i].hi));
    for (int k = 0; k < m[i]; ++k)
      bound *= mag;
  }
  return bound;
}

std::vector<double> coeffError(const Law& requested, const Law& implemented) {
  std::vector<Polynomial> a = requested.expandedOutputs(), b = implemented.expandedOutputs();
  std::vector<double> out;
  for (size_t o = 0; o < a.size(); ++o) {
    Polynomial diff = b[o] - a[o];
    mpq_class bound = 0;
    for (const auto& [m, d] : diff.terms())
      bound += abs(d) * monomialBound(m, requested.inputs);
    out.push_back(toDoubleUp(bound));
  }
  return out;
}

} // namespace shiftlaw
