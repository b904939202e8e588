#include "compiler/targets/targets.h"
#include "pipeline/stage_results.h"
#include "sim/verify/verify.h"
#include "support/atomic_file.h"
#include "support/text.h"
#include "tools/commands.h"
#include "tools/options.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>

namespace shiftlaw::tools {

Command registerVerify(CLI::App& app) {
  struct Flags {
    std::string dir;
    uint64_t vectors = 100000, seed = 1, search = 2000000;
    bool netlist = false;
    std::string netlistTarget, netlistFile;
  };
  auto f = std::make_shared<Flags>();
  app.add_option("dir", f->dir, "a directory written by shiftlaw compile")->required();
  addNumber(app, "--vectors", f->vectors, "random vectors beyond the box corners", uint64_t{0},
            uint64_t{1'000'000'000});
  addNumber(app, "--seed", f->seed, "seed of the random vectors", uint64_t{0}, kMaxSeed);
  addNumber(app, "--search", f->search,
            "error evaluations of the targeted search for the worst input (0: none)", uint64_t{0},
            uint64_t{1'000'000'000});
  auto* netlist = app.add_flag("--netlist", f->netlist,
                               "also the netlist yosys synthesises for the target, simulated "
                               "with yosys's own models of its cells, on the same vectors");
  app.add_option("--netlist-target", f->netlistTarget,
                 "the target whose flow synthesises the netlist (default: the design's)")
      ->check(CLI::IsMember(targetNames()))
      ->needs(netlist);
  app.add_option("--netlist-file", f->netlistFile,
                 "check this netlist (Verilog in the target's cells, as yosys writes it) in "
                 "place of synthesising one")
      ->check(CLI::ExistingFile)
      ->needs(netlist);
  return [f] {
    sim::VerifyOptions o;
    o.vectors = f->vectors;
    o.seed = f->seed;
    o.search = f->search;
    o.netlist = f->netlist;
    o.netlistTarget = f->netlistTarget;
    o.netlistFile = f->netlistFile;
    o.log = &std::cerr;
    sim::VerifyResult r = sim::verifyDesign(f->dir, o);
    // The record beside the design, as run's verify stage writes it.
    writeFileAtomic((std::filesystem::path(f->dir) / "verify.json").string(),
                    pipeline::VerifyRecord::of(r).json().dump(2) + "\n");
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
    if (r.certificate && r.certificate->ran()) {
      const sim::GappaCheck& g = *r.certificate;
      std::string halved = !g.halvedRejected ? ""
                           : *g.halvedRejected
                               ? "; every bound halved, it is not proved"
                               : "; yet it also proves every bound halved (suspect)";
      if (g.proved)
        std::cout << fmt::format(
            "verify: gappa PROVED |output - L_impl| <= error_bound for {} "
            "(the design's .g, independent of the compiler's analysis; its own bound {:.2f}x)"
            "{} ({:.1f} s)\n",
            plural(static_cast<long long>(g.outputs.size()), "output"), g.worstRatio(), halved,
            g.seconds);
      else
        std::cout << fmt::format(
            "verify: gappa proves |output - L_impl| <= {:.6g}, {:.2f}x error_bound: its interval "
            "analysis does not cancel correlated rounding errors as the compiler's affine one "
            "does ({:.1f} s)\n",
            *std::max_element(g.gappaBounds.begin(), g.gappaBounds.end()), g.worstRatio(),
            g.seconds);
    }
    if (r.netlist) {
      const sim::NetlistCheck& n = *r.netlist;
      if (n.simulated)
        std::cout << fmt::format("verify: netlist PASSED ({}: {}): netlist == interpreter == C on "
                                 "the same {}, within the bound ({:.1f} s)\n",
                                 n.target, n.cells,
                                 plural(static_cast<long long>(n.vectors), "vector"), n.seconds);
      else
        std::cerr << fmt::format("warning: the {} netlist ({}) was not simulated: yosys has no "
                                 "simulation model of {} [W-netlist]\n",
                                 n.target, n.cells, fmt::join(n.unmodelled, ", "));
    }
    return 0;
  };
}

} // namespace shiftlaw::tools
