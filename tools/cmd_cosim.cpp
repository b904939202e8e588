// shiftlaw cosim DIR: flags, then sim::cosimulate (sim/rtl/cosim.h does the work and the checks).
#include "compiler/targets/targets.h"
#include "sim/rtl/cosim.h"
#include "sim/rtl/design_dir.h"
#include "support/atomic_file.h"
#include "support/text.h"
#include "tools/commands.h"
#include "tools/options.h"
#include "tools/plant_options.h"

#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <optional>
#include <thread>

namespace shiftlaw::tools {

Command registerCosim(CLI::App& app) {
  struct Flags {
    std::string dir, env, seeds = "0..999", json, csv, vcd, plot;
    PlantFlags plant;
    double clockMhz = 12; ///< when not given: the design's target's (TargetCaps::clockMhz)
    std::string interface = "parallel";
    bool netlist = false;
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
  auto* clock = addNumber(app, "--clock-mhz", f->clockMhz,
                          "FPGA clock, for the latency report (default: the target's, 12 for "
                          "every target; 48 with spi, the UP5K's oscillator)",
                          0.001, 10000.0);
  addChoice(app, "--interface", f->interface,
            "parallel: the core's ports, a vector per cycle; spi: every step one SPI "
            "transaction through the controller synth --board places",
            {"parallel", "spi"});
  app.add_flag("--netlist", f->netlist,
               "run the netlist yosys synthesises for the design's target (with --interface "
               "spi: the SPI controller's), through yosys's own cell models, in place of the "
               "Verilog");
  addNumber(app, "--threads", f->threads, "worker threads", 1u, 256u);
  addPlantFlags(app, f->plant);
  return [f, clock]() -> int {
    sim::EnvId env = sim::parseEnv(f->env);
    sim::PlantSetup setup = f->plant.setup(env);
    sim::CosimOptions co;
    co.seeds = sim::parseSeeds(f->seeds);
    co.threads = f->threads;
    co.vcd = f->vcd;
    co.trajectories = !f->csv.empty() || !f->plot.empty();
    LoadedDesign design = loadDesign("", f->dir, "law", "", "", true);
    bool spi = f->interface == "spi";
    if (clock->count() == 0)
      f->clockMhz =
          spi ? 48
              : targetCaps(sim::readDesignDir(design.dir).report.value("target", "generic"))
                    .clockMhz;
    std::string target = sim::readDesignDir(design.dir).report.value("target", "generic");
    auto lib = sim::RtlLibrary::load(design.dir, !f->vcd.empty(),
                                     spi ? sim::RtlInterface::Spi : sim::RtlInterface::Parallel,
                                     f->netlist ? target : "");
    int latency = lib->api().latency();
    std::optional<sim::SpiStep> step;
    if (spi) step = sim::measureSpiStep(*lib, design.tape, f->clockMhz);
    // The loop is simulated with the command applied in the step it was computed for: a
    // controller whose answer comes after the next sample is not that loop, so say so rather
    // than simulate a loop that cannot be built (issue 32).
    double controlDt =
        sim::withPlant(env, setup, [](const auto& plant) { return sim::controlPeriod(plant); });
    double answerUs =
        spi ? static_cast<double>(step->transferCycles) / f->clockMhz : latency / f->clockMhz;
    if (controlDt > 0 && answerUs * 1e-6 > controlDt)
      userError(
          nullptr, {}, "E-usage",
          fmt::format("the controller answers {:.1f} us after its sample ({}), longer than "
                      "the {:g} ms control period: raise --clock-mhz or lower the control "
                      "rate",
                      answerUs,
                      spi ? fmt::format("an SPI transaction at {:g} MHz", f->clockMhz)
                          : fmt::format("{} at {:g} MHz", plural(latency, "cycle"), f->clockMhz),
                      controlDt * 1e3));
    sim::CosimRun run = sim::withPlant(env, setup, [&](auto prototype) {
      checkShape<decltype(prototype)>(env, design.tape);
      return sim::cosimulate(prototype, lib, design.tape, design.law, co);
    });
    if (!run.failure.empty()) {
      std::cout << "cosim: FAILED\n" << run.failure << "\n";
      return 1;
    }
    warnIfClamped(run.rtl);
    sim::Summary sr = sim::summarize(run.rtl), sf = sim::summarize(run.flt);
    std::string latencyText =
        fmt::format("latency {} = {:.2f} us at {} MHz", plural(latency, "cycle"),
                    latency / f->clockMhz, f->clockMhz);
    if (spi) {
      double us = static_cast<double>(step->transferCycles) / f->clockMhz;
      latencyText = fmt::format(
          "over SPI: {}-byte frames at {:g} MHz sclk, {:.2f} us from the first sclk edge to the "
          "command read back ({} at {} MHz){}",
          step->frameBytes, step->sclkMhz, us, plural(latency, "core cycle"), f->clockMhz,
          run.controlDt > 0 ? fmt::format(", {:.3f} % of the {:g} ms control period",
                                          100 * us * 1e-6 / run.controlDt, run.controlDt * 1e3)
                            : "");
    }
    std::string what = f->netlist ? fmt::format("the {} netlist", target) : "RTL";
    std::cout << fmt::format(
        "cosim {} over {}: {} == interpreter on every step; {} mean {:.3f} "
        "(std {:.3f}) == fixed mean; float law mean {:.3f} (std {:.3f}); {}\n",
        sim::envName(env), plural(static_cast<long long>(co.seeds.size()), "episode"), what,
        f->netlist ? "its" : "RTL", sr.mean, sr.std, sf.mean, sf.std, latencyText);
    if (!f->json.empty())
      writeFileAtomic(f->json,
                      sim::cosimJson(env, run, latency, f->clockMhz, step ? &*step : nullptr));
    if (!f->csv.empty()) writeFileAtomic(f->csv, run.csv);
    if (!f->plot.empty()) {
      std::vector<std::string> ports;
      for (const auto& p : design.tape.inputs)
        ports.push_back(p.name);
      for (const auto& p : design.tape.outputs)
        ports.push_back(p.name);
      sim::renderFigure(sim::trajectoryFigure(env, ports, run.csv, run.controlDt, co.seeds.front()),
                        f->plot);
    }
    return 0;
  };
}

} // namespace shiftlaw::tools
