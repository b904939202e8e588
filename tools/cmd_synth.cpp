#include "compiler/targets/targets.h"
#include "synth/synthesize.h"
#include "tools/commands.h"
#include "tools/options.h"

#include <fmt/format.h>

#include <iostream>
#include <memory>

namespace shiftlaw::tools {

Command registerSynth(CLI::App& app) {
  struct Flags {
    std::string dir, target;
    int seeds = 3;
  };
  auto f = std::make_shared<Flags>();
  app.add_option("dir", f->dir, "a compiled design directory")->required();
  std::vector<std::string> targets = targetNames();
  addChoice(app, "--target", f->target, "the target (default: the design's)", targets);
  addNumber(app, "--seeds", f->seeds, "nextpnr placements (iCE40 UP5K); Fmax is their median", 1,
            50);
  return [f] {
    synth::SynthOptions o;
    o.target = f->target;
    o.seeds = f->seeds;
    o.log = &std::cerr;
    synth::SynthResult r = synth::synthesize(f->dir, o);
    std::string baseline = r.hasBaseline ? fmt::format("naive baseline: {} DSPs, {} LUTs",
                                                       r.baselineDsps, r.baselineLuts)
                                         : "no naive baseline: the law applies sin, cos or tanh";
    std::cout << fmt::format(
        "synth: {} DSPs, {} LUTs, {} FFs, {} carries{}{} ({}); wrote "
        "{}/synth.json\n",
        r.dsps, r.luts, r.ffs, r.carries,
        r.brams > 0 ? fmt::format(", {} block RAMs", r.brams) : "",
        r.fmaxMhz > 0 ? fmt::format(", median Fmax {:.1f} MHz", r.fmaxMhz) : "", baseline, f->dir);
    return 0;
  };
}

} // namespace shiftlaw::tools
