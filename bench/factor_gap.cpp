// How far the greedy tiling is from the exhaustive optimum (compiler/passes/factor_exact.h), by
// law size: build/bench/factor_gap [laws per size] [search budget]. Prints a Markdown table.
//
// Laws are tests/support/random_law.h's (3 inputs, degree 4, one output, SBQ coefficients). The
// greedy count is build-dataflow's with the exhaustive search switched off (exactBudget 0).
#include "../tests/support/random_law.h"
#include "compiler/frontend/dialects.h"
#include "compiler/law/law.h"
#include "compiler/passes/factor_exact.h"
#include "compiler/passes/passes.h"

#include <fmt/format.h>

#include <chrono>
#include <cstdlib>

using namespace shiftlaw;

int main(int argc, char** argv) {
  int laws = argc > 1 ? std::atoi(argv[1]) : 30;
  long budget = argc > 2 ? std::atol(argv[2]) : 20'000'000;
  fmt::print("| terms | laws | search finished | greedy optimal | mean gap | worst gap | mean "
             "greedy muls | mean search ms |\n|---|---|---|---|---|---|---|---|\n");
  for (int terms : {6, 8, 10, 12, 14, 16, 20, 30}) {
    int finished = 0, optimal = 0, worst = 0;
    double gapSum = 0, greedySum = 0, ms = 0;
    for (int k = 0; k < laws; ++k) {
      testing::RandomLawShape shape;
      shape.inputs = 3;
      shape.terms = terms;
      shape.degree = 4;
      std::string text = testing::randomLaw(1000 * static_cast<uint64_t>(terms) + k, shape);
      ParsedLaw parsed = parseLawText("t.law", text, {});
      Law law = analyzeLaw(parsed);
      passes::FactoringPlan greedy =
          passes::planFactoring(law, passes::BuildOptions::Factoring::Auto, 0);
      greedySum += greedy.multiplies;
      auto t0 = std::chrono::steady_clock::now();
      passes::ExactFactoring e = passes::exactFactoring({law.outputs[0].poly}, budget);
      ms +=
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (!e.complete) continue;
      ++finished;
      int gap = greedy.multiplies - e.multiplies;
      optimal += gap == 0;
      gapSum += gap;
      worst = std::max(worst, gap);
    }
    fmt::print("| {} | {} | {} | {} | {} | {} | {:.1f} | {:.0f} |\n", terms, laws, finished,
               finished ? fmt::format("{}", optimal) : "-",
               finished ? fmt::format("{:.2f}", gapSum / finished) : "-",
               finished ? fmt::format("{}", worst) : "-", greedySum / laws, ms / laws);
  }
}
