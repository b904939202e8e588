// shiftlaw cosim DIR: the compiled Verilog, verilated, in closed loop with a plant. Every
// control step is checked bit for bit against the interpreter; the RTL returns must equal the
// fixed-point returns exactly; the float law (as written) runs on the same seeds for comparison.
#include "sim/controllers.h"
#include "sim/episode.h"
#include "sim/plot.h"
#include "sim/rtl_batch.h"
#include "sim/rtl_model.h"
#include "support/atomic_file.h"
#include "support/text.h"
#include "tools/commands.h"
#include "tools/options.h"
#include "tools/plant_options.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <iostream>
#include <memory>
#include <thread>

namespace shiftlaw::tools {

Command registerCosim(CLI::App& app) {
  struct Flags {
    std::string dir, env, seeds = "0..999", json, csv, vcd, plot;
    PlantFlags plant;
    double clockMhz = 12;
    size_t batch = 64;
    unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  };
  auto f = std::make_shared<Flags>();
  app.add_option("dir", f->dir, "a compiled design directory")->required();
  addChoice(app, "--env", f->env, "the plant", envChoices())->required();
  addSeeds(app, "--seeds", f->seeds, "episodes: reset seeds A..B, inclusive");
  addOutputPath(app, "--json", f->json, "per-episode results and the summary");
  addOutputPath(app, "--csv", f->csv, "trajectories of the first seed (RTL and float law)");
  addOutputPath(app, "--vcd", f->vcd, "a waveform of the first episode");
  addOutputPath(app, "--plot", f->plot, "a PNG of the first seed's trajectories (gnuplot)");
  addNumber(app, "--batch", f->batch, "episodes streamed through one RTL instance in lockstep",
            size_t{1}, size_t{4096});
  addNumber(app, "--clock-mhz", f->clockMhz, "FPGA clock, for the latency report", 0.001, 10000.0);
  addNumber(app, "--threads", f->threads, "worker threads", 1u, 256u);
  addPlantFlags(app, f->plant);
  return [f]() -> int {
    sim::EnvId env = sim::parseEnv(f->env);
    sim::PlantSetup setup = f->plant.setup(env);
    std::vector<uint64_t> seeds = sim::parseSeeds(f->seeds);
    LoadedDesign design = loadDesign("", f->dir, "law", "", "", true);
    auto lib = sim::RtlLibrary::load(design.dir, !f->vcd.empty());
    nlohmann::ordered_json out;
    std::string csv;
    double controlPeriod = 0;
    int status = sim::withPlant(env, setup, [&](auto prototype) -> int {
      using Plant = decltype(prototype);
      checkShape<Plant>(env, design.tape);
      std::vector<sim::EpisodeRecord> rtl;
      try {
        if (!f->vcd.empty()) {
          sim::RtlLaw traced(lib, design.tape);
          traced.openVcd(f->vcd);
          sim::runEpisode(prototype, traced, seeds.front());
        }
        rtl = sim::evaluate(
            prototype, [&] { return std::make_unique<sim::RtlLaw>(lib, design.tape); }, seeds,
            f->threads);
      } catch (const sim::RtlMismatch& e) {
        std::cout << "cosim: FAILED\n" << e.what() << "\n";
        return 1;
      }
      warnIfClamped(rtl);
      auto fixed = sim::evaluate(
          prototype, [&] { return std::make_unique<sim::FixedLaw>(design.tape); }, seeds,
          f->threads);
      auto flt = sim::evaluate(
          prototype,
          [&] {
            return std::make_unique<sim::FloatLaw>(
                sim::FloatLaw::fromLawImpl(design.implJson, false));
          },
          seeds, f->threads);
      for (size_t i = 0; i < seeds.size(); ++i)
        if (rtl[i].ret != fixed[i].ret || rtl[i].steps != fixed[i].steps) {
          std::cout << fmt::format("cosim: FAILED\nseed {}: RTL return {} ({} steps) differs from "
                                   "fixed-point {} ({} steps)\n",
                                   seeds[i], rtl[i].ret, rtl[i].steps, fixed[i].ret,
                                   fixed[i].steps);
          return 1;
        }
      if (!f->csv.empty() || !f->plot.empty()) {
        sim::TrajectoryLog rtlLog, floatLog;
        sim::RtlLaw r(lib, design.tape);
        sim::runEpisode(prototype, r, seeds.front(), &rtlLog);
        sim::FloatLaw fl = sim::FloatLaw::fromLawImpl(design.implJson, false);
        sim::runEpisode(prototype, fl, seeds.front(), &floatLog);
        csv = sim::trajectoryCsv(env, {{"rtl", &rtlLog}, {"float", &floatLog}});
      }
      sim::Summary sr = sim::summarize(rtl), sf = sim::summarize(flt);
      out = nlohmann::ordered_json::parse(sim::summaryJson(sim::envName(env), "rtl", rtl));
      out["fixed_mean"] = sim::summarize(fixed).mean;
      out["float_mean"] = sf.mean;
      out["float_std"] = sf.std;
      out["rtl_equals_fixed"] = true;
      int latency = lib->api().latency();
      controlPeriod = sim::controlPeriod(prototype);
      out["latency_cycles"] = latency;
      out["latency_us"] = latency / f->clockMhz;
      if (controlPeriod > 0)
        out["latency_fraction_of_control_period"] = latency / (f->clockMhz * 1e6) / controlPeriod;
      std::cout << fmt::format(
          "cosim {} over {}: RTL == interpreter on every step; RTL mean {:.3f} "
          "(std {:.3f}) == fixed mean; float law mean {:.3f} (std {:.3f}); latency {} "
          "= {:.2f} us at {} MHz\n",
          sim::envName(env), plural(static_cast<long long>(seeds.size()), "episode"), sr.mean,
          sr.std, sf.mean, sf.std, plural(latency, "cycle"), latency / f->clockMhz, f->clockMhz);
      return 0;
    });
    if (status != 0) return status;
    // Reorder so the summary reads first and the episodes last.
    nlohmann::ordered_json episodes = out["episodes"];
    out.erase("episodes");
    out["episodes"] = episodes;
    if (!f->json.empty()) writeFileAtomic(f->json, out.dump(1) + "\n");
    if (!f->csv.empty()) writeFileAtomic(f->csv, csv);
    if (!f->plot.empty()) {
      std::vector<std::string> ports;
      for (const auto& p : design.tape.inputs)
        ports.push_back(p.name);
      for (const auto& p : design.tape.outputs)
        ports.push_back(p.name);
      sim::renderFigure(sim::trajectoryFigure(env, ports, csv, controlPeriod, seeds.front()),
                        f->plot);
    }
    return 0;
  };
}

} // namespace shiftlaw::tools
