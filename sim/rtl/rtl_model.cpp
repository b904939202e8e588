#include "sim/rtl/rtl_model.h"

#include "sim/rtl/design_dir.h"

#include "compiler/targets/targets.h"
#include "sim/controllers.h"
#include "sim/rtl/netlist.h"
#include "sim/rtl/spi_frame.h"
#include "sim/rtl/spi_wrapper.h"
#include "sim/rtl/verilator_build.h"
#include "sim/rtl/verilator_harness.h"
#include "support/diagnostics.h"
#include "support/shared_object.h"
#include "support/subprocess.h"
#include "support/text.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <mutex>

namespace shiftlaw::sim {

namespace fs = std::filesystem;

namespace {

std::mutex buildMutex;

} // namespace

std::shared_ptr<RtlLibrary> RtlLibrary::load(const std::string& dirName, bool trace,
                                             RtlInterface interface,
                                             const std::string& netlistTarget) {
  std::lock_guard<std::mutex> lock(buildMutex);
  fs::path dir(dirName);
  DesignFiles design = readDesignDir(dirName);
  std::string top = design.top;
  bool spi = interface == RtlInterface::Spi;
  // With SPI the model is the controller <top>_spi: the peripheral, the wrapper, the core.
  std::vector<std::pair<std::string, std::string>> sources = {
      {top + ".v", readFile(dir / (top + ".v"))}};
  if (spi) {
    sources.push_back({"shiftlaw_spi.v", spiPeripheral()});
    sources.push_back({top + "_spi.v", spiWrapper(top, top, design)});
  }
  std::string model = spi ? top + "_spi" : top;
  if (!netlistTarget.empty()) {
    // The whole model (with SPI, the controller around the core) as yosys builds it.
    std::string all;
    for (const auto& [name, text] : sources)
      all += text + "\n";
    const TargetCaps& target = targetCaps(netlistTarget);
    SimulationNetlist net = synthesiseForSimulation(all, model, target, dir / ".cosim");
    if (!net.simulatable()) {
      std::vector<std::string> cells;
      for (const auto& [type, n] : net.unmodelled)
        cells.push_back(type);
      userError(nullptr, {}, "E-limit",
                fmt::format("the {} netlist of '{}' ({}) cannot be simulated: yosys has no "
                            "simulation model of {}",
                            target.name, dirName, net.describeCells(), fmt::join(cells, ", ")));
    }
    sources = {{model + "_netlist.v", net.verilog}};
  }
  std::string verilog;
  for (const auto& [name, text] : sources)
    verilog += name + '\x01' + text + '\x01';
  std::vector<HarnessFile> harness =
      harnessFiles(design, spi ? HarnessFrontEnd::CosimSpi : HarnessFrontEnd::Cosim);
  // The trace flag changes how the library is built, not its sources.
  fs::path so = cachedBuild(
      dir / ".cosim", verilog + "\x01" + harnessKey(harness) + (trace ? "trace" : "no-trace"),
      "model.so", [&](const BuildSite& site) {
        writeHarness(site.dir, harness);
        std::vector<fs::path> files;
        for (const auto& [name, text] : sources) {
          std::ofstream(site.dir / name) << text;
          files.push_back(site.dir / name);
        }
        std::string log = (site.dir / "build.log").string();
        HarnessBuild b;
        b.sources = files;
        b.top = model;
        b.buildDir = site.dir;
        b.log = log;
        b.trace = trace;
        b.harnessSource = site.dir / harness.back().name;
        b.includeDirs = {site.dir.string()};
        b.extra = {"-shared", "-fPIC"};
        b.output = site.output;
        if (!buildHarnessBinary(b))
          userError(nullptr, {}, "E-build",
                    fmt::format("building the RTL model of '{}' failed (see {})", dirName, log));
      });
  auto lib = std::shared_ptr<RtlLibrary>(new RtlLibrary);
  lib->object_ = SharedObject::open(so);
  auto sym = [&](const char* name) { return lib->object_->symbol(name); };
  lib->api_.create = reinterpret_cast<void* (*)()>(sym("sl_create"));
  lib->api_.destroy = reinterpret_cast<void (*)(void*)>(sym("sl_destroy"));
  lib->api_.run =
      reinterpret_cast<int (*)(void*, const int64_t*, int64_t*, int, uint64_t*)>(sym("sl_run"));
  lib->api_.openVcd = reinterpret_cast<int (*)(void*, const char*)>(sym("sl_open_vcd"));
  lib->api_.latency = reinterpret_cast<int (*)()>(sym("sl_latency"));
  if (spi) {
    SpiApi& s = lib->spi_;
    s.frameBytes = reinterpret_cast<int (*)()>(sym("sl_spi_frame_bytes"));
    s.pack = reinterpret_cast<void (*)(const int64_t*, uint8_t*)>(sym("sl_spi_pack"));
    s.transfer = reinterpret_cast<int (*)(void*, const uint8_t*, uint8_t*, int, int, int, int)>(
        sym("sl_spi_transfer"));
    s.idle = reinterpret_cast<void (*)(void*, uint64_t)>(sym("sl_spi_idle"));
    s.transferCycles = reinterpret_cast<uint64_t (*)(void*)>(sym("sl_spi_transfer_cycles"));
    s.fresh = reinterpret_cast<int (*)(void*)>(sym("sl_spi_fresh"));
    lib->interface_ = RtlInterface::Spi;
  }
  return lib;
}

SpiStep measureSpiStep(const RtlLibrary& lib, const runtime::Tape& tape, double clockMhz) {
  SHIFTLAW_ASSERT(lib.interface() == RtlInterface::Spi, "an SPI step of a parallel model");
  const RtlLibrary::SpiApi& spi = lib.spi();
  void* model = lib.api().create();
  std::vector<int64_t> in(tape.inputs.size(), 0);
  std::vector<uint8_t> mosi(static_cast<size_t>(spi.frameBytes())), miso(mosi.size());
  spi.pack(in.data(), mosi.data());
  int rc =
      spi.transfer(model, mosi.data(), miso.data(), spi.frameBytes(), kMinClocksPerSclk, 0, -1);
  SpiStep step;
  step.transferCycles = spi.transferCycles(model);
  step.frameBytes = spi.frameBytes();
  step.sclkMhz = clockMhz / kMinClocksPerSclk;
  lib.api().destroy(model);
  if (rc != 0) throw RtlMismatch("SPI controller failure: the peripheral misdrove MISO");
  return step;
}

RtlLaw::RtlLaw(const std::string& dir, runtime::Tape tape, bool trace, RtlInterface interface)
    : RtlLaw(RtlLibrary::load(dir, trace, interface), std::move(tape)) {}

RtlLaw::RtlLaw(std::shared_ptr<RtlLibrary> lib, runtime::Tape tape)
    : lib_(std::move(lib)), tape_(std::move(tape)), in_(tape_.inputs.size()),
      rtl_(tape_.outputs.size()), ref_(tape_.outputs.size()), scratch_(tape_.numSlots) {
  model_ = lib_->api().create();
}

RtlLaw::~RtlLaw() {
  if (model_) lib_->api().destroy(model_);
}

void RtlLaw::openVcd(const std::string& path) {
  if (lib_->api().openVcd(model_, path.c_str()) != 0)
    userError(nullptr, {}, "E-usage", "this RTL model was built without tracing");
}

void RtlLaw::runBatch(const int64_t* in, int64_t* out, int n) {
  int rc = lib_->api().run(model_, in, out, n, &cycles_);
  if (rc == 0) return;
  if (lib_->interface() == RtlInterface::Spi)
    throw RtlMismatch(fmt::format("SPI controller failure at step {}: {}", steps_,
                                  rc == 1 ? "the peripheral misdrove MISO"
                                  : rc == 2
                                      ? "the status byte was not fresh or skipped a sequence number"
                                      : "an output's sign extension was wrong"));
  throw RtlMismatch(
      fmt::format("RTL timing violation: an output did not appear exactly {} after its "
                  "input (step {})",
                  plural(lib_->api().latency(), "cycle"), steps_));
}

void RtlLaw::act(const float* obs, double* action) {
  for (size_t i = 0; i < in_.size(); ++i)
    in_[i] = quantizeInput(obs[i], tape_.inputs[i]);
  runBatch(in_.data(), rtl_.data(), 1);
  tape_.run(in_.data(), ref_.data(), scratch_.data());
  if (rtl_ != ref_) {
    std::string ins, outs;
    for (size_t i = 0; i < in_.size(); ++i)
      ins +=
          fmt::format("{}{}={} (obs {:.9g})", i ? ", " : "", tape_.inputs[i].name, in_[i], obs[i]);
    for (size_t k = 0; k < rtl_.size(); ++k)
      outs += fmt::format("{}{}: RTL {} vs interpreter {}", k ? ", " : "", tape_.outputs[k].name,
                          rtl_[k], ref_[k]);
    throw RtlMismatch(fmt::format(
        "RTL/interpreter mismatch in episode {} (seed) at control step {}: inputs {}; outputs {}",
        seed_, episodeStep_, ins, outs));
  }
  for (size_t k = 0; k < rtl_.size(); ++k)
    action[k] = dequantizeOutput(rtl_[k], tape_.outputs[k]);
  ++steps_;
  ++episodeStep_;
}

} // namespace shiftlaw::sim
