#include "sim/rtl/netlist.h"

#include "support/diagnostics.h"
#include "support/shared_object.h"
#include "support/subprocess.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <unistd.h>

namespace shiftlaw::sim {

namespace fs = std::filesystem;

namespace {

/// `yosys -V`, once per process: a yosys upgrade must not reuse netlists it did not make.
const std::string& yosysVersion() {
  static const std::string v = [] {
    fs::path log = fs::temp_directory_path() / fmt::format("shiftlaw-yosys-{}.log", ::getpid());
    int rc = runCommand({"yosys", "-V"}, log.string());
    std::string text = rc == 0 ? readFile(log) : "";
    fs::remove(log);
    if (text.empty())
      userError(nullptr, {}, "E-tool",
                "'yosys -V' failed: yosys is needed to synthesise the netlist (scripts/setup.sh "
                "installs it)");
    return text;
  }();
  return v;
}

void runYosys(const std::string& script, const fs::path& log, const std::string& what) {
  if (runCommand({"yosys", "-q", "-p", script}, log.string()) != 0)
    userError(nullptr, {}, "E-tool", fmt::format("yosys failed {} (see {})", what, log.string()));
}

std::map<std::string, int> cellsByType(const fs::path& statJson) {
  nlohmann::json j = nlohmann::json::parse(readFile(statJson));
  std::map<std::string, int> cells;
  for (auto& [type, n] : j["design"]["num_cells_by_type"].items())
    cells[type] = n.get<int>();
  return cells;
}

/// The netlist's cells that are not yosys's own ($...): those without a model survive flattening.
std::map<std::string, int> vendorCellsIn(const std::map<std::string, int>& cells) {
  std::map<std::string, int> out;
  for (const auto& [type, n] : cells)
    if (!type.empty() && type[0] != '$') out[type] = n;
  return out;
}

} // namespace

std::string SimulationNetlist::describeCells() const {
  std::vector<std::pair<std::string, int>> list(vendorCells.begin(), vendorCells.end());
  auto rank = [](const std::string& type) {
    bool dsp = type.find("MAC") != std::string::npos || type.find("DSP") != std::string::npos ||
               type.find("MULT") != std::string::npos;
    bool ram = type.find("RAM") != std::string::npos || type.find("DP16") != std::string::npos;
    return dsp ? 0 : ram ? 1 : 2;
  };
  std::stable_sort(list.begin(), list.end(), [&](const auto& a, const auto& b) {
    if (rank(a.first) != rank(b.first)) return rank(a.first) < rank(b.first);
    return a.second > b.second;
  });
  std::vector<std::string> parts;
  for (const auto& [type, n] : list)
    parts.push_back(fmt::format("{} {}", n, type));
  return parts.empty() ? "yosys's gates only" : fmt::format("{}", fmt::join(parts, ", "));
}

namespace {

/// What modelNetlist left in `dir`: the netlists and their cell counts.
SimulationNetlist readModelled(const fs::path& dir, const std::string& vendorVerilog,
                               const TargetCaps& target) {
  SimulationNetlist n;
  n.target = target.name;
  n.vendorVerilog = vendorVerilog;
  n.vendorCells = vendorCellsIn(cellsByType(dir / "vendor-stat.json"));
  n.unmodelled = vendorCellsIn(cellsByType(dir / "flat-stat.json"));
  // A model the flow reads as an empty shell (TargetCaps::cellsWithoutModel) flattens into
  // nothing, and its outputs would float: such cells are named, not simulated.
  for (const auto& type : target.cellsWithoutModel)
    if (n.vendorCells.count(type)) n.unmodelled[type] = n.vendorCells[type];
  n.verilog = readFile(dir / "flat.v");
  return n;
}

} // namespace

SimulationNetlist modelNetlist(const std::string& vendorVerilog, const std::string& top,
                               const TargetCaps& target, const fs::path& work) {
  fs::create_directories(work);
  fs::path vendor = work / "vendor.v";
  { std::ofstream(vendor, std::ios::binary) << vendorVerilog; }
  // hierarchy first: yosys 0.23's stat -json writes a broken object for a design without a top.
  runYosys(fmt::format("read_verilog {}; hierarchy -top {}; tee -q -o {} stat -json",
                       vendor.string(), top, (work / "vendor-stat.json").string()),
           work / "vendor-stat.log", "reading the netlist");
  // proc before flatten: each model is elaborated once, not once per instance.
  std::string models = target.cellModels.empty() ? "" : target.cellModels + "; ";
  runYosys(fmt::format("read_verilog {}; {}hierarchy -top {}; proc; flatten; opt_clean; "
                       "tee -q -o {} stat -json; write_verilog -noattr {}",
                       vendor.string(), models, top, (work / "flat-stat.json").string(),
                       (work / "flat.v").string()),
           work / "flatten.log", "flattening the netlist through its cell models");
  return readModelled(work, vendorVerilog, target);
}

SimulationNetlist synthesiseForSimulation(const std::string& rtl, const std::string& top,
                                          const TargetCaps& target, const fs::path& cacheRoot) {
  std::string key = fmt::format("netlist\x01{}\x01{}\x01{}\x01{}\x01{}", yosysVersion(),
                                target.yosysSynth, target.cellModels, top, rtl);
  fs::path product = cachedBuild(cacheRoot, key, "synthesised.v", [&](const BuildSite& site) {
    fs::path core = site.dir / (top + ".v");
    { std::ofstream(core, std::ios::binary) << rtl; }
    runYosys(fmt::format("read_verilog {}; {} -top {}; write_verilog -noattr {}", core.string(),
                         target.yosysSynth, top, site.output.string()),
             site.dir / "synth.log", fmt::format("synthesising the core ({})", target.yosysSynth));
    modelNetlist(readFile(site.output), top, target, site.dir);
  });
  return readModelled(product.parent_path(), readFile(product), target);
}

} // namespace shiftlaw::sim
