#include "sim/verify/verify.h"
#include "support/text.h"
#include "tools/commands.h"
#include "tools/options.h"

#include <fmt/format.h>

#include <iostream>
#include <memory>

namespace shiftlaw::tools {

Command registerVerify(CLI::App& app) {
  struct Flags {
    std::string dir;
    uint64_t vectors = 100000, seed = 1, search = 2000000;
  };
  auto f = std::make_shared<Flags>();
  app.add_option("dir", f->dir, "a directory written by shiftlaw compile")->required();
  addNumber(app, "--vectors", f->vectors, "random vectors beyond the box corners", uint64_t{0},
            uint64_t{1'000'000'000});
  addNumber(app, "--seed", f->seed, "seed of the random vectors", uint64_t{0}, kMaxSeed);
  addNumber(app, "--search", f->search,
            "error evaluations of the targeted search for the worst input (0: none)", uint64_t{0},
            uint64_t{1'000'000'000});
  return [f] {
    sim::VerifyOptions o;
    o.vectors = f->vectors;
    o.seed = f->seed;
    o.search = f->search;
    o.log = &std::cerr;
    sim::VerifyResult r = sim::verifyDesign(f->dir, o);
    if (!r.passed) {
      std::cout << "verify: FAILED\n" << r.failure << "\n";
      return 1;
    }
    std::cout << fmt::format("verify: PASSED {} ({}): RTL == interpreter == C; "
                             "max |error| {:.6g} <= error_bound {:.6g}\n",
                             plural(static_cast<long long>(r.vectorsChecked), "vector"),
                             plural(static_cast<long long>(r.corners), "corner"),
                             r.maxObservedError, r.errorBound);
    if (r.searchEvaluations > 0)
      std::cout << fmt::format("verify: worst input found by search ({} evaluations): |error| "
                               "{:.6g} at {}; error_bound / worst found = {:.3f}\n",
                               r.searchEvaluations, r.searchedError, r.witness, r.boundOverWorst());
    return 0;
  };
}

} // namespace shiftlaw::tools
