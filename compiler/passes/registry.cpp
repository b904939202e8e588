#include "compiler/passes/registry.h"

#include "support/diagnostics.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <ostream>

namespace shiftlaw::passes {

using ir::Module;

namespace {

bool always(const PassOptions&) {
  return true;
}

// The rows, in the order the passes run. The precision search runs the Phase::Lower prefix on
// every candidate precision, the final compile runs every row that applies.
std::vector<PassInfo> makeRegistry() {
  return {
      {"build-dataflow",
       "build_dataflow.cpp, factor.cpp, function_table.cpp, cordic.cpp",
       false,
       Phase::Lower,
       "the IR of L_impl: input saturation, stage and product rounding to the internal "
       "precision, output rounding and saturation; every monomial built once, as flat products "
       "or multivariate Horner, whichever needs fewer multiplies; sin, cos and tanh as tables "
       "(folded by their symmetry) or CORDICs",
       always,
       [](const Module&, const PassOptions& o, PassStats&) {
         SHIFTLAW_ASSERT(o.law != nullptr, "build-dataflow needs the implemented law");
         return buildDataflow(*o.law, o.build);
       },
       {}},
      {"lower-const-mul",
       "lower_const_mul.cpp",
       true,
       Phase::Lower,
       "no cmul remains: each is the shifts and adds of its canonical signed digits",
       always,
       [](const Module& m, const PassOptions&, PassStats&) { return lowerConstMul(m); },
       {}},
      {"balance-sums",
       "balance_sums.cpp",
       true,
       Phase::Lower,
       "every adder tree is a balanced tree of two-input add/sub, at most one neg per tree; "
       "idempotent",
       always,
       [](const Module& m, const PassOptions& o, PassStats&) {
         return balanceSums(m, o.balanceSums.preAddIntoMul);
       },
       {{"pre-add-into-mul", "1: a mixed-sign tree feeding a multiply ends in an add (DSP48E1)",
         [](const PassOptions& o) -> long { return o.balanceSums.preAddIntoMul; },
         [](PassOptions& o, long v) { o.balanceSums.preAddIntoMul = v != 0; }}}},
      {"dce",
       "dce.cpp",
       true,
       Phase::Lower,
       "ops no output needs are gone (inputs stay: they are ports)",
       always,
       [](const Module& m, const PassOptions&, PassStats&) { return dce(m); },
       {}},
      {"narrow-mul-operands",
       "narrow_mul_operands.cpp",
       false,
       Phase::Lower,
       "every multiplier operand fits the DSP's signed ports (floored where it did not, in the "
       "orientation dropping fewer bits)",
       always,
       [](const Module& m, const PassOptions& o, PassStats& s) {
         return narrowMulOperands(m, o.narrowMulOperands.widthA, o.narrowMulOperands.widthB,
                                  &s.narrowedOperands);
       },
       {{"width-a", "the DSP's first signed port width",
         [](const PassOptions& o) -> long { return o.narrowMulOperands.widthA; },
         [](PassOptions& o, long v) { o.narrowMulOperands.widthA = static_cast<int>(v); }},
        {"width-b", "the DSP's second signed port width",
         [](const PassOptions& o) -> long { return o.narrowMulOperands.widthB; },
         [](PassOptions& o, long v) { o.narrowMulOperands.widthB = static_cast<int>(v); }}}},
      {"center-rounding",
       "center_rounding.cpp",
       false,
       Phase::Lower,
       "each output's rounding offset centres its accumulated floor errors, halving its bound",
       always,
       [](const Module& m, const PassOptions&, PassStats&) { return centerRounding(m); },
       {}},
      {"allocate-precision",
       "allocate_precision.cpp",
       false,
       Phase::Lower,
       "fraction bits per internal trunc: the fewest datapath bits (adders, registers, DSPs) "
       "whose proven bound still meets every output's target; the outputs re-centred",
       [](const PassOptions& o) {
         return o.allocatePrecision.enabled && !o.allocatePrecision.targets.empty();
       },
       [](const Module& m, const PassOptions& o, PassStats& s) {
         return allocatePrecision(m, o.allocatePrecision.targets, o.splitWideProducts.portA,
                                  o.splitWideProducts.portB, &s.allocation);
       },
       {}},
      {"infer-widths",
       "infer_widths.cpp",
       true,
       Phase::Finish,
       "minimal widths from a sound range analysis: nothing overflows; a value beyond 64 bits "
       "is an error",
       always,
       [](const Module& m, const PassOptions&, PassStats&) { return inferWidths(m); },
       {}},
      {"split-wide-products",
       "split_wide_products.cpp",
       true,
       Phase::Finish,
       "every multiply wider than the DSP ports is bound to them: the Verilog writes it as its "
       "exact sum of port-sized partial products",
       [](const PassOptions& o) { return o.splitWideProducts.portA > 0; },
       [](const Module& m, const PassOptions& o, PassStats&) {
         return splitWideProducts(m, o.splitWideProducts.portA, o.splitWideProducts.portB);
       },
       {{"port-a", "the DSP's first port width; 0: never split",
         [](const PassOptions& o) -> long { return o.splitWideProducts.portA; },
         [](PassOptions& o, long v) { o.splitWideProducts.portA = static_cast<int>(v); }},
        {"port-b", "the DSP's second port width",
         [](const PassOptions& o) -> long { return o.splitWideProducts.portB; },
         [](PassOptions& o, long v) { o.splitWideProducts.portB = static_cast<int>(v); }}}},
      {"pipeline",
       "pipeline.cpp, pipeline_schedule.cpp",
       true,
       Phase::Finish,
       "full pipelining at II = 1: a register after every op that costs logic, every "
       "input-to-output path through the same number of registers, each op at the level "
       "needing the fewest delay-register bits",
       [](const PassOptions& o) { return o.scheduleDsp.budget == 0; },
       [](const Module& m, const PassOptions&, PassStats& s) {
         PipelineInfo info;
         Module out = pipeline(m, info);
         s.latency = info.latency;
         s.delayBits = info.delayBits;
         s.asapDelayBits = info.asapDelayBits;
         return out;
       },
       {}},
      {"delay-lines",
       "delay_lines.cpp",
       true,
       Phase::Finish,
       "every stretch of three or more chained registers with no reader in between (40 bits or "
       "more) is one block-RAM delay line, while the part's block RAMs last",
       [](const PassOptions& o) { return o.delayLines.blockRams > 0 && o.scheduleDsp.budget == 0; },
       [](const Module& m, const PassOptions& o, PassStats& s) {
         return delayLines(m, o.delayLines.blockRams, &s.delayLineBlocks);
       },
       {{"block-rams", "4-Kbit block RAMs left for delay lines; 0: flip-flops only",
         [](const PassOptions& o) -> long { return o.delayLines.blockRams; },
         [](PassOptions& o, long v) { o.delayLines.blockRams = static_cast<int>(v); }}}},
      {"schedule-dsp",
       "schedule_dsp.cpp",
       true,
       Phase::Finish,
       "the multiplies share at most `budget` DSPs, one step each (critical path first); "
       "latency = II = steps + 2",
       [](const PassOptions& o) { return o.scheduleDsp.budget > 0; },
       [](const Module& m, const PassOptions& o, PassStats& s) {
         Module out = scheduleDsp(m, o.scheduleDsp.budget);
         s.latency = out.dspSteps() + 2;
         return out;
       },
       {{"budget", "the DSPs the multiplies share; 0: the pipeline pass runs instead",
         [](const PassOptions& o) -> long { return o.scheduleDsp.budget; },
         [](PassOptions& o, long v) { o.scheduleDsp.budget = static_cast<int>(v); }}}},
      // How the Verilog builds the final module: flags on ops, after every register is placed.
      {"saturate-on-load",
       "saturate_on_load.cpp",
       true,
       Phase::Finish,
       "an input read only by its saturation has no register of its own: the sat registers "
       "the port saturated, its compares logic on the port's bits",
       [](const PassOptions& o) { return o.shapeHardware.enabled && o.scheduleDsp.budget == 0; },
       [](const Module& m, const PassOptions&, PassStats&) { return saturateOnLoad(m); },
       {}},
      {"early-compares",
       "early_compares.cpp",
       true,
       Phase::Finish,
       "a saturation of a registered rounding compares a stage early, on what the rounding's "
       "register loads, as flag registers (wide compares in halves); the sat is a mux",
       [](const PassOptions& o) { return o.shapeHardware.enabled && o.scheduleDsp.budget == 0; },
       [](const Module& m, const PassOptions& o, PassStats&) {
         return earlyCompares(m, o.earlyCompares.splitAbove);
       },
       {{"split-above", "bits: an early compare of a wider operand is split in halves",
         [](const PassOptions& o) -> long { return o.earlyCompares.splitAbove; },
         [](PassOptions& o, long v) { o.earlyCompares.splitAbove = static_cast<int>(v); }}}},
      {"fuse-csigns",
       "fuse_csigns.cpp",
       true,
       Phase::Finish,
       "x +- csign(t, s) is one adder steered by s's sign bit; a csign all of whose readers "
       "fuse it, and a constant only those read, have no signal of their own",
       [](const PassOptions& o) { return o.shapeHardware.enabled; },
       [](const Module& m, const PassOptions&, PassStats&) { return fuseCSigns(m); },
       {}},
      {"order-mul-operands",
       "order_mul_operands.cpp",
       true,
       Phase::Finish,
       "a multiply whose second operand is a sum names it first (the DSP48's A port, which "
       "alone reaches the pre-adder in yosys's xilinx_dsp)",
       [](const PassOptions& o) { return o.shapeHardware.enabled && o.scheduleDsp.budget == 0; },
       [](const Module& m, const PassOptions&, PassStats&) { return orderMulOperands(m); },
       {}},
  };
}

bool wanted(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end() ||
         std::find(names.begin(), names.end(), "all") != names.end();
}

} // namespace

const std::vector<PassInfo>& passRegistry() {
  static const std::vector<PassInfo> table = makeRegistry();
  return table;
}

const PassInfo* findPass(const std::vector<PassInfo>& table, const std::string& name) {
  for (const auto& p : table)
    if (p.name == name) return &p;
  return nullptr;
}

void setPassOption(const PassInfo& pass, PassOptions& options, const std::string& assignment) {
  size_t eq = assignment.find('=');
  std::string key = assignment.substr(0, eq);
  auto param = std::find_if(pass.params.begin(), pass.params.end(),
                            [&](const PassParam& p) { return p.key == key; });
  if (param == pass.params.end()) {
    std::vector<std::string> keys;
    for (const auto& p : pass.params)
      keys.push_back(p.key);
    userError(nullptr, {}, "E-usage",
              fmt::format("pass '{}' has no option '{}' (options: {})", pass.name, key,
                          keys.empty() ? "none" : fmt::format("{}", fmt::join(keys, ", "))));
  }
  std::string value = eq == std::string::npos ? "" : assignment.substr(eq + 1);
  size_t used = 0;
  long v = 0;
  try {
    v = std::stol(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != value.size())
    userError(
        nullptr, {}, "E-usage",
        fmt::format("pass '{}' option '{}' needs an integer, not '{}'", pass.name, key, value));
  param->set(options, v);
}

Module runPasses(const std::vector<PassInfo>& table, std::optional<Phase> phase, Module m,
                 const PassOptions& options, PassStats& stats, PassWatch& watch) {
  bool printing = !watch.printAfter.empty() && watch.log;
  for (const PassInfo& pass : table) {
    if ((phase && pass.phase != *phase) || !pass.applies(options)) continue;
    auto start = std::chrono::steady_clock::now();
    m = pass.run(m, options, stats);
    double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (watch.verify) ir::verify(m, pass.name);
    if (watch.records) watch.records->push_back({pass.name, m.size(), ms});
    if (printing) {
      // Printing a large module costs more than most passes: only when IR is being printed.
      std::string text = ir::print(m);
      if (wanted(watch.printAfter, pass.name))
        *watch.log << "// ----- IR after " << pass.name
                   << (text == watch.lastPrinted ? " (unchanged)" : "") << " -----\n"
                   << text;
      watch.lastPrinted = std::move(text);
    }
    if (watch.timePasses && watch.log)
      *watch.log << fmt::format("// {:<16} {:8.3f} ms  {} ops\n", pass.name, ms, m.size());
  }
  return m;
}

} // namespace shiftlaw::passes
