#include "compiler/targets/targets.h"
#include "sim/rtl/design_dir.h"
#include "sim/rtl/spi_wrapper.h"
#include "support/diagnostics.h"
#include "synth/boards.h"
#include "synth/synthesize.h"
#include "tools/commands.h"
#include "tools/options.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <iostream>
#include <memory>

namespace shiftlaw::tools {

Command registerSynth(CLI::App& app) {
  struct Flags {
    std::string dir, target, board, clock = "48";
    int seeds = 3;
  };
  auto f = std::make_shared<Flags>();
  app.add_option("dir", f->dir, "a compiled design directory")->required();
  std::vector<std::string> targets = targetNames();
  auto* target =
      addChoice(app, "--target", f->target, "the target (default: the design's)", targets);
  std::vector<std::string> boards;
  for (const auto& b : synth::boards())
    boards.push_back(b.name);
  auto* board =
      addChoice(app, "--board", f->board,
                "write the SPI controller for this UP5K board (top, wrapper, .pcf) into DIR and "
                "place it, clocked by SB_HFOSC",
                boards)
          ->excludes(target);
  addChoice(app, "--clock", f->clock, "with --board: SB_HFOSC's frequency in MHz (48, or divided)",
            {"48", "24", "12", "6"})
      ->needs(board);
  auto* seeds = addNumber(app, "--seeds", f->seeds,
                          "nextpnr placements (iCE40 UP5K); Fmax is their median", 1, 50);
  return [f, seeds] {
    // The design's report, for what synth does not return: the target it was compiled for
    // and its schedule.
    nlohmann::json report = sim::readDesignDir(f->dir).report;
    if (seeds->count() && f->board.empty()) {
      std::string name = f->target.empty() ? report.value("target", "generic") : f->target;
      if (!targetCaps(name).places())
        userError(nullptr, {}, "E-usage",
                  fmt::format("--seeds counts nextpnr placements, and {} is synthesised, not "
                              "placed",
                              name));
    }
    synth::SynthOptions o;
    o.target = f->target;
    o.board = f->board;
    o.clockMhz = std::stoi(f->clock);
    o.seeds = f->seeds;
    o.log = &std::cerr;
    synth::SynthResult r = synth::synthesize(f->dir, o);
    std::string baseline = r.hasBaseline ? fmt::format("naive baseline: {} DSPs, {} LUTs",
                                                       r.baselineDsps, r.baselineLuts)
                                         : "no naive baseline: the law applies sin, cos or tanh";
    std::cout << fmt::format("synth: {} DSPs, {} LUTs, {} FFs, {} carries{}{} ({}); wrote "
                             "{}/{}\n",
                             r.dsps, r.luts, r.ffs, r.carries,
                             r.brams > 0 ? fmt::format(", {} block RAMs", r.brams) : "",
                             r.fmaxMhz > 0 ? fmt::format(", median Fmax {:.1f} MHz", r.fmaxMhz)
                                           : "",
                             baseline, f->dir, r.record);
    if (r.board.empty()) {
      // The serial wrapper is constrained to the target's board clock; below it the design is
      // measured, but would not run there.
      const TargetCaps& caps = targetCaps(r.target);
      bool shared = report.value("schedule", "pipelined") != "pipelined";
      if (r.fmaxMhz > 0 && r.fmaxMhz < caps.clockMhz)
        std::cerr << fmt::format(
            "warning: median Fmax {:.1f} MHz is below the {:g} MHz the {} boards clock it at: "
            "{}[W-timing]\n",
            r.fmaxMhz, caps.clockMhz, caps.name,
            shared ? "a shared --dsp schedule leaves functions and sums combinational between its "
                     "steps; more DSPs or no --dsp pipeline them "
                   : "");
      return 0;
    }
    std::cout << fmt::format("synth: {} board files in {}; SPI mode 0 up to {:g} MHz sclk\n",
                             r.board, f->dir, r.maxSclkMhz);
    if (!r.bitstream.empty())
      std::cout << fmt::format("synth: bitstream {} (sha256 {}); flash it with: iceprog {}\n",
                               r.bitstream, r.bitstreamSha256,
                               (std::filesystem::path(f->dir) / r.bitstream).string());
    if (r.timingMet) return 0;
    // The oscillator's divisions (SB_HFOSC: 48, 24, 12, 6 MHz): the fastest the design meets.
    int meets = 0;
    for (int mhz : {48, 24, 12, 6})
      if (meets == 0 && mhz <= r.fmaxMhz) meets = mhz;
    std::cerr << fmt::format(
        "synth: timing not met: median Fmax {:.1f} MHz is below the {} MHz clock; {}\n", r.fmaxMhz,
        r.clockMhz,
        meets > 0 ? fmt::format("--clock {} meets it", meets)
                  : std::string("not even --clock 6 meets it: compile with fewer shared "
                                "multiplies (a larger --dsp) or a looser --max-error"));
    return 1;
  };
}

} // namespace shiftlaw::tools
