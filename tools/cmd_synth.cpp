#include "synth/synthesize.h"
#include "tools/commands.h"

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
  app.add_option("--target", f->target,
                 "generic | ice40up5k | ice40hx8k | xc7 | ecp5 (default: the design's)");
  app.add_option("--seeds", f->seeds, "nextpnr placements (iCE40 UP5K); Fmax is their median")
      ->capture_default_str()
      ->check(CLI::Range(1, 50));
  return [f] {
    synth::SynthOptions o;
    o.target = f->target;
    o.seeds = f->seeds;
    o.log = &std::cerr;
    synth::SynthResult r = synth::synthesize(f->dir, o);
    std::cout << fmt::format(
        "synth: {} DSPs, {} LUTs, {} FFs, {} carries{} (naive baseline: {} DSPs, {} LUTs); "
        "wrote {}/synth.json\n",
        r.dsps, r.luts, r.ffs, r.carries,
        r.fmaxMhz > 0 ? fmt::format(", median Fmax {:.1f} MHz", r.fmaxMhz) : "", r.baselineDsps,
        r.baselineLuts, f->dir);
    return 0;
  };
}

} // namespace shiftlaw::tools
