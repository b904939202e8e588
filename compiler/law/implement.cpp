#include "compiler/law/implement.h"

namespace shiftlaw {

mpq_class implementOne(const mpq_class& c, const CoeffPolicy& policy, int keepFracBits) {
  if (policy.enabled()) return policy.apply(c);
  return isDyadic(c) ? c : roundToGrid(c, keepFracBits);
}

ImplementedLaw implementCoefficients(const Law& law, const CoeffPolicy& policy, int keepFracBits) {
  ImplementedLaw out{law, {}};
  CoeffPolicy keep; // stages and function arguments are normalisation constants: as written
  auto implementKept = [&](Polynomial& poly) {
    Polynomial p(poly.numVars());
    for (const auto& [m, c] : poly.terms())
      p.addTerm(m, implementOne(c, keep, keepFracBits));
    poly = p;
  };
  for (auto& f : out.law.functions)
    implementKept(f.argument);
  for (auto& stage : out.law.stages)
    implementKept(stage.affine);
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

mpq_class monomialBound(const Monomial& m, const std::vector<mpq_class>& magnitudes) {
  mpq_class bound = 1;
  for (size_t i = 0; i < m.size(); ++i)
    for (int k = 0; k < m[i]; ++k)
      bound *= magnitudes[i];
  return bound;
}

namespace {

/// max |impl(x') - req(x)| where every base variable has |v| <= B_v and L_impl's value of it
/// is within D_v of L's: sum over the terms of |dc| prod (B + D)^e + |c| (prod (B + D)^e -
/// prod B^e) (expand the product of (v + d_v) and bound each piece). With D = 0 (no function
/// argument moved) it is the plain sum of |dc| prod B^e.
mpq_class deviation(const Polynomial& requested, const Polynomial& implemented,
                    const std::vector<mpq_class>& B, const std::vector<mpq_class>& D) {
  std::vector<mpq_class> widened(B.size());
  std::vector<bool> moves(B.size());
  for (size_t v = 0; v < B.size(); ++v)
    widened[v] = B[v] + D[v], moves[v] = sgn(D[v]) != 0;
  auto anyMoves = [&](const Monomial& m) {
    for (size_t v = 0; v < m.size(); ++v)
      if (m[v] && moves[v]) return true;
    return false;
  };
  mpq_class bound = 0;
  Polynomial diff = implemented - requested;
  for (const auto& [m, d] : diff.terms())
    bound += abs(d) * monomialBound(m, anyMoves(m) ? widened : B);
  for (const auto& [m, c] : requested.terms())
    if (anyMoves(m)) bound += abs(c) * (monomialBound(m, widened) - monomialBound(m, B));
  return bound;
}

} // namespace

std::vector<double> coeffError(const Law& requested, const Law& implemented) {
  std::vector<mpq_class> B = requested.baseMagnitudes(), D(B.size(), 0);
  size_t n = requested.inputs.size();
  // A function whose argument's constants were rounded moves by at most sup|f'| times that.
  for (size_t j = 0; j < requested.functions.size(); ++j)
    D[n + j] = deviation(requested.functions[j].argument, implemented.functions[j].argument, B, D) *
               exactFromDouble(maxFirstDerivative(requested.functions[j].function));
  std::vector<Polynomial> a = requested.expandedOutputs(), b = implemented.expandedOutputs();
  std::vector<double> out;
  for (size_t o = 0; o < a.size(); ++o)
    out.push_back(toDoubleUp(deviation(a[o], b[o], B, D)));
  return out;
}

} // namespace shiftlaw
