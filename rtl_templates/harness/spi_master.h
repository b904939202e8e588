// An SPI master (mode 0, MSB first) driving the SPI controller <top>_spi of one design, cycle
// by cycle: the flight computer's side of rtl_templates/shiftlaw_spi.v. cosim --interface spi
// runs every control step through it (cosim_spi_lib.cpp), and the transaction tests drive it
// with their own frames, gaps, aborts and clock ratios.
//
// Time is counted in core clock cycles; the master changes its pins between two rising edges
// of clk, as an asynchronous master would, with a half sclk period of `clocksPerSclk / 2`
// cycles plus a random stretch of up to `jitter` cycles. MISO is read when sclk rises.
#pragma once

#include "ports.h"
#include "verilated.h"
#if VM_TRACE
#include "verilated_vcd_c.h"
#endif

#include <cstdint>
#include <memory>
#include <random>
#include <vector>

namespace harness {

using ports::kInputs, ports::kOutputs; // the counts of SL_INPUTS and SL_OUTPUTS
#define SL_BYTES(port, width) +((width) + 7) / 8
constexpr int kInBytes = 0 SL_INPUTS(SL_BYTES);
constexpr int kOutBytes = 0 SL_OUTPUTS(SL_BYTES);
#undef SL_BYTES
constexpr int kStatusByte = kInBytes + ports::kSpiGapBytes;
constexpr int kFrameBytes = kStatusByte + 1 + kOutBytes;

/// How the master clocks one transaction.
struct SpiTiming {
  int clocksPerSclk = 8;   ///< core cycles per sclk period (even; 8 is the fastest allowed)
  int jitter = 0;          ///< up to this many extra cycles on every half period
  int abortAfterBits = -1; ///< raise CS after this many bits (-1: the whole frame)
};

class SpiDesign {
public:
  explicit SpiDesign(uint64_t seed = 1) : rng_(seed) { reset(); }
  ~SpiDesign() {
#if VM_TRACE
    if (vcd_) vcd_->close();
#endif
    dut_.final();
  }
  SpiDesign(const SpiDesign&) = delete;
  SpiDesign& operator=(const SpiDesign&) = delete;

#if VM_TRACE
  void openVcd(const char* path) {
    ctx_.traceEverOn(true);
    vcd_ = std::make_unique<VerilatedVcdC>();
    dut_.trace(vcd_.get(), 99);
    vcd_->open(path);
  }
#endif

  /// CS high and sclk low for `n` cycles.
  void idle(uint64_t n) {
    dut_.cs_n = 1;
    dut_.sclk = 0;
    for (uint64_t k = 0; k < n; ++k)
      tick();
  }

  /// One transaction of `bytes` bytes (fewer bits if aborted): writes mosi, reads miso (the
  /// bits that were clocked). Returns "" or what the peripheral did wrong on the bus.
  std::string transfer(const uint8_t* mosi, uint8_t* miso, int bytes, const SpiTiming& t) {
    int bits = t.abortAfterBits >= 0 ? t.abortAfterBits : 8 * bytes;
    for (int k = 0; k < bytes; ++k)
      miso[k] = 0;
    dut_.cs_n = 0;
    dut_.sclk = 0;
    for (int b = 0; b < bits; ++b) {
      dut_.mosi = (mosi[b / 8] >> (7 - b % 8)) & 1;
      wait(t); // sclk low: the peripheral has shifted MISO on the falling edge
      if (!dut_.miso_oe) return "MISO not driven while selected";
      if (b == 0) firstEdge_ = cycles_;
      miso[b / 8] = static_cast<uint8_t>(miso[b / 8] | (dut_.miso & 1) << (7 - b % 8));
      lastEdge_ = cycles_;
      dut_.sclk = 1;
      wait(t);
      dut_.sclk = 0;
    }
    wait(t);
    dut_.cs_n = 1;
    tick();
    if (dut_.miso_oe) return "MISO still driven after CS rose";
    return "";
  }

  /// Cycles from the first rising sclk edge of the last transaction to its last.
  uint64_t lastTransferCycles() const {
    return lastEdge_ - firstEdge_;
  }
  uint64_t cycles() const {
    return cycles_;
  }
  bool fresh() const {
    return dut_.fresh;
  }
  /// The status byte cosim read last (sequence 0 after reset).
  uint8_t lastStatus() const {
    return lastStatus_;
  }
  void setLastStatus(uint8_t s) {
    lastStatus_ = s;
  }

private:
  void reset() {
    dut_.clk = 0;
    dut_.rst = 1;
    dut_.cs_n = 1;
    dut_.sclk = 0;
    dut_.mosi = 0;
    dut_.eval();
    for (int k = 0; k < 3; ++k)
      tick();
    dut_.rst = 0;
    dut_.eval();
    cycles_ = 0;
  }

  void wait(const SpiTiming& t) {
    int n = t.clocksPerSclk / 2;
    if (t.jitter > 0) n += static_cast<int>(rng_() % static_cast<uint64_t>(t.jitter + 1));
    for (int k = 0; k < n; ++k)
      tick();
  }

  void tick() {
    dut_.clk = 1;
    dut_.eval();
    dump();
    dut_.clk = 0;
    dut_.eval();
    dump();
    ++cycles_;
  }

  void dump() {
#if VM_TRACE
    if (vcd_) vcd_->dump(time_);
#endif
    ++time_;
  }

  VerilatedContext ctx_;
  ports::Dut dut_{&ctx_};
#if VM_TRACE
  std::unique_ptr<VerilatedVcdC> vcd_;
#endif
  std::mt19937_64 rng_;
  uint8_t lastStatus_ = 0;
  uint64_t cycles_ = 0, time_ = 0, firstEdge_ = 0, lastEdge_ = 0;
};

/// Input vector -> the frame's bytes: each value sign-extended to whole bytes, MSB first.
inline void packFrame(const int64_t* in, uint8_t* frame) {
  for (int k = 0; k < kFrameBytes; ++k)
    frame[k] = 0;
  int at = 0, i = 0;
#define SL_PACK(port, width)                                                                       \
  for (int k = ((width) + 7) / 8 - 1; k >= 0; --k)                                                 \
    frame[at++] = static_cast<uint8_t>(static_cast<uint64_t>(in[i]) >> (8 * k));                   \
  ++i;
  SL_INPUTS(SL_PACK)
#undef SL_PACK
  (void)in;
  (void)at;
  (void)i;
}

/// The frame's output bytes -> output values; false when a value's extension bits are not
/// copies of its sign (the wrapper sign-extends, so that is a bug).
inline bool unpackFrame(const uint8_t* frame, int64_t* out) {
  int at = kStatusByte + 1, k = 0;
  bool ok = true;
#define SL_UNPACK(port, width)                                                                     \
  {                                                                                                \
    constexpr int bytes = ((width) + 7) / 8;                                                       \
    uint64_t v = 0;                                                                                \
    for (int j = 0; j < bytes; ++j)                                                                \
      v = v << 8 | frame[at++];                                                                    \
    int64_t full = bytes == 8 ? static_cast<int64_t>(v)                                            \
                              : static_cast<int64_t>(v << (64 - 8 * bytes)) >> (64 - 8 * bytes);   \
    int64_t narrow = (width) == 64                                                                 \
                         ? full                                                                    \
                         : static_cast<int64_t>(static_cast<uint64_t>(full) << (64 - (width))) >>  \
                               (64 - (width));                                                     \
    ok = ok && narrow == full;                                                                     \
    out[k++] = full;                                                                               \
  }
  SL_OUTPUTS(SL_UNPACK)
#undef SL_UNPACK
  (void)frame;
  (void)out;
  (void)at;
  (void)k;
  return ok;
}

} // namespace harness
