// The cosim front end of the harness with the SPI controller in the loop (cosim --interface
// spi): every control step is one SPI transaction by the master model of spi_master.h, and
// the command comes back from MISO. The same C ABI as cosim_lib.cpp, so sim/rtl/rtl_model.cpp
// loads either, plus the transaction-level calls the SPI tests drive.
#include "spi_master.h"

using CosimDesign = harness::SpiDesign;
#include "cosim_abi.h"

extern "C" {

/// One frame per vector at the fastest SPI clock, CS high for 4 to 35 cycles between frames.
/// 0; 1 when the bus misbehaved; 2 when a status byte was not fresh or skipped a sequence
/// number; 3 when an output's sign extension was wrong.
int sl_run(void* design, const int64_t* in, int64_t* out, int n, uint64_t* cycles) {
  auto* d = static_cast<harness::SpiDesign*>(design);
  uint8_t mosi[harness::kFrameBytes], miso[harness::kFrameBytes];
  uint64_t start = d->cycles();
  for (int v = 0; v < n; ++v) {
    harness::packFrame(in + static_cast<size_t>(v) * harness::kInputs, mosi);
    uint8_t before = d->lastStatus();
    if (!d->transfer(mosi, miso, harness::kFrameBytes, harness::SpiTiming{}).empty()) return 1;
    uint8_t status = miso[harness::kStatusByte];
    d->setLastStatus(status);
    if (!(status & 0x80) || ((status >> 4) & 7) != ((((before >> 4) & 7) + 1) & 7)) return 2;
    if (!harness::unpackFrame(miso, out + static_cast<size_t>(v) * harness::kOutputs)) return 3;
    d->idle(4 + static_cast<uint64_t>(v * 7 % 32));
  }
  if (cycles) *cycles += d->cycles() - start;
  return 0;
}

// Transaction level, for the SPI tests and measureSpiStep (sim/rtl/rtl_model.cpp).
int sl_spi_frame_bytes() {
  return harness::kFrameBytes;
}
void sl_spi_pack(const int64_t* in, uint8_t* frame) {
  harness::packFrame(in, frame);
}
/// One transaction; 0, or 1 when the bus misbehaved.
int sl_spi_transfer(void* design, const uint8_t* mosi, uint8_t* miso, int bytes, int clocksPerSclk,
                    int jitter, int abortAfterBits) {
  harness::SpiTiming t{clocksPerSclk, jitter, abortAfterBits};
  return static_cast<harness::SpiDesign*>(design)->transfer(mosi, miso, bytes, t).empty() ? 0 : 1;
}
void sl_spi_idle(void* design, uint64_t cycles) {
  static_cast<harness::SpiDesign*>(design)->idle(cycles);
}
/// Core cycles from the first to the last sampling sclk edge of the last transaction.
uint64_t sl_spi_transfer_cycles(void* design) {
  return static_cast<harness::SpiDesign*>(design)->lastTransferCycles();
}
int sl_spi_fresh(void* design) {
  return static_cast<harness::SpiDesign*>(design)->fresh() ? 1 : 0;
}

} // extern "C"
