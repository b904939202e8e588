#include "sim/verify.h"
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
    uint64_t vectors = 100000, seed = 1;
  };
  auto f = std::make_shared<Flags>();
  app.add_option("dir", f->dir, "a directory written by shiftlaw compile")->required();
  addNumber(app, "--vectors", f->vectors, "random vectors beyond the box corners", uint64_t{0},
            uint64_t{1'000'000'000});
  addNumber(app, "--seed", f->seed, "seed of the random vectors", uint64_t{0}, kMaxSeed);
  return [f] {
    sim::VerifyOptions o;
    o.vectors = f->vectors;
    o.seed = f->seed;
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
    return 0;
  };
}

} // namespace shiftlaw::tools
