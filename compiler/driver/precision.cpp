// searchPrecision: the internal precision G of the final compile (compile.h). Each candidate
// is the registry's Phase::Lower prefix at one G, measured by its proven bound.
#include "compiler/driver/compile.h"

#include "support/diagnostics.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <optional>

namespace shiftlaw {

PrecisionChoice searchPrecision(const passes::PassOptions& passOptions, const PortPlan& plan,
                                const TargetCaps& target, const CompileOptions& o) {
  passes::PassOptions po = passOptions; // the candidates' own copy
  PrecisionChoice choice;
  choice.targets = plan.targets;
  // Smallest G meeting the target. The bound shrinks as G grows while widths grow, so first
  // find the largest G whose datapath fits 64 bits, then bisect below it.
  // A candidate precision (the registry's Phase::Lower prefix, unwatched), or nothing when some
  // value would not fit 64 bits.
  // Operands wider than the DSP ports are narrowed (floored) when that meets the target, else
  // the products are split into port-sized partial products (exact, more DSPs).
  // Each precision is built, and its bound proven, once per set of options: the searches below
  // revisit some (the widest, the bisection's last), and on a large law (18,564 terms) a build
  // takes a few tens of milliseconds and its bound a hundred.
  struct Built {
    std::optional<ir::Module> module;
    std::optional<std::vector<double>> bound;
  };
  std::map<int, Built> built;
  auto build = [&](int g) -> Built& {
    if (auto it = built.find(g); it != built.end()) return it->second;
    Built& b = built[g];
    po.build.internalFrac = g;
    try {
      passes::PassStats unused;
      passes::PassWatch quiet;
      quiet.verify = false; // the final compile verifies; a candidate is only measured
      ir::Module m =
          passes::runPasses(passes::passRegistry(), passes::Phase::Lower, {}, po, unused, quiet);
      passes::rangeAnalysis(m); // may find a value past 64 bits too (E-width)
      b.module = std::move(m);
    } catch (const UserError& e) {
      if (e.code() != "E-width") throw;
    }
    return b;
  };
  auto fits = [&](int g) { return build(g).module.has_value(); };
  auto boundAt = [&](int g) -> const std::vector<double>& {
    Built& b = build(g);
    if (!b.bound) b.bound = passes::subdividedBound(*b.module);
    return *b.bound;
  };
  // How far the worst output is from its target (<= 1 meets every target).
  auto ratioAt = [&](int g) {
    const std::vector<double>& bound = boundAt(g);
    double worst = 0;
    for (size_t k = 0; k < choice.targets.size(); ++k)
      worst = std::max(worst, bound[k] / choice.targets[k]);
    return worst;
  };
  auto widestCandidate = [&] {
    int lo = -8, hi = 60;
    while (lo < hi) {
      int mid = lo + (hi - lo + 1) / 2;
      if (fits(mid))
        lo = mid;
      else
        hi = mid - 1;
    }
    return lo;
  };
  int widest = widestCandidate();
  if (fits(widest) && ratioAt(widest) > 1 && !o.dsp && po.narrowMulOperands.widthA < 64) {
    choice.splitWide = true;
    po.narrowMulOperands.widthA = po.narrowMulOperands.widthB = 64;
    po.splitWideProducts.portA = target.mulWidthA;
    po.splitWideProducts.portB = target.mulWidthB;
    built.clear(); // other options: other modules
    widest = widestCandidate();
  }
  if (!fits(widest))
    userError(nullptr, {}, "E-width",
              "some intermediate value needs more than 64 bits at every internal precision: the "
              "input ranges are too wide for the law's degree (narrow the ranges or the formats)");
  int fallback = widest; // a precision known to meet the targets
  if (double ratio = ratioAt(widest); ratio > 1) {
    // The target is out of reach: operands narrowed to the DSP ports floor more than any
    // internal precision recovers (with --dsp the products cannot split). Name the bound that
    // is reachable, and the flag that reaches it; the default target (an output ulp) gives
    // way to it, a --max-error the user asked for does not.
    // Narrowing makes the bound a poor function of the precision (wider values lose more
    // bits at the ports), so the best is searched over all of them, not taken at the widest.
    int bestG = widest;
    for (int g = -8; g < widest; ++g)
      if (fits(g) && ratioAt(g) < ratio) {
        ratio = ratioAt(g);
        bestG = g;
      }
    fallback = bestG;
    const std::vector<double> bestBound = boundAt(bestG);
    double reachable = *std::max_element(bestBound.begin(), bestBound.end());
    std::string why =
        o.dsp ? fmt::format("with --dsp {} the products are narrowed to the {}x{} DSP ports "
                            "(they split into partial products only without --dsp)",
                            *o.dsp, target.mulWidthA, target.mulWidthB)
        : target.mulWidthA >= 64
            // No DSP ports to speak of (generic): what is left is the datapath's 64 bits, the
            // output's format and the function tables' 1024 entries.
            ? std::string("the 64-bit datapath, the output format and any function table "
                          "(1024 entries at most) limit it")
            : fmt::format("the {}x{} DSP ports and the output format limit it", target.mulWidthA,
                          target.mulWidthB);
    if (o.maxError)
      userError(nullptr, {}, "E-precision",
                fmt::format("no internal precision meets --max-error {:g}: the best reachable "
                            "bound is {:.3g} ({:.3g} times the target); {}. --max-error {:.3g} "
                            "reaches it{}",
                            *o.maxError, reachable, ratio, why, reachable * 1.05,
                            o.dsp ? ", or drop --dsp" : ""));
    // Each output within 5 % of its best: the leanest precision that still reaches them.
    for (size_t k = 0; k < choice.targets.size(); ++k)
      choice.targets[k] = std::max(choice.targets[k], 1.05 * bestBound[k]);
    choice.warnings.push_back(formatWarning(
        nullptr, {}, "W-precision",
        fmt::format("the default error target (one output ulp) is out of reach: {}; compiled to "
                    "the best reachable bound, {:.3g} ({:.3g} ulp at worst){}",
                    why, reachable, ratio, o.dsp ? "; drop --dsp to reach one ulp" : "")));
  }
  int lo = -8, hi = widest;
  while (lo < hi) {
    int mid = lo + (hi - lo) / 2;
    if (fits(mid) && ratioAt(mid) <= 1)
      hi = mid;
    else
      lo = mid + 1;
  }
  // The bisection assumes the bound falls as the precision grows; narrowing can break that.
  if (hi != fallback)
    if (!fits(hi) || ratioAt(hi) > 1) hi = fallback;
  choice.internalFrac = hi;
  return choice;
}

void applyPrecision(passes::PassOptions& passOptions, const PrecisionChoice& choice,
                    const TargetCaps& target, const CompileOptions& o) {
  passOptions.build.internalFrac = choice.internalFrac;
  if (choice.splitWide) {
    passOptions.narrowMulOperands.widthA = passOptions.narrowMulOperands.widthB = 64;
    passOptions.splitWideProducts.portA = target.mulWidthA;
    passOptions.splitWideProducts.portB = target.mulWidthB;
  }
  // The final compile spends the slack per rounding point (the candidates kept G).
  passOptions.allocatePrecision.targets = choice.targets;
  passOptions.allocatePrecision.enabled = o.perNodePrecision;
}

} // namespace shiftlaw
