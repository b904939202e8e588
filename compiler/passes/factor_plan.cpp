// planFactoring: which tiling build-dataflow uses (compiler/passes/passes.h).
#include "compiler/passes/factor_exact.h"
#include "compiler/passes/passes.h"

#include <limits>

namespace shiftlaw::passes {

FactoringPlan planFactoring(const Law& law, BuildOptions::Factoring factoring, long exactBudget) {
  FactoringPlan plan;
  std::vector<std::unique_ptr<Factored>> flat, horner;
  std::vector<const Factored*> flatPtrs, hornerPtrs;
  std::vector<Polynomial> polys;
  for (const auto& out : law.outputs) {
    polys.push_back(out.poly);
    flat.push_back(factorFlat(out.poly));
    horner.push_back(factorHorner(out.poly));
    flatPtrs.push_back(flat.back().get());
    hornerPtrs.push_back(horner.back().get());
  }
  size_t n = law.numVars(), terms = 0;
  for (const auto& p : polys)
    terms += p.terms().size();
  // Pricing the flat form builds every monomial's product tree: on a large law Horner wins by
  // far, so only a forced --factoring=products pays for that count.
  bool priceFlat = factoring == BuildOptions::Factoring::Products || terms <= kHornerRestartTerms;
  int hm = countMultiplies(hornerPtrs, n);
  int fm = priceFlat ? countMultiplies(flatPtrs, n) : std::numeric_limits<int>::max();
  bool useHorner = factoring == BuildOptions::Factoring::Horner;
  if (!priceFlat && factoring == BuildOptions::Factoring::Auto)
    useHorner = true;
  else if (factoring == BuildOptions::Factoring::Auto) {
    int fd = 0, hd = 0;
    for (size_t o = 0; o < flat.size(); ++o) {
      fd = std::max(fd, multiplyDepth(*flat[o]));
      hd = std::max(hd, multiplyDepth(*horner[o]));
    }
    useHorner = hm < fm || (hm == fm && hd < fd);
  }
  plan.method = useHorner ? "horner" : "products";
  plan.multiplies = useHorner ? hm : fm;
  plan.outputs = useHorner ? std::move(horner) : std::move(flat);
  // Built first in graded order: the construction countMultiplies priced.
  plan.productDag = flatMonomials(useHorner ? hornerPtrs : flatPtrs);
  if (factoring != BuildOptions::Factoring::Auto || exactBudget <= 0) return plan;
  ExactFactoring exact = exactFactoring(polys, exactBudget);
  plan.configurations = exact.configurations;
  if (!exact.complete) return plan;
  plan.provenOptimal = true;
  // Ties keep the greedy form, whose tie-break is the shallower multiply chain.
  if (exact.multiplies < plan.multiplies) {
    plan.method = "exact";
    plan.multiplies = exact.multiplies;
    plan.outputs = std::move(exact.outputs);
    plan.productDag = std::move(exact.productDag);
  }
  return plan;
}

} // namespace shiftlaw::passes
