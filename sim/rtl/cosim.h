// cosim as a library: the compiled Verilog, verilated, in closed loop with a plant. Each
// control step is checked bit for bit against the interpreter (RtlLaw), the RTL episodes must
// equal the fixed-point ones exactly (return and length), and the float law as written runs
// on the same seeds for comparison.
#pragma once

#include "sim/controllers.h"
#include "sim/episode.h"
#include "sim/plants/registry.h"
#include "sim/plot.h"
#include "sim/rtl/rtl_model.h"

#include <memory>
#include <string>
#include <vector>

namespace shiftlaw::sim {

struct CosimOptions {
  std::vector<uint64_t> seeds;
  unsigned threads = 1;
  std::string vcd;           ///< a waveform of the first episode, when given
  bool trajectories = false; ///< the first seed's RTL and float trajectories (trajectoryCsv)
  /// Episodes run: the RTL, fixed-point and float passes over the seeds, one after another.
  ProgressCallback onProgress;
};

struct CosimRun {
  std::vector<EpisodeRecord> rtl, fixed, flt;
  std::string failure;  ///< why the RTL and the fixed-point model differ; "" when they agree
  std::string csv;      ///< with `trajectories`
  double controlDt = 0; ///< the plant's control period (controlPeriod, registry.h)
};

/// The first seed whose RTL episode (return, steps) differs from the fixed-point one, as
/// cosim reports it; "" when every episode agrees.
std::string rtlFixedMismatch(const std::vector<uint64_t>& seeds,
                             const std::vector<EpisodeRecord>& rtl,
                             const std::vector<EpisodeRecord>& fixed);

/// cosim's JSON record: the RTL summary, the fixed and float means, the latency (cycles, us,
/// and as a fraction of the control period when the plant has one), the episodes last. With
/// `spi`, the latency is the transaction's: first sclk edge to the command read back.
std::string cosimJson(EnvId env, const CosimRun& run, int latencyCycles, double clockMhz,
                      const SpiStep* spi = nullptr);

/// Runs the RTL, fixed-point and float episodes of `options.seeds` on `prototype` (set up): any
/// plant type, in the registry or not.
/// A step where the RTL differs from the interpreter, or an episode where it differs from the
/// fixed-point model, ends the run with `failure` set.
template <typename Plant>
CosimRun cosimulate(const Plant& prototype, const std::shared_ptr<RtlLibrary>& lib,
                    const runtime::Tape& tape, const runtime::ExpandedLaw& law,
                    const CosimOptions& o) {
  CosimRun run;
  run.controlDt = controlPeriod(prototype);
  auto floatLaw = [&] { return FloatLaw::fromLawImpl(law, false); };
  // One bar over the three passes: pass k's episodes count after the k before it.
  auto pass = [&](int k, const char* name) -> ProgressCallback {
    if (!o.onProgress) return {};
    return [&o, k, name](double done, double total, const std::string&) {
      o.onProgress(k * total + done, 3 * total, name);
    };
  };
  try {
    if (!o.vcd.empty()) {
      RtlLaw traced(lib, tape);
      traced.openVcd(o.vcd);
      runEpisode(prototype, traced, o.seeds.front());
    }
    run.rtl = evaluate(
        prototype, [&] { return std::make_unique<RtlLaw>(lib, tape); }, o.seeds, o.threads,
        pass(0, "RTL"));
  } catch (const RtlMismatch& e) {
    run.failure = e.what();
    return run;
  }
  run.fixed = evaluate(
      prototype, [&] { return std::make_unique<FixedLaw>(tape); }, o.seeds, o.threads,
      pass(1, "fixed point"));
  run.flt = evaluate(
      prototype, [&] { return std::make_unique<FloatLaw>(floatLaw()); }, o.seeds, o.threads,
      pass(2, "float"));
  run.failure = rtlFixedMismatch(o.seeds, run.rtl, run.fixed);
  if (!run.failure.empty() || !o.trajectories) return run;
  TrajectoryLog rtlLog, floatLog;
  RtlLaw r(lib, tape);
  runEpisode(prototype, r, o.seeds.front(), &rtlLog);
  FloatLaw fl = floatLaw();
  runEpisode(prototype, fl, o.seeds.front(), &floatLog);
  run.csv = trajectoryCsv(signalNames<Plant>(), {{"rtl", &rtlLog}, {"float", &floatLog}});
  return run;
}

} // namespace shiftlaw::sim
