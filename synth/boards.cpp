// The boards: rtl_templates/board_top.v.in (SB_HFOSC, power-on reset, the MISO pad) around
// the SPI controller, and each board's pins from rtl_templates/boards/.
#include "synth/boards.h"

#include "sim/rtl/rtl_template.h"
#include "support/diagnostics.h"

namespace shiftlaw::synth {

const std::vector<Board>& boards() {
  static const std::vector<Board> all = {
      {"upduino3", "UPduino v3.0", "ice40up5k"},
      {"icebreaker", "iCEBreaker", "ice40up5k"},
  };
  return all;
}

const Board& boardByName(const std::string& name) {
  for (const auto& b : boards())
    if (b.name == name) return b;
  SHIFTLAW_ASSERT(false, "unknown board (the CLI checks the choice)");
}

std::string boardTop(const Board& board, const std::string& top, const std::string& core,
                     int clockMhz) {
  // SB_HFOSC divides its 48 MHz by 1, 2, 4 or 8.
  std::string div = clockMhz == 48   ? "0b00"
                    : clockMhz == 24 ? "0b01"
                    : clockMhz == 12 ? "0b10"
                                     : "0b11";
  SHIFTLAW_ASSERT(clockMhz == 48 || clockMhz == 24 || clockMhz == 12 || clockMhz == 6,
                  "SB_HFOSC runs at 48, 24, 12 or 6 MHz");
  return sim::instantiate("board_top.v.in", {{"TOP", top},
                                             {"BOARD", board.name},
                                             {"BOARD_NAME", board.title},
                                             {"BOARD_TOP", core + "_" + board.name},
                                             {"WRAPPER", core + "_spi"},
                                             {"CLOCK_MHZ", std::to_string(clockMhz)},
                                             {"CLKHF_DIV", div}});
}

std::string boardPins(const Board& board) {
  return sim::instantiate("boards/" + board.name + ".pcf", {});
}

} // namespace shiftlaw::synth
