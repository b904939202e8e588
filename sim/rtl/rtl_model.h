// The compiled Verilog as an in-process controller: verilated into a shared library (cached
// under DIR/.cosim/<content hash>/) with a small C ABI, loaded with dlopen. The library is the
// harness verify uses (rtl_templates/harness/harness.h) behind cosim_lib.cpp.
//
// Every control step the RtlLaw quantises the observation into the input formats (as FixedLaw
// does), streams the vector into the design, clocks it until out_valid (checking that this
// happens exactly latency_cycles edges after the vector was accepted), sign-extends the outputs
// and checks them against the tape interpreter bit for bit. A mismatch throws RtlMismatch with
// the step, the inputs and both outputs.
//
// Latency model: the action computed from the observation sampled at step k is applied during
// step k. That is honest because the pipeline's latency (latency_cycles at the FPGA clock, e.g.
// 11 cycles = 0.9 us at 12 MHz) is a small fraction of any control period here (5 ms to 50 ms);
// cosim reports that fraction.
#pragma once

#include "runtime/tape.h"
#include "sim/controllers.h"
#include "support/shared_object.h"

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace shiftlaw::sim {

struct RtlMismatch : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// How the model talks to the core: its parallel ports (one vector per cycle), or a control
/// step per SPI transaction through the controller <top>_spi (rtl_templates/shiftlaw_spi.v).
enum class RtlInterface { Parallel, Spi };

/// The shared library of one design (built on first use, thread-safe to instantiate from).
class RtlLibrary {
public:
  /// Builds (or reuses) the library for design directory `dir`; `trace` adds VCD support.
  /// `netlistTarget` (not empty): the model is not the Verilog but its netlist as yosys
  /// synthesises it for that target, through yosys's cell models (sim/rtl/netlist.h); a netlist
  /// with a cell yosys has no model of is a UserError (E-limit). Throws UserError when
  /// verilator, yosys or the compiler fails.
  static std::shared_ptr<RtlLibrary> load(const std::string& dir, bool trace = false,
                                          RtlInterface interface = RtlInterface::Parallel,
                                          const std::string& netlistTarget = "");

  struct Api {
    void* (*create)();
    void (*destroy)(void*);
    int (*run)(void*, const int64_t*, int64_t*, int, uint64_t*);
    int (*openVcd)(void*, const char*);
    int (*latency)();
  };
  const Api& api() const { return api_; }

  /// The transaction-level calls of harness/cosim_spi_lib.cpp (RtlInterface::Spi only).
  struct SpiApi {
    int (*frameBytes)();
    void (*pack)(const int64_t*, uint8_t*);
    int (*transfer)(void*, const uint8_t*, uint8_t*, int, int, int, int);
    void (*idle)(void*, uint64_t);
    uint64_t (*transferCycles)(void*);
    int (*fresh)(void*);
  };
  const SpiApi& spi() const { return spi_; }
  RtlInterface interface() const { return interface_; }

private:
  std::shared_ptr<SharedObject> object_;
  Api api_{};
  SpiApi spi_{};
  RtlInterface interface_ = RtlInterface::Parallel;
};

/// One instance of the design, one per thread.
class RtlLaw {
public:
  RtlLaw(const std::string& dir, runtime::Tape tape, bool trace = false,
         RtlInterface interface = RtlInterface::Parallel);
  RtlLaw(std::shared_ptr<RtlLibrary> lib, runtime::Tape tape);
  ~RtlLaw();
  RtlLaw(const RtlLaw&) = delete;
  RtlLaw& operator=(const RtlLaw&) = delete;

  void beginEpisode(uint64_t seed) {
    seed_ = seed;
    episodeStep_ = 0;
  }
  void act(const float* obs, double* action);
  /// Runs `n` quantised vectors back to back at one per cycle (II = 1): the batch interface.
  void runBatch(const int64_t* in, int64_t* out, int n);
  void openVcd(const std::string& path);
  uint64_t cycles() const { return cycles_; }
  uint64_t steps() const { return steps_; }
  int clampedInputs(const float* obs) const { return inputsOutside(tape_.inputs, obs); }

private:
  std::shared_ptr<RtlLibrary> lib_;
  void* model_ = nullptr;
  runtime::Tape tape_;
  std::vector<int64_t> in_, rtl_, ref_, scratch_;
  uint64_t cycles_ = 0, steps_ = 0, seed_ = 0, episodeStep_ = 0;
};

/// A control step over SPI (cosim --interface spi): one transaction at the fastest SPI clock.
struct SpiStep {
  uint64_t transferCycles = 0; ///< core cycles from the first sclk edge to the last one
  int frameBytes = 0;
  double sclkMhz = 0;
};

/// One control step's SPI transaction on a fresh instance of `lib` (RtlInterface::Spi): the
/// core cycles from its first sclk edge to its last, at the fastest SPI clock.
SpiStep measureSpiStep(const RtlLibrary& lib, const runtime::Tape& tape, double clockMhz);

} // namespace shiftlaw::sim
