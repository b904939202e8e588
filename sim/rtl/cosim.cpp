#include "sim/rtl/cosim.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace shiftlaw::sim {

std::string rtlFixedMismatch(const std::vector<uint64_t>& seeds,
                             const std::vector<EpisodeRecord>& rtl,
                             const std::vector<EpisodeRecord>& fixed) {
  for (size_t i = 0; i < seeds.size(); ++i)
    if (rtl[i].ret != fixed[i].ret || rtl[i].steps != fixed[i].steps)
      return fmt::format("seed {}: RTL return {} ({} steps) differs from fixed-point {} ({} steps)",
                         seeds[i], rtl[i].ret, rtl[i].steps, fixed[i].ret, fixed[i].steps);
  return "";
}

std::string cosimJson(EnvId env, const CosimRun& run, int coreLatency, double clockMhz,
                      const SpiStep* spi) {
  double latency = spi ? static_cast<double>(spi->transferCycles) : coreLatency;
  auto out = nlohmann::ordered_json::parse(summaryJson(envName(env), "rtl", run.rtl));
  Summary sf = summarize(run.flt);
  out["fixed_mean"] = summarize(run.fixed).mean;
  out["float_mean"] = sf.mean;
  out["float_std"] = sf.std;
  out["rtl_equals_fixed"] = run.failure.empty();
  out["interface"] = spi ? "spi" : "parallel";
  if (spi)
    out["spi"] = {{"frame_bytes", spi->frameBytes},
                  {"sclk_mhz", spi->sclkMhz},
                  {"core_latency_cycles", coreLatency}};
  out["latency_cycles"] = latency;
  out["latency_us"] = latency / clockMhz;
  if (run.controlDt > 0)
    out["latency_fraction_of_control_period"] = latency / (clockMhz * 1e6) / run.controlDt;
  // The summary reads first, the episodes last.
  nlohmann::ordered_json episodes = out["episodes"];
  out.erase("episodes");
  out["episodes"] = episodes;
  return out.dump(1) + "\n";
}

} // namespace shiftlaw::sim
