// Building verilated models at run time. Verilator's own runtime (verilated.cpp,
// verilated_threads.cpp and, for traces, verilated_vcd_c.cpp) does not depend on the design, so
// it is compiled once per Verilator installation, compiler and flags into the shared cache
// (support/shared_object.h) instead of once per design by `verilator --build`: that was about 6
// of the 7 s of a new design's first verify. A design then costs Verilator's C++ generation,
// one compile of its model and one of the harness.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace shiftlaw::sim {

/// Verilator's include directory (the runtime sources and headers).
std::string verilatorInclude();

/// libverilated.a, position independent (it links into executables and shared models alike),
/// built on first use. Throws UserError (E-build) when it does not compile.
std::filesystem::path verilatorRuntime(bool trace);

struct VerilatedModel {
  std::filesystem::path archive; ///< obj/V<top>__ALL.a: the model's classes
  std::filesystem::path objDir;  ///< where Verilator wrote them (V<top>.h is there)
};

/// A harness executable or shared object: Verilog, the harness's own source (which includes
/// V<top>.h) and what else links into it.
struct HarnessBuild {
  std::vector<std::filesystem::path> sources; ///< the Verilog
  std::string top;
  std::filesystem::path buildDir;
  std::string log;
  bool trace = false;
  std::vector<std::string> lintFlags;
  std::filesystem::path harnessSource;
  std::vector<std::string> includeDirs;
  std::vector<std::string> extra; ///< objects and flags for the link (model.o, -shared, -fPIC)
  std::filesystem::path output;
};

/// Verilates, then compiles the model's classes and the harness's source side by side (the two
/// long compiles of a new design: 1.5 s and 0.9 s for the thesis law), then links. Returns false
/// on failure (the log says why).
bool buildHarnessBinary(const HarnessBuild& build);

} // namespace shiftlaw::sim
