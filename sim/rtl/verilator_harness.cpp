#include "sim/rtl/verilator_harness.h"

#include "sim/rtl/rtl_template.h"
#include "sim/rtl/spi_wrapper.h"

#include <fmt/format.h>

#include <fstream>

namespace shiftlaw::sim {

namespace {

/// X(port, width) entries of ports.h.in's SL_INPUTS / SL_OUTPUTS.
std::string portList(const std::vector<runtime::PortFormat>& ports) {
  std::string list;
  for (const auto& p : ports)
    list += fmt::format("{}X({}, {})", list.empty() ? "" : " ", p.name, p.width);
  return list;
}

} // namespace

std::string harnessPorts(const DesignFiles& design, bool spi) {
  return instantiate("harness/ports.h.in",
                     {{"TOP", design.top},
                      {"DUT", spi ? design.top + "_spi" : design.top},
                      {"SPI_GAP_BYTES", std::to_string(spi ? spiFrameOf(design).gapBytes : 0)},
                      {"LATENCY", std::to_string(design.latency)},
                      {"INTERVAL", std::to_string(design.initiationInterval)},
                      {"INPUTS", portList(design.tape.inputs)},
                      {"OUTPUTS", portList(design.tape.outputs)}});
}

std::vector<HarnessFile> harnessFiles(const DesignFiles& design, HarnessFrontEnd frontEnd) {
  auto file = [](const std::string& name) -> HarnessFile {
    return {name, std::string(rtlTemplate("harness/" + name))};
  };
  if (frontEnd == HarnessFrontEnd::CosimSpi)
    return {{"ports.h", harnessPorts(design, true)},
            file("spi_master.h"),
            file("cosim_abi.h"),
            file("cosim_spi_lib.cpp")};
  if (frontEnd == HarnessFrontEnd::Verify)
    return {{"ports.h", harnessPorts(design, false)}, file("harness.h"), file("verify_main.cpp")};
  return {{"ports.h", harnessPorts(design, false)},
          file("harness.h"),
          file("cosim_abi.h"),
          file("cosim_lib.cpp")};
}

std::string harnessKey(const std::vector<HarnessFile>& files) {
  std::string key;
  for (const auto& f : files)
    key += f.name + '\x01' + f.text + '\x01';
  return key;
}

void writeHarness(const std::filesystem::path& dir, const std::vector<HarnessFile>& files) {
  for (const auto& f : files)
    std::ofstream(dir / f.name, std::ios::binary) << f.text;
}

} // namespace shiftlaw::sim
