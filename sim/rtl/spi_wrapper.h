// The SPI controller around a compiled core: module <core>_spi, the peripheral of
// rtl_templates/shiftlaw_spi.v with the core's ports in the frame of sim/rtl/spi_frame.h. synth
// places it on a board (synth/boards.h); cosim --interface spi simulates it (sim/rtl/rtl_model.h).
// docs/spi.md describes the frame and the timing.
#pragma once

#include "sim/rtl/design_dir.h"
#include "sim/rtl/spi_frame.h"

#include <string>

namespace shiftlaw::sim {

/// The frame of a compiled design.
SpiFrame spiFrameOf(const DesignFiles& design);

/// Module <core>_spi: the peripheral (module shiftlaw_spi, spiPeripheral()) around module
/// `core` (the design `top` or its naive baseline), with the ports of `design`.
std::string spiWrapper(const std::string& top, const std::string& core, const DesignFiles& design);
/// rtl_templates/shiftlaw_spi.v, as written.
std::string spiPeripheral();

} // namespace shiftlaw::sim
