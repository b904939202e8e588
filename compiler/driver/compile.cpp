#include "compiler/driver/compile.h"
#include "compiler/law/identifiers.h"
#include "support/cancellation.h"

#include "compiler/backend/backend.h"
#include "compiler/driver/formats.h"
#include "compiler/driver/report.h"
#include "compiler/passes/passes.h"
#include "compiler/targets/targets.h"
#include "support/atomic_file.h"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <ostream>
#include <unistd.h>

namespace shiftlaw {

const std::vector<std::string>& passNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& p : passes::passRegistry())
      n.push_back(p.name);
    return n;
  }();
  return names;
}

namespace {

/// The reported bound's subdivision: finer than the search for G (512 analyses) and the
/// allocation's candidates (128, and 512 for its result), since it runs once (a tenth of a
/// second on the thesis law).
constexpr int kProofAnalyses = 8192;

/// The module name from the law file's name: a keyword (wire.law) becomes wire_law.
std::string defaultTop(const std::string& path) {
  std::string stem = std::filesystem::path(path).stem().string();
  std::string top;
  for (char c : stem)
    top += (std::isalnum(static_cast<unsigned char>(c)) || c == '_') ? c : '_';
  if (top.empty() || std::isdigit(static_cast<unsigned char>(top[0]))) top = "law_" + top;
  if (top.size() > 60) top = top.substr(0, 60);
  if (isReservedIdentifier(top)) top += "_law";
  return top;
}

void checkTop(const std::string& top) {
  bool ok = !top.empty() && (std::isalpha(static_cast<unsigned char>(top[0])) || top[0] == '_');
  for (char c : top)
    ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
  if (!ok || top.size() > 64)
    userError(nullptr, {}, "E-usage",
              fmt::format("--top '{}' is not a valid module name (letters, digits and '_', not "
                          "starting with a digit, at most 64 characters)",
                          top));
  if (isReservedIdentifier(top))
    userError(nullptr, {}, "E-usage",
              fmt::format("--top '{}' is a Verilog, SystemVerilog or C keyword or a name the "
                          "generated module uses; choose another module name",
                          top));
}

/// The compile's phases outside the pass list (reading, tiling, precision search, emission):
/// timed for --time-passes, and announced on the log once a compile has run for a second, so
/// a large law shows where it is instead of going quiet.
class PhaseClock {
public:
  explicit PhaseClock(const CompileOptions& o) : o_(o) {}
  void done(const std::string& phase, const std::string& detail = "") {
    auto now = std::chrono::steady_clock::now();
    double ms = std::chrono::duration<double, std::milli>(now - last_).count();
    double total = std::chrono::duration<double>(now - start_).count();
    last_ = now;
    if (!o_.log) return;
    if (o_.timePasses)
      *o_.log << fmt::format("// phase {:<18} {:8.3f} ms{}\n", phase, ms,
                             detail.empty() ? "" : "  " + detail);
    else if (total > 1.0)
      *o_.log << fmt::format("compile: {} done after {:.1f} s{}\n", phase, total,
                             detail.empty() ? "" : " (" + detail + ")");
  }

private:
  const CompileOptions& o_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), last_ = start_;
};

struct Plan {
  std::vector<FixFormat> inputFormats, outputFormats;
  std::vector<double> targets; ///< per output: --max-error, or one ulp of its own format
  std::vector<std::string> warnings;
};

/// A port with fewer steps than this across its range is almost surely a mistake.
constexpr int kMinPortSteps = 16;

/// How many values of format f lie in [lo, hi].
double representableSteps(const mpq_class& lo, const mpq_class& hi, const FixFormat& f) {
  double ulp = std::ldexp(1.0, -f.frac);
  double top = std::min(std::floor(toDoubleDown(hi) / ulp), std::ldexp(1.0, f.width - 1) - 1);
  double bottom = std::max(std::ceil(toDoubleUp(lo) / ulp), -std::ldexp(1.0, f.width - 1));
  return std::max(0.0, top - bottom + 1);
}

void warnIfCoarse(Plan& p, const Signal& s, const FixFormat& f, const char* kind) {
  double steps = representableSteps(s.lo, s.hi, f);
  if (steps >= kMinPortSteps) return;
  p.warnings.push_back(formatWarning(
      s.file, s.loc, "W-coarse-port",
      fmt::format("{} '{}' as fix({}, {}) has a step of {:g} and only {:g} value(s) in its range "
                  "[{:g}, {:g}]: give it more fraction bits",
                  kind, s.name, f.width, f.frac, std::ldexp(1.0, -f.frac), steps,
                  toDoubleDown(s.lo), toDoubleUp(s.hi))));
}

Plan choosePorts(const Law& law, const CompileOptions& o) {
  Plan p;
  for (const auto& in : law.inputs) {
    if (in.format)
      p.inputFormats.push_back(*in.format);
    else if (o.fracBits)
      p.inputFormats.push_back({widthForFrac(in.lo, in.hi, *o.fracBits), *o.fracBits});
    else
      p.inputFormats.push_back({o.defaultWidth, fracForWidth(in.lo, in.hi, o.defaultWidth)});
  }
  for (const auto& out : law.outputs) {
    FixFormat f;
    if (out.signal.format)
      f = *out.signal.format;
    else if (o.maxError) {
      // The output rounding takes at most an eighth of the budget; the datapath gets the rest.
      int frac = static_cast<int>(std::ceil(-std::log2(*o.maxError / 8) - 1));
      // A budget near the output's whole range is met by anything: keep a usable port anyway.
      double range = toDoubleDown(out.signal.hi - out.signal.lo);
      int usable = static_cast<int>(std::ceil(std::log2(kMinPortSteps / range)));
      if (*o.maxError >= range / 2)
        p.warnings.push_back(formatWarning(
            out.signal.file, out.signal.loc, "W-loose-target",
            fmt::format("--max-error {:g} is at least half the range of output '{}' ([{:g}, "
                        "{:g}]): a constant output would meet it",
                        *o.maxError, out.signal.name, toDoubleDown(out.signal.lo),
                        toDoubleUp(out.signal.hi))));
      frac = std::max(frac, usable);
      f = {widthForFrac(out.signal.lo, out.signal.hi, frac), frac};
    } else if (o.fracBits)
      f = {widthForFrac(out.signal.lo, out.signal.hi, *o.fracBits), *o.fracBits};
    else
      f = {o.defaultWidth, fracForWidth(out.signal.lo, out.signal.hi, o.defaultWidth)};
    // Default target: one ulp, plus the gap a declared bound leaves when the format cannot
    // represent it exactly (saturation clamps to the representable value inside the range).
    mpq_class ulp = pow2(-f.frac), hiScaled = out.signal.hi / ulp, loScaled = out.signal.lo / ulp;
    mpz_class qhiInt, qloInt;
    mpz_fdiv_q(qhiInt.get_mpz_t(), hiScaled.get_num().get_mpz_t(), hiScaled.get_den().get_mpz_t());
    mpz_cdiv_q(qloInt.get_mpz_t(), loScaled.get_num().get_mpz_t(), loScaled.get_den().get_mpz_t());
    mpq_class qhi = mpq_class(qhiInt) * ulp, qlo = mpq_class(qloInt) * ulp;
    double gap =
        toDoubleUp(std::max(mpq_class(out.signal.hi - qhi), mpq_class(qlo - out.signal.lo)));
    p.targets.push_back(o.maxError ? *o.maxError : std::ldexp(1.0, -f.frac) + gap);
    p.outputFormats.push_back(f);
  }
  for (size_t i = 0; i < law.inputs.size(); ++i)
    warnIfCoarse(p, law.inputs[i], p.inputFormats[i], "input");
  for (size_t i = 0; i < law.outputs.size(); ++i)
    warnIfCoarse(p, law.outputs[i].signal, p.outputFormats[i], "output");
  for (size_t i = 0; i < law.inputs.size(); ++i)
    if (p.inputFormats[i].width > 32 || p.inputFormats[i].width < 2)
      userError(law.inputs[i].file, law.inputs[i].loc, "E-format",
                fmt::format("input '{}' would need a {}-bit port (limit 32)", law.inputs[i].name,
                            p.inputFormats[i].width));
  for (size_t i = 0; i < law.outputs.size(); ++i)
    if (p.outputFormats[i].width > 32 || p.outputFormats[i].width < 2)
      userError(law.outputs[i].signal.file, law.outputs[i].signal.loc, "E-format",
                fmt::format("output '{}' would need a {}-bit port (limit 32)",
                            law.outputs[i].signal.name, p.outputFormats[i].width));
  return p;
}

/// How far the worst output is from its target (<= 1 meets every target).
double boundRatio(const ir::Module& m, const std::vector<double>& targets) {
  std::vector<double> bound = passes::subdividedBound(m);
  double worst = 0;
  for (size_t k = 0; k < targets.size(); ++k)
    worst = std::max(worst, bound[k] / targets[k]);
  return worst;
}

/// The coarsest grid for `keep` coefficients whose rounding moves the outputs by <= budget.
int chooseKeepFrac(const Law& law, const CoeffPolicy& policy, double budget) {
  ImplementedLaw exactStages = implementCoefficients(law, policy, 4096); // effectively exact
  if (law.stages.empty() && law.functions.empty()) {
    // No stages or functions: the expanded outputs are the outputs, so each grid's error is a sum
    // over the terms, with no polynomial built: the same numbers, linear in the law's size.
    struct Term {
      mpq_class requested, exact, magnitude;
    };
    std::vector<std::vector<Term>> terms(law.outputs.size());
    std::vector<mpq_class> magnitudes = law.baseMagnitudes();
    for (size_t o = 0; o < law.outputs.size(); ++o)
      for (const auto& [m, c] : law.outputs[o].poly.terms())
        terms[o].push_back({c, implementOne(c, policy, 4096), monomialBound(m, magnitudes)});
    for (int p = 4; p <= 60; ++p) {
      double worst = 0;
      for (size_t o = 0; o < terms.size(); ++o) {
        mpq_class bound = 0;
        for (const Term& t : terms[o]) {
          mpq_class moved = implementOne(t.requested, policy, p) - t.exact;
          if (sgn(moved) != 0) bound += abs(moved) * t.magnitude;
        }
        worst = std::max(worst, toDoubleUp(bound));
      }
      if (worst <= budget) return p;
    }
    return 60;
  }
  for (int p = 4; p <= 60; ++p) {
    ImplementedLaw candidate = implementCoefficients(law, policy, p);
    std::vector<double> err = coeffError(exactStages.law, candidate.law);
    if (*std::max_element(err.begin(), err.end()) <= budget) return p;
  }
  return 60;
}

} // namespace

CompiledDesign compileLawText(const std::string& name, const std::string& text,
                              const CompileOptions& o) {
  PhaseClock clock(o);
  ParsedLaw parsed = parseLawText(name, text, o.frontend);
  Law law = analyzeLaw(parsed, o.inlineLets);
  size_t lawTerms = 0;
  for (const auto& out : law.outputs)
    lawTerms += out.poly.terms().size();
  clock.done("parse+analyze", fmt::format("{} terms", lawTerms));
  CompiledDesign d;
  d.top = o.top.empty() ? defaultTop(name) : o.top;
  checkTop(d.top);
  for (const auto& p : o.printAfter)
    if (p != "all" && std::find(passNames().begin(), passNames().end(), p) == passNames().end())
      userError(nullptr, {}, "E-usage",
                fmt::format("--print-after: unknown pass '{}' (passes: {})", p,
                            fmt::join(passNames(), ", ")));
  const TargetCaps& target = targetCaps(o.target);
  Plan plan = choosePorts(law, o);
  d.warnings = law.warnings;
  d.warnings.insert(d.warnings.end(), plan.warnings.begin(), plan.warnings.end());
  int keepFrac = chooseKeepFrac(law, o.coeffs,
                                *std::min_element(plan.targets.begin(), plan.targets.end()) / 4);
  ImplementedLaw impl = implementCoefficients(law, o.coeffs, keepFrac);
  std::vector<double> coeffErr = coeffError(law, impl.law);
  d.coeffError = *std::max_element(coeffErr.begin(), coeffErr.end());
  clock.done("coefficients");

  // Every pass's options, from the plan and the target (the registry's defaults otherwise).
  passes::PassOptions passOptions;
  passOptions.law = &impl.law;
  passes::BuildOptions& build = passOptions.build;
  build.top = d.top;
  build.inputFormats = plan.inputFormats;
  build.outputFormats = plan.outputFormats;
  build.roundMulOperands = !target.preAdder;
  build.functions = o.functions;
  build.blockRams = target.blockRams;
  passOptions.balanceSums.preAddIntoMul = target.preAdder;
  passOptions.narrowMulOperands.widthA = target.mulWidthA;
  passOptions.narrowMulOperands.widthB = target.mulWidthB;
  if (o.dsp) passOptions.scheduleDsp.budget = *o.dsp;
  if (target.delayLinesInBlockRam()) passOptions.delayLines.blockRams = target.blockRams;
  // The tiling does not depend on the precision: plan it once for every candidate.
  auto tiling = std::make_shared<const passes::FactoringPlan>(
      passes::planFactoring(impl.law, build.factoring, build.exactBudget));
  build.plan = tiling;
  clock.done("tiling", fmt::format("{} multiplies, {}", tiling->multiplies, tiling->method));
  // Smallest G meeting the target. The bound shrinks as G grows while widths grow, so first
  // find the largest G whose datapath fits 64 bits, then bisect below it.
  // A candidate precision (the registry's Phase::Lower prefix, unwatched), or nothing when some
  // value would not fit 64 bits.
  // Operands wider than the DSP ports are narrowed (floored) when that meets the target, else
  // the products are split into port-sized partial products (exact, more DSPs).
  auto candidate = [&](int g) -> std::optional<ir::Module> {
    build.internalFrac = g;
    try {
      passes::PassStats unused;
      passes::PassWatch quiet;
      quiet.verify = false; // the final compile verifies; a candidate is only measured
      ir::Module m = passes::runPasses(passes::passRegistry(), passes::Phase::Lower, {},
                                       passOptions, unused, quiet);
      passes::rangeAnalysis(m);
      return m;
    } catch (const UserError& e) {
      if (e.code() != "E-width") throw;
      return std::nullopt;
    }
  };
  auto widestCandidate = [&] {
    int lo = -8, hi = 60;
    while (lo < hi) {
      int mid = lo + (hi - lo + 1) / 2;
      if (candidate(mid))
        lo = mid;
      else
        hi = mid - 1;
    }
    return lo;
  };
  int widest = widestCandidate();
  std::optional<ir::Module> best = candidate(widest);
  bool splitWide = false;
  if (best && boundRatio(*best, plan.targets) > 1 && !o.dsp &&
      passOptions.narrowMulOperands.widthA < 64) {
    splitWide = true;
    passOptions.narrowMulOperands.widthA = passOptions.narrowMulOperands.widthB = 64;
    passOptions.splitWideProducts.portA = target.mulWidthA;
    passOptions.splitWideProducts.portB = target.mulWidthB;
    widest = widestCandidate();
    best = candidate(widest);
  }
  if (!best)
    userError(nullptr, {}, "E-width",
              "some intermediate value needs more than 64 bits at every internal precision: the "
              "input ranges are too wide for the law's degree (narrow the ranges or the formats)");
  int fallback = widest; // a precision known to meet the targets
  if (double ratio = boundRatio(*best, plan.targets); ratio > 1) {
    // The target is out of reach: operands narrowed to the DSP ports floor more than any
    // internal precision recovers (with --dsp the products cannot split). Name the bound that
    // is reachable, and the flag that reaches it; the default target (an output ulp) gives
    // way to it, a --max-error the user asked for does not.
    // Narrowing makes the bound a poor function of the precision (wider values lose more
    // bits at the ports), so the best is searched over all of them, not taken at the widest.
    int bestG = widest;
    for (int g = -8; g < widest; ++g)
      if (std::optional<ir::Module> m = candidate(g); m && boundRatio(*m, plan.targets) < ratio) {
        ratio = boundRatio(*m, plan.targets);
        bestG = g;
        best = std::move(m);
      }
    fallback = bestG;
    std::vector<double> bestBound = passes::subdividedBound(*best);
    double reachable = *std::max_element(bestBound.begin(), bestBound.end());
    std::string why =
        o.dsp ? fmt::format("with --dsp {} the products are narrowed to the {}x{} DSP ports "
                            "(they split into partial products only without --dsp)",
                            *o.dsp, target.mulWidthA, target.mulWidthB)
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
    for (size_t k = 0; k < plan.targets.size(); ++k)
      plan.targets[k] = std::max(plan.targets[k], 1.05 * bestBound[k]);
    d.warnings.push_back(formatWarning(
        nullptr, {}, "W-precision",
        fmt::format("the default error target (one output ulp) is out of reach: {}; compiled to "
                    "the best reachable bound, {:.3g} ({:.3g} ulp at worst){}",
                    why, reachable, ratio, o.dsp ? "; drop --dsp to reach one ulp" : "")));
  }
  int lo = -8, hi = widest;
  while (lo < hi) {
    int mid = lo + (hi - lo) / 2;
    std::optional<ir::Module> m = candidate(mid);
    if (m && boundRatio(*m, plan.targets) <= 1)
      hi = mid;
    else
      lo = mid + 1;
  }
  // The bisection assumes the bound falls as the precision grows; narrowing can break that.
  if (hi != fallback)
    if (std::optional<ir::Module> m = candidate(hi); !m || boundRatio(*m, plan.targets) > 1)
      hi = fallback;
  build.internalFrac = hi;
  d.internalFrac = hi;
  clock.done("precision search", fmt::format("{} internal fraction bits", hi));
  // The final compile spends the slack per rounding point (the candidates above kept G).
  passOptions.allocatePrecision.targets = plan.targets;
  passOptions.allocatePrecision.enabled = o.perNodePrecision;

  passes::PassStats stats;
  passes::PassWatch watch;
  watch.printAfter = o.printAfter;
  watch.timePasses = o.timePasses;
  watch.log = o.log;
  watch.records = &d.passes;
  const auto& table = passes::passRegistry();
  ir::Module m = passes::runPasses(table, passes::Phase::Lower, {}, passOptions, stats, watch);
  // The proof is taken here: the Phase::Finish passes are bit-exact (registry), so the bound
  // holds for the final module too.
  std::vector<passes::BoundBox> worstBoxes;
  std::vector<double> bound = passes::subdividedBound(m, kProofAnalyses, &worstBoxes);
  d.errorBound = *std::max_element(bound.begin(), bound.end());
  m = passes::runPasses(table, passes::Phase::Finish, std::move(m), passOptions, stats, watch);
  d.latency = stats.latency;
  d.initiationInterval = o.dsp ? d.latency : 1;
  int narrowed = stats.narrowedOperands;

  backend::HeaderInfo header{name,         law.statements, d.errorBound,
                             d.coeffError, d.latency,      "shiftlaw " SHIFTLAW_VERSION};
  clock.done("passes");
  std::vector<std::string> names = backend::prepareNames(m);
  d.verilog = backend::emitVerilog(m, names, header);
  d.cHeader = backend::emitCHeader(m, header);
  d.cSource = backend::emitCSource(m, names, header);
  d.tape = backend::emitTape(m);
  d.irText = ir::print(m);
  d.law = expandedLaw(law, impl.law);
  ReportInputs r{d.top,
                 &m,
                 &law,
                 &impl,
                 o.coeffs.describe(),
                 o.target,
                 d.errorBound,
                 d.coeffError,
                 coeffErr,
                 bound,
                 d.latency,
                 d.internalFrac,
                 keepFrac,
                 d.passes,
                 narrowed,
                 d.initiationInterval,
                 o.dsp ? m.dspUnits() : -1,
                 tiling.get(),
                 splitWide ? target.mulWidthA : 0,
                 splitWide ? target.mulWidthB : 0,
                 &d.warnings,
                 o.perNodePrecision,
                 stats.allocation,
                 stats.delayBits,
                 stats.asapDelayBits,
                 &worstBoxes};
  d.report = reportJson(r);
  // Tables beyond the part's block RAM would not place: say so while the law is at hand.
  int blocks = 0;
  for (const auto& f : d.report["functions"])
    blocks += f.value("ebr_blocks", 0);
  if (target.blockRams >= 0 && blocks > target.blockRams) {
    d.warnings.push_back(formatWarning(
        law.functions.front().file, law.functions.front().loc, "W-block-ram",
        fmt::format("the function tables need {} EBRs and {} has {}: use a larger --max-error "
                    "(fewer table entries), fewer distinct functions{}",
                    blocks, target.name, target.blockRams,
                    o.functions == passes::BuildOptions::Functions::Table
                        ? ", or --functions auto (CORDICs for sin and cos where tables do not fit)"
                        : "")));
    d.report["warnings"].push_back(d.warnings.back().substr(0, d.warnings.back().find('\n')));
  }
  d.dspMultiplies = d.report["ops"]["dsp_mults"].get<int>();
  clock.done("emission", "Verilog, C, tape, reports");
  d.module = std::move(m);
  return d;
}

CompiledDesign compileLaw(const std::string& path, const CompileOptions& options) {
  SourceFile f = SourceFile::load(path);
  return compileLawText(path, f.text(), options);
}

std::string reportText(const CompiledDesign& d) {
  return d.report.dump(2) + "\n";
}

void writeDesign(const CompiledDesign& d, const std::string& dir) {
  // Whole or not at all: Ctrl-C waits until every file (and a new directory) is in place.
  CriticalSection whole;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) userError(nullptr, {}, "E-io", fmt::format("cannot create '{}': {}", dir, ec.message()));
  auto path = [&](const std::string& file) { return (std::filesystem::path(dir) / file).string(); };
  writeFileAtomic(path(d.top + ".v"), d.verilog);
  writeFileAtomic(path(d.top + ".h"), d.cHeader);
  writeFileAtomic(path(d.top + ".c"), d.cSource);
  writeFileAtomic(path(d.top + ".ir"), d.irText);
  writeFileAtomic(path("model.json"), runtime::tapeToJson(d.tape));
  writeFileAtomic(path("law_impl.json"), runtime::lawImplToJson(d.law));
  // report.json last: its presence marks a complete design directory.
  writeFileAtomic(path("report.json"), reportText(d));
}

} // namespace shiftlaw
