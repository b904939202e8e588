#include "compiler/driver/compile.h"
#include "tools/commands.h"

#include <fmt/format.h>

#include <iostream>
#include <memory>

namespace shiftlaw::tools {

Command registerCompile(CLI::App& app) {
  struct Flags {
    std::string law, out, dialect = "law", variant, section = "quantized", inputs, outputs;
    std::string coeffs = "keep", target = "generic", top, emit, sbqRange;
    std::optional<double> maxError;
    std::optional<int> fracBits, dsp;
    std::vector<std::string> printAfter;
    bool printAfterAll = false, timePasses = false, inlineLets = false;
  };
  auto f = std::make_shared<Flags>();
  app.add_option("law", f->law, "the law file")->required();
  app.add_option("--out", f->out, "output directory")->required();
  app.add_option("--dialect", f->dialect, "law | pysindy | seed")->capture_default_str();
  app.add_option("--variant", f->variant, "seed: the variant to read (default: the first)");
  app.add_option("--section", f->section, "seed: quantized | pre-quantized")->capture_default_str();
  app.add_option("--inputs", f->inputs, "pysindy/seed: input ranges, e.g. \"x0=[-1,1],x1=[-8,8]\"");
  app.add_option("--outputs", f->outputs, "pysindy/seed: output ranges, e.g. \"u0=[-2,2]\"");
  app.add_option("--coeffs", f->coeffs, "keep | sbq | csd:K")->capture_default_str();
  app.add_option("--sbq-range", f->sbqRange, "exponent range for sbq/csd, e.g. -6:3");
  app.add_option("--target", f->target, "generic | ice40up5k | ice40hx8k | xc7 | ecp5")
      ->capture_default_str();
  app.add_option("--dsp", f->dsp, "DSP budget (time-multiplexed schedule)");
  app.add_option("--max-error", f->maxError, "choose widths so that error_bound <= E");
  app.add_option("--frac-bits", f->fracBits, "fraction bits of ports without a declared format");
  app.add_option("--top", f->top, "top module name (default: the law file's name)");
  app.add_option("--emit", f->emit, "also print a stage to stdout: ir | verilog | c | report");
  app.add_option("--print-after", f->printAfter, "print the IR after these passes (or 'all')")
      ->delimiter(',');
  app.add_flag("--print-after-all", f->printAfterAll, "print the IR after every pass");
  app.add_flag("--time-passes", f->timePasses, "print each pass's time");
  app.add_flag("--inline-lets", f->inlineLets, "expand every let (no normalisation stages)");
  return [f] {
    static const std::vector<std::string> emits = {"", "ir", "verilog", "c", "report"};
    if (std::find(emits.begin(), emits.end(), f->emit) == emits.end())
      userError(nullptr, {}, "E-usage",
                fmt::format("unknown --emit '{}' (expected ir, verilog, c or report)", f->emit));
    CompileOptions o;
    o.frontend.dialect = parseDialect(f->dialect);
    o.frontend.variant = f->variant;
    o.frontend.section = f->section;
    o.frontend.inputs = f->inputs;
    o.frontend.outputs = f->outputs;
    o.coeffs = CoeffPolicy::parse(f->coeffs);
    if (!f->sbqRange.empty()) {
      int lo = 0, hi = 0;
      char sep = 0;
      if (std::sscanf(f->sbqRange.c_str(), "%d%c%d", &lo, &sep, &hi) != 3 || sep != ':' ||
          lo > hi || lo < -48 || hi > 48)
        userError(nullptr, {}, "E-usage",
                  fmt::format("--sbq-range '{}': expected MIN:MAX, e.g. -6:3", f->sbqRange));
      o.coeffs.range = {lo, hi};
    }
    static const std::vector<std::string> targets = {"generic", "ice40up5k", "ice40hx8k", "xc7",
                                                     "ecp5"};
    if (std::find(targets.begin(), targets.end(), f->target) == targets.end())
      userError(nullptr, {}, "E-usage", fmt::format("unknown --target '{}'", f->target));
    o.target = f->target;
    if (f->dsp && (*f->dsp < 1 || *f->dsp > 1024))
      userError(nullptr, {}, "E-usage", "--dsp must be 1..1024");
    o.dsp = f->dsp;
    if (f->maxError && !(*f->maxError > 0 && *f->maxError < 1e6))
      userError(nullptr, {}, "E-usage", "--max-error must be a positive number");
    if (f->fracBits && (*f->fracBits < -16 || *f->fracBits > 30))
      userError(nullptr, {}, "E-usage", "--frac-bits must be in [-16, 30]");
    o.maxError = f->maxError;
    o.fracBits = f->fracBits;
    o.top = f->top;
    o.inlineLets = f->inlineLets;
    o.printAfter = f->printAfter;
    if (f->printAfterAll) o.printAfter.push_back("all");
    o.timePasses = f->timePasses;
    o.log = &std::cerr;
    CompiledDesign d = compileLaw(f->law, o);
    writeDesign(d, f->out);
    if (f->emit == "ir")
      std::cout << d.irText;
    else if (f->emit == "verilog")
      std::cout << d.verilog;
    else if (f->emit == "c")
      std::cout << d.cSource;
    else if (f->emit == "report")
      std::cout << d.reportJson;
    std::cerr << fmt::format("compiled {} -> {}/{}.v: latency {} cycles, error_bound {:.3g}, "
                             "coeff_error {:.3g}\n",
                             f->law, f->out, d.top, d.latency, d.errorBound, d.coeffError);
    return 0;
  };
}

} // namespace shiftlaw::tools
