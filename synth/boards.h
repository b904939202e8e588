// The boards synth --board places the SPI controller on (sim/rtl/spi_wrapper.h): a top module
// clocked by the UP5K's internal oscillator, and the board's pin constraints.
#pragma once

#include <string>
#include <vector>

namespace shiftlaw::synth {

struct Board {
  std::string name;   ///< as --board takes it
  std::string title;  ///< as people call it
  std::string target; ///< the part's capability table
};

/// upduino3 and icebreaker, both iCE40 UP5K SG48.
const std::vector<Board>& boards();
const Board& boardByName(const std::string& name);

/// Module <core>_<board>: SB_HFOSC at clockMhz (48, 24, 12 or 6), a power-on reset and the
/// tristate MISO pad around <core>_spi.
std::string boardTop(const Board& board, const std::string& top, const std::string& core,
                     int clockMhz);
/// The board's .pcf for boardTop's pins.
std::string boardPins(const Board& board);

} // namespace shiftlaw::synth
