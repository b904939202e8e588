// shiftlaw synth: yosys synthesis and, for iCE40, nextpnr place and route, as subprocesses.
//
// The UP5K's SG48 package has about 39 user IOs, too few for a core's parallel ports (three
// 16-bit inputs and an output are 65). With --board, the core goes behind the SPI peripheral
// (synth/spi_wrapper.h) in a board top clocked by SB_HFOSC, and those files and the board's
// .pcf are written into DIR: what a board designer flashes. Without it, iCE40 designs are
// measured inside a serial wrapper (shift registers on clk, 7 pins; clk at 12 MHz), which
// compares cores without the peripheral. Fmax is nextpnr's, the median over --seeds placements.
// A board's median placement is packed by icepack into <top>_<board>.bin, read back by
// iceunpack (it must pack to the same bytes), its sha256 in the record.
#pragma once

#include "compiler/targets/targets.h"
#include "runtime/law_impl.h"
#include "support/progress.h"

#include <cstdint>
#include <iosfwd>
#include <string>

namespace shiftlaw::synth {

struct SynthOptions {
  std::string target; ///< empty: the target the design was compiled for
  std::string board;  ///< empty, or a name of boards(): the SPI controller on that board
  int clockMhz = 48;  ///< with a board: SB_HFOSC's 48 MHz, or divided to 24, 12 or 6
  int seeds = 3;
  std::ostream* log = nullptr;
  /// Tool runs finished (yosys and each nextpnr seed, for the design and the baseline).
  ProgressCallback onProgress;
};

struct SynthResult {
  std::string json;   ///< the record: synth.json, or synth_<board>.json with --board
  std::string record; ///< its file name in DIR
  std::string target; ///< the target synthesised for
  int dsps = 0, luts = 0, ffs = 0, carries = 0, brams = 0;
  double fmaxMhz = 0;
  bool hasBaseline = true; ///< false for a law with functions (the baseline is polynomial)
  int baselineDsps = 0, baselineLuts = 0;
  std::string board; ///< with --board: its name, the clock and whether it closes timing
  int clockMhz = 0;
  double maxSclkMhz = 0;
  std::string bitstream, bitstreamSha256; ///< with --board: <top>_<board>.bin in DIR
  bool timingMet = true;
};

/// Writes DIR/synth.json (with a board: DIR/synth_<board>.json). Throws UserError when a tool
/// fails (with its log's path).
SynthResult synthesize(const std::string& dir, const SynthOptions& options);

/// The serial wrapper, module <core>_serial, around module `core` (the design `top` or its
/// naive baseline), with the ports of `top`'s report (rtl_templates/serial_wrapper.v.in).
std::string serialWrapper(const std::string& top, const std::string& core,
                          const std::string& reportJson);
/// The naive baseline (synth/naive_baseline.cpp): module <top>_naive with the same ports.
std::string naiveBaseline(const std::string& top, const std::string& reportJson,
                          const runtime::ExpandedLaw& law);
/// The pin constraints of the serial wrapper on `target`'s package (its serialPins template,
/// e.g. rtl_templates/up5k_sg48.pcf); only for a target synth places.
std::string serialPins(const TargetCaps& target);

} // namespace shiftlaw::synth
