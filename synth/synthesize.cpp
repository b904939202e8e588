#include "synth/synthesize.h"

#include "compiler/targets/targets.h"
#include "sim/design_dir.h"
#include "support/atomic_file.h"
#include "support/diagnostics.h"
#include "support/subprocess.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>
#include <sstream>

namespace shiftlaw::synth {

namespace fs = std::filesystem;

namespace {

int countCells(const nlohmann::json& cells, const std::vector<std::string>& prefixes) {
  int n = 0;
  for (auto& [type, count] : cells.items())
    for (const auto& p : prefixes)
      if (type.rfind(p, 0) == 0) n += count.get<int>();
  return n;
}

} // namespace

namespace {

struct Netlist {
  nlohmann::json cells;
  int dsps = 0, luts = 0, ffs = 0, carries = 0;
  int brams = 0;               ///< block RAMs: the function tables (iCE40 EBR, xc7 RAMB)
  std::vector<double> fmax;    ///< nextpnr's, sorted
  std::vector<double> icetime; ///< icetime's estimate of the same placements, sorted
  int preAdders = -1;          ///< DSP48E1 cells using the pre-adder (xc7 only)
  nlohmann::json utilisation;
};

/// icetime's "Timing estimate: T ns (F MHz)" for a placed and routed .asc.
double icetimeMhz(const std::string& device, const fs::path& asc, const fs::path& work,
                  const std::string& tag) {
  std::string out = (work / (tag + "-icetime.log")).string();
  fs::path rpt = work / (tag + "-icetime.rpt");
  if (runCommand({"icetime", "-d", device, "-m", "-r", rpt.string(), asc.string()}, out) != 0)
    userError(nullptr, {}, "E-tool", fmt::format("icetime failed (see {})", out));
  std::string text = readFile(out);
  auto at = text.find("Timing estimate:");
  auto open = text.find('(', at), mhz = text.find("MHz", at);
  if (at == std::string::npos || open == std::string::npos || mhz == std::string::npos)
    userError(nullptr, {}, "E-tool", fmt::format("no timing estimate in {}", out));
  return std::stod(text.substr(open + 1, mhz - open - 1));
}

/// DSP48E1 cells whose pre-adder is in use (USE_DPORT = "TRUE") in a yosys JSON netlist.
int countPreAdderCells(const fs::path& netlist) {
  nlohmann::json j = nlohmann::json::parse(readFile(netlist));
  int n = 0;
  for (auto& [name, module] : j["modules"].items())
    for (auto& [cell, c] : module["cells"].items())
      if (c["type"] == "DSP48E1" && c["parameters"].value("USE_DPORT", "") == "TRUE") ++n;
  return n;
}

/// yosys on `sources` with top `top`; for a target the table places (the UP5K) also nextpnr
/// over `seeds` placements when the design fits the part's DSPs.
/// `tick` hears of each tool run that finishes (yosys once, then nextpnr per seed).
Netlist build(const fs::path& work, const std::string& tag, const std::string& sources,
              const std::string& top, const TargetCaps& target, int seeds, std::ostream* log,
              const std::function<void(const std::string&)>& tick) {
  Netlist n;
  std::string ylog = (work / (tag + "-yosys.log")).string();
  fs::remove(ylog);
  bool place = target.places();
  std::string script = fmt::format("read_verilog {}; {} -top {}; tee -q -o {} stat -json", sources,
                                   target.yosysSynth, top, (work / (tag + "-stat.json")).string());
  fs::path netlist = work / (tag + "-netlist.json");
  if (place || target.preAdder) script += fmt::format("; write_json {}", netlist.string());
  if (log) *log << fmt::format("synth: yosys ({}) on {}\n", target.yosysSynth, top);
  if (runCommand({"yosys", "-q", "-p", script}, ylog) != 0)
    userError(nullptr, {}, "E-tool", fmt::format("yosys failed (see {})", ylog));
  tick(tag + ": yosys");
  nlohmann::json stat = nlohmann::json::parse(readFile(work / (tag + "-stat.json")));
  n.cells = stat["design"]["num_cells_by_type"];
  n.dsps = countCells(n.cells, {"SB_MAC16", "DSP48", "MULT18X18", "$mul"});
  n.luts = countCells(n.cells, {"SB_LUT4", "LUT", "$lut", "TRELLIS_SLICE", "LUT4"});
  n.ffs = countCells(n.cells, {"SB_DFF", "FD", "TRELLIS_FF", "$dff", "$_DFF"});
  n.carries = countCells(n.cells, {"SB_CARRY", "CARRY", "CCU2C"});
  n.brams = countCells(n.cells, {"SB_RAM40_4K", "RAMB18", "RAMB36", "DP16KD", "$mem"});
  if (target.preAdder) n.preAdders = countPreAdderCells(netlist);
  if (!place || n.dsps > target.dspBlocks) return n;
  for (int seed = 1; seed <= seeds; ++seed) {
    std::string pnrLog = (work / fmt::format("{}-nextpnr-{}.log", tag, seed)).string();
    fs::remove(pnrLog);
    fs::path rep = work / fmt::format("{}-nextpnr-{}.json", tag, seed);
    fs::path asc = work / fmt::format("{}-{}.asc", tag, seed);
    std::string device = "--" + target.nextpnrDevice;
    if (log)
      *log << fmt::format("synth: {} {} --package {} ({}), seed {}\n", target.nextpnr, device,
                          target.package, tag, seed);
    int rc = runCommand({target.nextpnr, device, "--package", target.package, "--json",
                         (work / (tag + "-netlist.json")).string(), "--pcf",
                         (work / "pins.pcf").string(), "--freq", "12", "--seed",
                         std::to_string(seed), "--report", rep.string(), "--asc", asc.string()},
                        pnrLog);
    if (rc != 0)
      userError(nullptr, {}, "E-tool", fmt::format("{} failed (see {})", target.nextpnr, pnrLog));
    nlohmann::json pnr = nlohmann::json::parse(readFile(rep));
    double achieved = 1e9;
    for (auto& [clock, v] : pnr["fmax"].items())
      achieved = std::min(achieved, v["achieved"].get<double>());
    n.fmax.push_back(achieved);
    n.utilisation = pnr["utilization"];
    n.icetime.push_back(
        icetimeMhz(target.nextpnrDevice, asc, work, fmt::format("{}-{}", tag, seed)));
    tick(fmt::format("{}: nextpnr seed {}", tag, seed));
  }
  std::sort(n.fmax.begin(), n.fmax.end());
  std::sort(n.icetime.begin(), n.icetime.end());
  return n;
}

nlohmann::ordered_json describe(const Netlist& n) {
  nlohmann::ordered_json j;
  j["cells"] = n.cells;
  j["dsps"] = n.dsps;
  j["luts"] = n.luts;
  j["ffs"] = n.ffs;
  j["carries"] = n.carries;
  j["brams"] = n.brams;
  if (!n.fmax.empty()) {
    j["fmax_mhz"] = n.fmax[n.fmax.size() / 2];
    j["fmax_mhz_per_seed"] = n.fmax;
    j["utilization"] = n.utilisation;
    // Cross-check; icetime is pessimistic through SB_MAC16 paths (reference/fpga.md).
    j["icetime_mhz"] = n.icetime[n.icetime.size() / 2];
    j["icetime_mhz_per_seed"] = n.icetime;
  }
  if (n.preAdders >= 0) j["pre_adders"] = n.preAdders;
  return j;
}

} // namespace

SynthResult synthesize(const std::string& dirName, const SynthOptions& o) {
  fs::path dir = fs::absolute(dirName);
  sim::DesignFiles design = sim::readDesignDir(dirName);
  std::string reportText = design.reportText;
  nlohmann::json report = design.report;
  std::string top = design.top;
  const TargetCaps& caps =
      targetCaps(o.target.empty() ? report.value("target", "generic") : o.target);
  const std::string& target = caps.name;
  bool ice40 = caps.family == "ice40";
  fs::path work = dir / ".synth" / target;
  fs::create_directories(work);
  std::string core = (dir / (top + ".v")).string();
  // The baseline writes every term as a product of inputs: a law with sin/cos/tanh has none.
  bool baseline = design.law.implementedFunctions.empty();
  if (baseline) std::ofstream(work / "naive.v") << naiveBaseline(top, reportText, design.law);
  std::string designSources = core, designTop = top, naiveSources = (work / "naive.v").string(),
              naiveTop = top + "_naive";
  if (ice40) {
    // Both designs inside the same serial wrapper, so they place on the SG48 package.
    std::ofstream(work / "wrapper.v") << serialWrapper(top, top, reportText);
    if (baseline)
      std::ofstream(work / "naive_wrapper.v") << serialWrapper(top, top + "_naive", reportText);
    std::ofstream(work / "pins.pcf") << up5kPins();
    designSources += " " + (work / "wrapper.v").string();
    designTop = top + "_serial";
    naiveSources += " " + (work / "naive_wrapper.v").string();
    naiveTop = top + "_naive_serial";
  }
  // Progress counts tool runs: yosys, then nextpnr per seed, for the design and the baseline.
  double done = 0, total = (caps.places() ? 1.0 + o.seeds : 1.0) * (baseline ? 2 : 1);
  auto tick = [&](const std::string& what) {
    if (o.onProgress) o.onProgress(++done, total, what);
  };
  Netlist ours = build(work, "design", designSources, designTop, caps, o.seeds, o.log, tick);
  Netlist naive;
  if (baseline) naive = build(work, "naive", naiveSources, naiveTop, caps, o.seeds, o.log, tick);
  if (o.onProgress) o.onProgress(total, total, "done"); // a baseline too large to place
  SynthResult r;
  r.dsps = ours.dsps;
  r.luts = ours.luts;
  r.ffs = ours.ffs;
  r.carries = ours.carries;
  r.brams = ours.brams;
  r.hasBaseline = baseline;
  r.fmaxMhz = ours.fmax.empty() ? 0 : ours.fmax[ours.fmax.size() / 2];
  nlohmann::ordered_json out;
  out["top"] = top;
  out["target"] = target;
  nlohmann::ordered_json mine = describe(ours);
  for (auto& [k, v] : mine.items())
    out[k] = v;
  out["predicted_dsps"] = report["ops"]["dsp_mults"];
  if (caps.preAdder) out["predicted_pre_adders"] = report["ops"].value("pre_adders", 0);
  if (ice40) out["wrapper"] = "serial (shift registers, 7 pins on UP5K SG48)";
  if (!baseline) {
    out["baseline"] = {{"skipped", "the law applies sin, cos or tanh; the naive baseline writes "
                                   "polynomials only"}};
    r.json = out.dump(2) + "\n";
    writeFileAtomic((dir / "synth.json").string(), r.json);
    return r;
  }
  nlohmann::ordered_json base = describe(naive);
  base["style"] = "a * for every product and every constant, one flat sum";
  if (caps.places() && naive.dsps > caps.dspBlocks) base["fits"] = false;
  out["baseline"] = base;
  auto ratio = [](int a, int b) { return b > 0 ? static_cast<double>(a) / b : 0.0; };
  out["baseline_over_design"] = {{"dsps", ratio(naive.dsps, ours.dsps)},
                                 {"luts", ratio(naive.luts, ours.luts)},
                                 {"ffs", ratio(naive.ffs, ours.ffs)}};
  r.json = out.dump(2) + "\n";
  writeFileAtomic((dir / "synth.json").string(), r.json);
  r.baselineDsps = naive.dsps;
  r.baselineLuts = naive.luts;
  return r;
}

} // namespace shiftlaw::synth
