#include "tools/plant_options.h"

#include <filesystem>
#include <iostream>
#include <fstream>
#include <sstream>

namespace shiftlaw::tools {

namespace {} // namespace

LoadedDesign loadDesign(const std::string& law, const std::string& rtlDir,
                        const std::string& dialect, const std::string& inputs,
                        const std::string& outputs, bool needDirectory) {
  LoadedDesign d;
  std::filesystem::path dir = rtlDir;
  if (rtlDir.empty()) {
    CompileOptions o;
    o.frontend.dialect = parseDialect(dialect);
    o.frontend.inputs = inputs;
    o.frontend.outputs = outputs;
    CompiledDesign c = compileLaw(law, o);
    for (const auto& w : c.warnings)
      std::cerr << w << "\n";
    if (!needDirectory) {
      d.tape = runtime::tapeFromJson(c.tapeJson);
      d.implJson = c.implJson;
      return d;
    }
    // A per-law directory, so the verilated model is cached between runs.
    dir = std::filesystem::temp_directory_path() / "shiftlaw-eval" /
          std::filesystem::path(law).filename();
    writeDesign(c, dir.string());
  }
  try {
    d.dir = dir.string();
    d.tape = runtime::tapeFromJson(readFile(dir / "model.json"));
    d.implJson = readFile((dir / "law_impl.json").string());
  } catch (const UserError&) {
    throw;
  } catch (const std::exception& e) {
    userError(nullptr, {}, "E-io",
              fmt::format("'{}' holds a malformed design: {}", dir.string(), e.what()));
  }
  return d;
}

} // namespace shiftlaw::tools
