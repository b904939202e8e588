// The Verilator harness shared by `shiftlaw verify` (verify_main.cpp) and the RTL cosim model
// (cosim_lib.cpp): the reset sequence, packing an input vector into the model's ports, sign
// extension of the outputs, and the streaming loop that checks every result's latency.
//
// Fixed C++ with no placeholder: the design comes from ports.h, which shiftlaw writes beside
// this file from rtl_templates/harness/ports.h.in (the top module, its ports as X-macros, the
// latency and the initiation interval).
#pragma once

#include "ports.h"
#include "verilated.h"
#if VM_TRACE
#include "verilated_vcd_c.h"
#endif

#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

namespace harness {

using ports::kInputs, ports::kOutputs; // the counts of SL_INPUTS and SL_OUTPUTS

/// The low `width` bits of a port value; width 64 keeps all of them (a shift by 64 is
/// undefined).
constexpr uint64_t lowBits(int64_t v, int width) {
  return width >= 64 ? static_cast<uint64_t>(v)
                     : static_cast<uint64_t>(v) & ((uint64_t{1} << width) - 1);
}

/// A `width`-bit two's complement port value as an int64_t (width 64 needs no extension).
constexpr int64_t signExtend(uint64_t r, int width) {
  if (width < 64 && (r >> (width - 1) & 1)) r |= ~uint64_t{0} << width;
  return static_cast<int64_t>(r);
}

/// One instance of the design, reset and ready to stream.
class Design {
public:
  Design() { reset(); }
  ~Design() {
#if VM_TRACE
    if (vcd_) vcd_->close();
#endif
    dut_.final();
  }
  Design(const Design&) = delete;
  Design& operator=(const Design&) = delete;

#if VM_TRACE
  /// Dumps every signal into a VCD file from now on.
  void openVcd(const char* path) {
    ctx_.traceEverOn(true);
    vcd_ = std::make_unique<VerilatedVcdC>();
    dut_.trace(vcd_.get(), 99);
    vcd_->open(path);
  }
#endif

  /// Streams `n` vectors of kInputs values from `in`, one per cycle the design accepts (with
  /// in_valid low on every seventh edge when `bubbles`), and writes kOutputs values per vector
  /// to `out`. Each result must raise out_valid exactly kLatency edges after its vector was
  /// accepted, counting the accepting edge as the first. Adds the edges to `cycles`; returns
  /// "" or what went wrong first.
  std::string stream(const int64_t* in, int64_t* out, uint64_t n, bool bubbles, uint64_t* cycles) {
    std::vector<uint64_t> acceptedAt(n);
    uint64_t sent = 0, received = 0, edge = 0;
    // Far beyond any correct schedule: only a pipeline that stopped gets here.
    const uint64_t limit = static_cast<uint64_t>(ports::kInterval + 7) * (n + 8) + 1000;
    while (received < n) {
      bool bubble = bubbles && edge % 7 == 3;
      if (sent < n && !bubble) {
        setInputs(in + sent * kInputs);
        dut_.in_valid = 1;
      } else {
        dut_.in_valid = 0;
      }
      dut_.eval();
      bool accepted = dut_.in_valid && dut_.in_ready;
      halfCycle(1);
      ++edge;
      if (accepted) acceptedAt[sent++] = edge;
      if (dut_.out_valid) {
        if (received >= sent)
          return "out_valid with no vector in flight at edge " + std::to_string(edge);
        uint64_t expected = acceptedAt[received] + ports::kLatency - 1;
        if (edge != expected)
          return "vector " + std::to_string(received) + ": out_valid after edge " +
                 std::to_string(edge) + ", expected " + std::to_string(expected) + " (latency " +
                 std::to_string(ports::kLatency) + ")";
        getOutputs(out + received * kOutputs);
        ++received;
      }
      halfCycle(0);
      if (edge > limit) return "pipeline stalled";
    }
    dut_.in_valid = 0;
    if (cycles) *cycles += edge;
    return "";
  }

private:
  /// Three clock edges with rst high clear the pipeline's valid bits.
  void reset() {
    dut_.clk = 0;
    dut_.rst = 1;
    dut_.in_valid = 0;
    dut_.eval();
    for (int k = 0; k < 3; ++k) {
      halfCycle(1);
      halfCycle(0);
    }
    dut_.rst = 0;
    dut_.eval();
  }

  void halfCycle(int clk) {
    dut_.clk = clk;
    dut_.eval();
#if VM_TRACE
    if (vcd_) vcd_->dump(time_);
#endif
    ++time_;
  }

  void setInputs(const int64_t* v) {
    int i = 0;
#define SL_SET(port, width)                                                                        \
  dut_.port = static_cast<std::remove_reference_t<decltype(dut_.port)>>(lowBits(v[i++], width));
    SL_INPUTS(SL_SET)
#undef SL_SET
    (void)v;
    (void)i;
  }

  void getOutputs(int64_t* r) {
    int k = 0;
#define SL_GET(port, width) r[k++] = signExtend(static_cast<uint64_t>(dut_.port), width);
    SL_OUTPUTS(SL_GET)
#undef SL_GET
    (void)r;
    (void)k;
  }

  VerilatedContext ctx_;
  ports::Dut dut_{&ctx_};
#if VM_TRACE
  std::unique_ptr<VerilatedVcdC> vcd_;
#endif
  uint64_t time_ = 0; ///< half cycles, the VCD's time stamps
};

} // namespace harness
