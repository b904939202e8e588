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

/// --functions cordic on a law whose functions are all tanh: nothing becomes a CORDIC.
void warnIfCordicUnused(CompiledDesign& d, const Law& law, const CompileOptions& o) {
  if (o.functions != passes::BuildOptions::Functions::Cordic || law.functions.empty()) return;
  for (const auto& f : law.functions)
    if (f.function != MathFunction::Tanh) return;
  d.warnings.push_back(formatWarning(
      law.functions.front().file, law.functions.front().loc, "W-functions",
      "--functions cordic builds sin and cos; the law applies tanh only, which is always a "
      "table"));
  d.report["warnings"].push_back(d.warnings.back().substr(0, d.warnings.back().find('\n')));
}

} // namespace

AnalyzedLaw analyzeLawText(const std::string& name, const std::string& text,
                           const CompileOptions& o) {
  AnalyzedLaw a;
  a.name = name;
  a.source = parseLawText(name, text, o.frontend);
  a.law = analyzeLaw(a.source, o.inlineLets);
  a.top = o.top.empty() ? defaultTop(name) : o.top;
  checkTop(a.top);
  for (const auto& p : o.printAfter)
    if (p != "all" && std::find(passNames().begin(), passNames().end(), p) == passNames().end())
      userError(nullptr, {}, "E-usage",
                fmt::format("--print-after: unknown pass '{}' (passes: {})", p,
                            fmt::join(passNames(), ", ")));
  return a;
}

double CoefficientChoice::worst() const {
  return *std::max_element(errors.begin(), errors.end());
}

CoefficientChoice chooseCoefficients(const Law& law, const CompileOptions& o,
                                     const PortPlan& plan) {
  CoefficientChoice c;
  c.keepFrac = chooseKeepFrac(law, o.coeffs,
                              *std::min_element(plan.targets.begin(), plan.targets.end()) / 4);
  c.impl = implementCoefficients(law, o.coeffs, c.keepFrac);
  c.errors = coeffError(law, c.impl.law);
  return c;
}

runtime::ExpandedLaw exactLaw(const std::string& name, const std::string& text,
                              const CompileOptions& o) {
  AnalyzedLaw a = analyzeLawText(name, text, o);
  CoefficientChoice coeffs = chooseCoefficients(a.law, o, planPorts(a.law, o));
  return expandedLaw(a.law, coeffs.impl.law);
}

passes::PassOptions passOptionsFor(const AnalyzedLaw& law, const CoefficientChoice& coeffs,
                                   const PortPlan& plan, const TargetCaps& target,
                                   const CompileOptions& o) {
  passes::PassOptions passOptions;
  passOptions.law = &coeffs.impl.law;
  passes::BuildOptions& build = passOptions.build;
  build.top = law.top;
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
  passOptions.shapeHardware.enabled = true; // every target's Verilog takes them
  // The tiling does not depend on the precision: plan it once for every candidate.
  build.plan = std::make_shared<const passes::FactoringPlan>(
      passes::planFactoring(coeffs.impl.law, build.factoring, build.exactBudget));
  return passOptions;
}

double ProvenModule::errorBound() const {
  return *std::max_element(bound.begin(), bound.end());
}

ProvenModule runAndProve(const passes::PassOptions& passOptions, const CompileOptions& o,
                         std::vector<PassRecord>* records) {
  ProvenModule p;
  passes::PassWatch watch;
  watch.printAfter = o.printAfter;
  watch.timePasses = o.timePasses;
  watch.log = o.log;
  watch.records = records;
  const auto& table = passes::passRegistry();
  ir::Module m = passes::runPasses(table, passes::Phase::Lower, {}, passOptions, p.stats, watch);
  // The proof is taken here: the Phase::Finish passes are bit-exact (registry), so the bound
  // holds for the final module too.
  p.bound = passes::subdividedBound(m, kProofAnalyses, &p.worstBoxes);
  p.module =
      passes::runPasses(table, passes::Phase::Finish, std::move(m), passOptions, p.stats, watch);
  return p;
}

namespace {

/// Tables beyond the part's block RAM would not place: say so while the law is at hand.
void warnIfTablesOverflow(CompiledDesign& d, const Law& law, const TargetCaps& target,
                          const CompileOptions& o) {
  int blocks = 0;
  for (const auto& f : d.report["functions"])
    blocks += f.value("ebr_blocks", 0);
  if (target.blockRams < 0 || blocks <= target.blockRams) return;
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

} // namespace

CompiledDesign compileLawText(const std::string& name, const std::string& text,
                              const CompileOptions& o) {
  PhaseClock clock(o);
  AnalyzedLaw a = analyzeLawText(name, text, o);
  const Law& law = a.law;
  size_t lawTerms = 0;
  for (const auto& out : law.outputs)
    lawTerms += out.poly.terms().size();
  clock.done("parse+analyze", fmt::format("{} terms", lawTerms));
  CompiledDesign d;
  d.top = a.top;
  const TargetCaps& target = targetCaps(o.target);
  PortPlan plan = planPorts(law, o);
  d.warnings = law.warnings;
  d.warnings.insert(d.warnings.end(), plan.warnings.begin(), plan.warnings.end());
  CoefficientChoice coeffs = chooseCoefficients(law, o, plan);
  d.coeffError = coeffs.worst();
  clock.done("coefficients");

  passes::PassOptions passOptions = passOptionsFor(a, coeffs, plan, target, o);
  const passes::FactoringPlan& tiling = *passOptions.build.plan;
  clock.done("tiling", fmt::format("{} multiplies, {}", tiling.multiplies, tiling.method));
  PrecisionChoice precision = searchPrecision(passOptions, plan, target, o);
  d.warnings.insert(d.warnings.end(), precision.warnings.begin(), precision.warnings.end());
  applyPrecision(passOptions, precision, target, o);
  d.internalFrac = precision.internalFrac;
  clock.done("precision search", fmt::format("{} internal fraction bits", d.internalFrac));

  ProvenModule proven = runAndProve(passOptions, o, &d.passes);
  ir::Module& m = proven.module;
  d.errorBound = proven.errorBound();
  d.latency = proven.stats.latency;
  d.initiationInterval = o.dsp ? d.latency : 1;
  clock.done("passes");

  // The file's name only: the same law gives the same Verilog and C wherever it sits.
  std::string fileName = std::filesystem::path(name).filename().string();
  backend::HeaderInfo header{fileName,     law.statements, d.errorBound,
                             d.coeffError, d.latency,      "shiftlaw " SHIFTLAW_VERSION};
  std::vector<std::string> names = backend::prepareNames(m);
  d.verilog = backend::emitVerilog(m, names, header);
  d.cHeader = backend::emitCHeader(m, header);
  d.cSource = backend::emitCSource(m, names, header);
  d.tape = backend::emitTape(m);
  d.irText = ir::print(m);
  d.law = expandedLaw(law, coeffs.impl.law);
  backend::GappaScript certificate = backend::emitGappa(m, names, d.law, proven.bound, header);
  d.gappa = certificate.text;
  d.gappaSkipped = certificate.skipped;
  d.report = reportJson({.top = d.top,
                         .module = &m,
                         .law = &law,
                         .impl = &coeffs.impl,
                         .coeffPolicy = o.coeffs.describe(),
                         .target = o.target,
                         .errorBound = d.errorBound,
                         .coeffError = d.coeffError,
                         .coeffErrorPerOutput = coeffs.errors,
                         .errorBoundPerOutput = proven.bound,
                         .latency = d.latency,
                         .internalFrac = d.internalFrac,
                         .keepFrac = coeffs.keepFrac,
                         .passes = d.passes,
                         .narrowedOperands = proven.stats.narrowedOperands,
                         .initiationInterval = d.initiationInterval,
                         .sharedDsps = o.dsp ? m.dspUnits() : -1,
                         .tiling = &tiling,
                         .splitPortA = precision.splitWide ? target.mulWidthA : 0,
                         .splitPortB = precision.splitWide ? target.mulWidthB : 0,
                         .warnings = &d.warnings,
                         .perNodePrecision = o.perNodePrecision,
                         .allocation = proven.stats.allocation,
                         .delayBits = proven.stats.delayBits,
                         .asapDelayBits = proven.stats.asapDelayBits,
                         .worstBoxes = &proven.worstBoxes});
  d.report["certificate"] =
      d.gappa.empty() ? nlohmann::ordered_json{{"gappa", nullptr}, {"skipped", d.gappaSkipped}}
                      : nlohmann::ordered_json{{"gappa", d.top + ".g"}};
  warnIfTablesOverflow(d, law, target, o);
  warnIfCordicUnused(d, law, o);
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
  if (!d.gappa.empty()) writeFileAtomic(path(d.top + ".g"), d.gappa);
  // report.json last: its presence marks a complete design directory.
  writeFileAtomic(path("report.json"), reportText(d));
}

} // namespace shiftlaw
