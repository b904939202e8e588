// Multivariate Horner factoring: a polynomial as  sum_k c_k m_k  +  sum_j v_j * Q_j,  where the
// m_k are monomials built from shared products and each Q_j is factored again. Each v_j * Q_j
// with a non-constant Q_j is one variable-by-variable multiply of shape (A + B) * C + D, the DSP
// block's; `factor` chooses the form with the fewest such multiplies for a whole law.
#pragma once

#include "compiler/law/polynomial.h"

#include <algorithm>
#include <climits>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace shiftlaw::passes {

struct Factored {
  std::vector<std::pair<Monomial, mpq_class>> terms; ///< built from shared products
  struct Step {
    size_t var;
    std::unique_ptr<Factored> inner; ///< v * inner
  };
  std::vector<Step> steps;
};

/// The tiling of a whole law: one factored form per output and the product DAG built first.
struct FactoringPlan {
  std::vector<std::unique_ptr<Factored>> outputs;
  std::set<Monomial> productDag; ///< monomials to build before the outputs (may be empty)
  std::string method;            ///< "exact", "horner" or "products"
  int multiplies = 0;
  bool provenOptimal = false; ///< the exhaustive search completed (factor_exact.h)
  long configurations = 0;    ///< factor trees the exhaustive search costed
};

/// Polynomials with more terms than this skip the look-ahead restarts of factorHorner.
inline constexpr size_t kHornerRestartTerms = 2000;

/// Greedy Horner: repeatedly pull out the variable dividing the most terms of degree >= 2, with
/// one level of look-ahead on the first choice (up to kHornerRestartTerms terms). Never worse
/// than no factoring.
std::unique_ptr<Factored> factorHorner(const Polynomial& p);
/// No factoring: every term from shared products.
std::unique_ptr<Factored> factorFlat(const Polynomial& p);

/// The multiplies a set of factored outputs needs: one per Horner step with a non-constant
/// inner polynomial, plus the shared-product DAG for every monomial of degree >= 2 left in terms.
int countMultiplies(const std::vector<const Factored*>& outputs, size_t numVars);
/// Every monomial of degree >= 2 left in terms, at any level.
std::set<Monomial> flatMonomials(const std::vector<const Factored*>& outputs);
/// The longest chain of multiplies (for the latency tie-break).
int multiplyDepth(const Factored& f);

/// m as the product of two factors that are both built already, of the least depth (depthOf(f)
/// is f's depth, or -1 when f is not built); ties go to the first in forEachDivisor order.
/// build-dataflow and the multiply count share this rule, so they cannot drift apart.
template <typename DepthOf>
std::optional<std::pair<Monomial, Monomial>> bestExistingSplit(const Monomial& m,
                                                               DepthOf&& depthOf) {
  std::optional<std::pair<Monomial, Monomial>> best;
  int bestDepth = INT32_MAX;
  forEachDivisor(m, [&](const Monomial& d) {
    if (degree(d) == degree(m)) return; // proper divisors only
    Monomial rest = quotient(m, d);
    int da = depthOf(d), db = depthOf(rest);
    if (da < 0 || db < 0) return;
    int depth = std::max(da, db) + 1;
    if (depth < bestDepth) bestDepth = depth, best = {d, rest};
  });
  return best;
}

/// The split of a monomial with no existing factors: its first degree/2 factors, in variable
/// order (depth stays logarithmic).
Monomial lowerHalf(const Monomial& m);

/// The shared-product DAG's size for a set of monomials (the same construction
/// build-dataflow uses: each from two existing factors where possible, else halved).
int productDagSize(const std::set<Monomial>& monomials, size_t numVars);

} // namespace shiftlaw::passes
