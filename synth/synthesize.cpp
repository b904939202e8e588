#include "synth/synthesize.h"

#include "compiler/frontend/diagnostics.h"
#include "sim/subprocess.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>

namespace shiftlaw::synth {

namespace fs = std::filesystem;

namespace {

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) userError(nullptr, {}, "E-io", fmt::format("cannot read '{}'", p.string()));
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string synthCommand(const std::string& target) {
  if (target == "ice40up5k") return "synth_ice40 -dsp";
  if (target == "ice40hx8k") return "synth_ice40";
  if (target == "xc7") return "synth_xilinx -family xc7";
  if (target == "ecp5") return "synth_ecp5";
  if (target == "generic") return "synth";
  userError(nullptr, {}, "E-usage", fmt::format("synth: unknown target '{}'", target));
}

int countCells(const nlohmann::json& cells, const std::vector<std::string>& prefixes) {
  int n = 0;
  for (auto& [type, count] : cells.items())
    for (const auto& p : prefixes)
      if (type.rfind(p, 0) == 0) n += count.get<int>();
  return n;
}

} // namespace

SynthResult synthesize(const std::string& dirName, const SynthOptions& o) {
  fs::path dir = fs::absolute(dirName);
  if (!fs::exists(dir / "report.json"))
    userError(nullptr, {}, "E-io",
              fmt::format("'{}' is not a compiled design (no report.json)", dirName));
  std::string reportText = readFile(dir / "report.json");
  nlohmann::json report = nlohmann::json::parse(reportText);
  std::string top = report.at("top");
  std::string target = o.target.empty() ? report.value("target", "generic") : o.target;
  bool ice40 = target.rfind("ice40", 0) == 0;
  fs::path work = dir / ".synth" / target;
  fs::create_directories(work);
  std::string log = (work / "yosys.log").string();
  fs::remove(log);
  std::string sources = (dir / (top + ".v")).string();
  std::string synthTop = top;
  if (ice40) {
    std::ofstream(work / "wrapper.v") << serialWrapper(top, reportText);
    std::ofstream(work / "pins.pcf") << up5kPins();
    sources += " " + (work / "wrapper.v").string();
    synthTop = top + "_serial";
  }
  std::string script = fmt::format("read_verilog {}; {} -top {}; tee -q -o {} stat -json", sources,
                                   synthCommand(target), synthTop, (work / "stat.json").string());
  if (ice40) script += fmt::format("; write_json {}", (work / "netlist.json").string());
  if (o.log) *o.log << fmt::format("synth: yosys ({}) on {}\n", synthCommand(target), top);
  if (sim::runCommand({"yosys", "-q", "-p", script}, log) != 0)
    userError(nullptr, {}, "E-tool", fmt::format("yosys failed (see {})", log));
  nlohmann::json stat = nlohmann::json::parse(readFile(work / "stat.json"));
  nlohmann::json cells = stat["design"]["num_cells_by_type"];
  SynthResult r;
  r.dsps = countCells(cells, {"SB_MAC16", "DSP48", "MULT18X18", "$mul"});
  r.luts = countCells(cells, {"SB_LUT4", "LUT", "$lut", "TRELLIS_SLICE", "LUT4"});
  r.ffs = countCells(cells, {"SB_DFF", "FD", "TRELLIS_FF", "$dff", "$_DFF"});
  r.carries = countCells(cells, {"SB_CARRY", "CARRY", "CCU2C"});
  nlohmann::ordered_json out;
  out["top"] = top;
  out["target"] = target;
  out["cells"] = cells;
  out["dsps"] = r.dsps;
  out["luts"] = r.luts;
  out["ffs"] = r.ffs;
  out["carries"] = r.carries;
  out["predicted_dsps"] = report["ops"]["dsp_mults"];
  if (target == "ice40up5k") {
    std::vector<double> fmax;
    nlohmann::json utilisation;
    for (int seed = 1; seed <= o.seeds; ++seed) {
      std::string pnrLog = (work / fmt::format("nextpnr-{}.log", seed)).string();
      fs::remove(pnrLog);
      fs::path rep = work / fmt::format("nextpnr-{}.json", seed);
      if (o.log)
        *o.log << fmt::format("synth: nextpnr-ice40 --up5k --package sg48, seed {}\n", seed);
      int rc =
          sim::runCommand({"nextpnr-ice40", "--up5k", "--package", "sg48", "--json",
                           (work / "netlist.json").string(), "--pcf", (work / "pins.pcf").string(),
                           "--freq", "12", "--seed", std::to_string(seed), "--report", rep.string(),
                           "--asc", (work / "design.asc").string()},
                          pnrLog);
      if (rc != 0)
        userError(nullptr, {}, "E-tool", fmt::format("nextpnr-ice40 failed (see {})", pnrLog));
      nlohmann::json pnr = nlohmann::json::parse(readFile(rep));
      double achieved = 1e9;
      for (auto& [clock, v] : pnr["fmax"].items())
        achieved = std::min(achieved, v["achieved"].get<double>());
      fmax.push_back(achieved);
      utilisation = pnr["utilization"];
    }
    std::sort(fmax.begin(), fmax.end());
    r.fmaxMhz = fmax[fmax.size() / 2];
    out["fmax_mhz"] = r.fmaxMhz;
    out["fmax_mhz_per_seed"] = fmax;
    out["utilization"] = utilisation;
    out["wrapper"] = "serial (shift registers, 7 pins on UP5K SG48)";
  }
  r.json = out.dump(2) + "\n";
  std::string tmp = (dir / "synth.json.tmp").string();
  std::ofstream(tmp) << r.json;
  fs::rename(tmp, dir / "synth.json");
  return r;
}

} // namespace shiftlaw::synth
