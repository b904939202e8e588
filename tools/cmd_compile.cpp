#include "compiler/driver/compile.h"
#include "compiler/targets/targets.h"
#include "tools/commands.h"
#include "tools/options.h"

#include <fmt/format.h>

#include <iostream>
#include <memory>

namespace shiftlaw::tools {

Command registerCompile(CLI::App& app) {
  struct Flags {
    std::string law, out, dialect = "law", variant, section = "quantized", inputs, outputs;
    std::string coeffs = "keep", target = "generic", top, emit, sbqRange, functions = "auto";
    std::string precision = "per-node";
    std::optional<double> maxError;
    std::optional<int> fracBits, dsp;
    std::vector<std::string> printAfter;
    bool printAfterAll = false, timePasses = false, inlineLets = false;
  };
  auto f = std::make_shared<Flags>();
  app.add_option("law", f->law, "the law file")->required();
  addOutputPath(app, "--out", f->out, "output directory", true)->required();
  addChoice(app, "--dialect", f->dialect, "the law's format", {"law", "pysindy", "seed"});
  auto* variant =
      app.add_option("--variant", f->variant, "seed: the variant to read (default: the first)");
  auto* section = addChoice(app, "--section", f->section, "seed: which section",
                            {"quantized", "pre-quantized"});
  app.add_option("--inputs", f->inputs, "pysindy/seed: input ranges, e.g. \"x0=[-1,1],x1=[-8,8]\"");
  app.add_option("--outputs", f->outputs, "pysindy/seed: output ranges, e.g. \"u0=[-2,2]\"");
  app.add_option("--coeffs", f->coeffs, "keep | sbq | csd:K")->capture_default_str();
  auto* sbqRange =
      app.add_option("--sbq-range", f->sbqRange, "exponent range for sbq/csd, e.g. -6:3");
  addChoice(app, "--target", f->target, "the FPGA family whose DSP ports the design fits",
            targetNames());
  addChoice(app, "--functions", f->functions,
            "sin and cos as tables, as a shift-add CORDIC (no DSP, no block RAM), or auto: "
            "tables while the part's block RAM holds them",
            {"auto", "table", "cordic"});
  addChoice(app, "--precision", f->precision,
            "internal fraction bits chosen per rounding point (the fewest datapath bits that "
            "meet the target), or one global precision G for every internal rounding",
            {"per-node", "global"});
  addNumber(app, "--dsp", f->dsp, "DSP budget (time-multiplexed schedule)", 1, 1024);
  addNumber(app, "--max-error", f->maxError, "choose widths so that error_bound <= E", 1e-30, 1e6);
  addNumber(app, "--frac-bits", f->fracBits, "fraction bits of ports without a declared format",
            -16, 30);
  app.add_option("--top", f->top, "top module name (default: the law file's name)");
  addChoice(app, "--emit", f->emit, "also print a stage to stdout",
            {"ir", "verilog", "c", "report"});
  app.add_option("--print-after", f->printAfter, "print the IR after these passes (or 'all')")
      ->delimiter(',');
  app.add_flag("--print-after-all", f->printAfterAll, "print the IR after every pass");
  app.add_flag("--time-passes", f->timePasses, "print each pass's time");
  app.add_flag("--inline-lets", f->inlineLets, "expand every let (no normalisation stages)");
  return [f, variant, section, sbqRange] {
    if ((variant->count() || section->count()) && f->dialect != "seed")
      userError(nullptr, {}, "E-usage",
                fmt::format("--{} reads the seed dialect's printout; this law is --dialect {}",
                            variant->count() ? "variant" : "section", f->dialect));
    if (sbqRange->count() && f->coeffs.rfind("sbq", 0) != 0 && f->coeffs.rfind("csd", 0) != 0)
      userError(nullptr, {}, "E-usage",
                fmt::format("--sbq-range is the exponent range of --coeffs sbq or csd:K; "
                            "--coeffs {} has none",
                            f->coeffs));
    CompileOptions o;
    o.frontend.dialect = parseDialect(f->dialect);
    o.frontend.variant = f->variant;
    o.frontend.section = f->section;
    o.frontend.inputs = f->inputs;
    o.frontend.outputs = f->outputs;
    o.coeffs = Quantizer::parse(f->coeffs, Quantizer::Flag::Coeffs, f->sbqRange);
    o.target = f->target;
    o.dsp = f->dsp;
    using Functions = passes::BuildOptions::Functions;
    o.functions = f->functions == "table"    ? Functions::Table
                  : f->functions == "cordic" ? Functions::Cordic
                                             : Functions::Auto;
    o.perNodePrecision = f->precision == "per-node";
    o.maxError = f->maxError;
    o.fracBits = f->fracBits;
    o.top = f->top;
    o.inlineLets = f->inlineLets;
    o.printAfter = f->printAfter;
    if (f->printAfterAll) o.printAfter.push_back("all");
    o.timePasses = f->timePasses;
    o.log = &std::cerr;
    CompiledDesign d = compileLaw(f->law, o);
    for (const auto& w : d.warnings)
      std::cerr << w << "\n";
    writeDesign(d, f->out);
    if (f->emit == "ir")
      std::cout << d.irText;
    else if (f->emit == "verilog")
      std::cout << d.verilog;
    else if (f->emit == "c")
      std::cout << d.cSource;
    else if (f->emit == "report")
      std::cout << reportText(d);
    std::cerr << fmt::format("compiled {} -> {}/{}.v: latency {} cycle{}, error_bound {:.3g}, "
                             "coeff_error {:.3g}\n",
                             f->law, f->out, d.top, d.latency, d.latency == 1 ? "" : "s",
                             d.errorBound, d.coeffError);
    return 0;
  };
}

} // namespace shiftlaw::tools
