// The SPI frame of a compiled design (rtl_templates/shiftlaw_spi.v): where each input and
// output sits in a transaction's bytes, how many gap bytes give the core its latency, and the
// fastest SPI clock the oversampling peripheral follows. The generated wrapper (synth), the
// Verilator master model (cosim --interface spi) and synth.json all take the layout from here.
#pragma once

#include "runtime/tape.h"

#include <string>
#include <vector>

namespace shiftlaw::sim {

/// One law input or output in the frame: `bytes` whole bytes, sign-extended, MSB first.
struct SpiField {
  std::string name;
  int width = 0;  ///< the port's bits
  int bytes = 0;  ///< ceil(width / 8)
  int offset = 0; ///< first byte, counted from the transaction's first
};

struct SpiFrame {
  std::vector<SpiField> inputs, outputs;
  int inBytes = 0;  ///< the input words
  int gapBytes = 1; ///< ignored, while the core computes
  int statusByte = 0;
  int outBytes = 0; ///< the output words, after the status byte
  int totalBytes() const { return inBytes + gapBytes + 1 + outBytes; }
};

/// The core clock over the SPI clock at the fastest: each sclk half period is 4 core cycles,
/// 2 to 3 of them spent in the synchronisers (rtl_templates/shiftlaw_spi.v derives it).
constexpr int kMinClocksPerSclk = 8;

/// The frame of a design with these ports, latency and initiation interval: enough gap bytes
/// that at kMinClocksPerSclk the result is in before the status byte loads.
SpiFrame spiFrame(const std::vector<runtime::PortFormat>& inputs,
                  const std::vector<runtime::PortFormat>& outputs, int latency, int interval);

} // namespace shiftlaw::sim
