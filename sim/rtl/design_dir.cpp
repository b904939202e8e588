#include "sim/rtl/design_dir.h"

#include "support/diagnostics.h"

#include <fmt/format.h>

namespace shiftlaw::sim {

namespace fs = std::filesystem;

namespace {

/// nlohmann's messages start with "[json.exception.type.N] ": the reader wants the rest.
std::string jsonReason(const std::exception& e) {
  std::string m = e.what();
  if (m.rfind("[json.exception.", 0) == 0) {
    size_t close = m.find("] ");
    if (close != std::string::npos) m = m.substr(close + 2);
  }
  return m;
}

} // namespace

nlohmann::json readJsonFile(const fs::path& path) {
  std::string text = readFile(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    userError(nullptr, {}, "E-design",
              fmt::format("'{}' is not valid JSON ({}): the design is damaged; compile it again",
                          path.string(), jsonReason(e)));
  }
}

DesignFiles readDesignDir(const std::string& dirName) {
  fs::path dir(dirName);
  std::error_code ec;
  if (!fs::exists(dir, ec))
    userError(nullptr, {}, "E-io", fmt::format("'{}' does not exist", dirName));
  if (!fs::is_directory(dir, ec))
    userError(nullptr, {}, "E-design",
              fmt::format("'{}' is a file, not a compiled design directory", dirName));
  if (!fs::exists(dir / "report.json", ec) && fs::exists(dir / "compile" / "report.json", ec))
    userError(nullptr, {}, "E-design",
              fmt::format("'{}' is a run directory, not a compiled design: its design is {}",
                          dirName, (dir / "compile").string()));
  if (!fs::exists(dir / "report.json", ec))
    userError(nullptr, {}, "E-design",
              fmt::format("'{}' is not a compiled design (it has no report.json): write one "
                          "with shiftlaw compile LAW --out {}",
                          dirName, dirName));
  DesignFiles d;
  d.dir = dir;
  d.reportText = readFile(dir / "report.json");
  d.report = readJsonFile(dir / "report.json");
  fs::path current = dir / "report.json";
  try {
    d.top = d.report.at("top").get<std::string>();
    d.latency = d.report.at("latency_cycles").get<int>();
    d.initiationInterval = d.report.value("initiation_interval", 1);
    current = dir / "model.json";
    d.tape = runtime::tapeFromJson(readFile(current));
    current = dir / "law_impl.json";
    readJsonFile(current); // a syntax error with its position
    d.law = runtime::lawImplFromJson(readFile(current));
  } catch (const UserError&) {
    throw;
  } catch (const std::exception& e) {
    userError(nullptr, {}, "E-design",
              fmt::format("'{}' is damaged ({}): compile the design again", current.string(),
                          jsonReason(e)));
  }
  for (const char* ext : {".v", ".c", ".h"})
    if (!fs::exists(dir / (d.top + ext), ec))
      userError(nullptr, {}, "E-design",
                fmt::format("'{}' is incomplete: {}{} is missing; compile the design again",
                            dirName, d.top, ext));
  return d;
}

} // namespace shiftlaw::sim
