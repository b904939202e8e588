// The exact optimum of the tiling space, by exhaustive search: build-dataflow's factoring when
// a law is small enough, and the yardstick for the greedy one in factor.h otherwise
// (tests/test_factor_exact.cpp, bench/bench_factor_gap.cpp).
//
// The space. A law's outputs are computed by a program whose only costly operations are
// multiplies of two kinds; additions and constant multiplies (shifts and adds) are free:
//   product     m = m1 * m2 of two monomials already built (the shared-product DAG);
//   Horner step v * Q for an input v and a polynomial Q that is itself a sum of constant
//               multiples of built monomials and further Horner steps (a DSP's (A+B)*C+D).
// A step whose Q is a constant is a constant multiply (free); terms of degree <= 1 are free.
// This is the space build-dataflow draws from (factor.h's Factored trees plus a product DAG
// shared by all outputs). The search walks all of it: every term of degree >= 2 is left flat or
// put under any input dividing it, at every level, and the flat monomials get the smallest DAG.
#pragma once

#include "compiler/passes/factor.h"

#include <memory>
#include <optional>
#include <set>
#include <vector>

namespace shiftlaw::passes {

struct ExactFactoring {
  int multiplies = 0;      ///< the optimum when complete, else the best found
  bool complete = false;   ///< false: the budget ran out (or the law is too large to try)
  long configurations = 0; ///< work done: factor trees, their combinations, DAG checks
  /// One tree per output and the product DAG (monomials of degree >= 2, every one the
  /// product of two others or of inputs) that together reach `multiplies`.
  std::vector<std::unique_ptr<Factored>> outputs;
  std::set<Monomial> productDag;
};

/// The fewest multiplies for all `outputs` together in the space above. Stops after `budget`
/// units of work (factor trees, combinations of options, DAG closure checks; then complete =
/// false and the result is unusable), so no input can make it run long; gives up at once
/// when the law has more than 64 distinct monomials of degree >= 2 among its terms' divisors.
ExactFactoring exactFactoring(const std::vector<Polynomial>& outputs, long budget = 200'000'000);

/// The smallest product DAG containing every monomial of `targets` of degree >= 2: the
/// intermediates it needs besides the targets are added to the returned set.
std::set<Monomial> minProductDag(const std::set<Monomial>& targets);

} // namespace shiftlaw::passes
