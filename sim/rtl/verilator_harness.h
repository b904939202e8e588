// The Verilator harness of one design, from rtl_templates/harness/: the shared core
// (harness.h) and a front end as written, plus ports.h filled in from the design's tape.
// verify (sim/verify/verify.cpp) and the RTL cosim model (sim/rtl/rtl_model.cpp) both build from
// it.
#pragma once

#include "sim/rtl/design_dir.h"

#include <filesystem>
#include <string>
#include <vector>

namespace shiftlaw::sim {

/// Which program the harness becomes.
enum class HarnessFrontEnd {
  Verify,   ///< verify_main.cpp: an executable reading vector files, beside the C model
  Cosim,    ///< cosim_lib.cpp: a shared library with a C ABI (RtlLibrary)
  CosimSpi, ///< cosim_spi_lib.cpp: the same ABI through the SPI controller <top>_spi
};

struct HarnessFile {
  std::string name; ///< as written into the build directory
  std::string text;
};

/// The ports of `design` as rtl_templates/harness/ports.h.in expects them; `spi`: for the SPI
/// controller <top>_spi around it.
std::string harnessPorts(const DesignFiles& design, bool spi = false);

/// ports.h, harness.h and the front end's source (last), ready for a build directory.
std::vector<HarnessFile> harnessFiles(const DesignFiles& design, HarnessFrontEnd frontEnd);

/// All the files' names and texts in one string, for a build cache's content hash.
std::string harnessKey(const std::vector<HarnessFile>& files);

/// Writes the files into `dir` (which exists).
void writeHarness(const std::filesystem::path& dir, const std::vector<HarnessFile>& files);

} // namespace shiftlaw::sim
