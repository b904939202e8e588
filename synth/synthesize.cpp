#include "synth/synthesize.h"

#include "sim/rtl/spi_wrapper.h"
#include "synth/boards.h"

#include "compiler/targets/fit.h"
#include "compiler/targets/targets.h"
#include "sim/rtl/design_dir.h"
#include "support/atomic_file.h"
#include "support/diagnostics.h"
#include "support/subprocess.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <ostream>
#include <sstream>
#include <tuple>

namespace shiftlaw::synth {

namespace fs = std::filesystem;

/// One nextpnr run (seconds; a normal one takes seconds on these designs, but on some
/// placements nextpnr-ice40's router never settles, one wire overused for ever). Once a seed
/// has routed, the others get kRouteMargin times its time (at least kShortestLimit): a design
/// routes in about the same time whatever the seed, and a loop is then found in seconds.
constexpr double kPlaceAndRouteSeconds = 600;
constexpr double kRouteMargin = 20, kShortestLimit = 30;
/// Seeds past the requested ones tried in place of placements that did not route.
constexpr int kSpareSeeds = 3;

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

/// Where and how fast nextpnr places: the pin constraints and the clock it aims for.
struct Placement {
  fs::path pcf;
  int clockMhz;
};

struct Netlist {
  nlohmann::json cells;
  int dsps = 0, luts = 0, ffs = 0, carries = 0;
  int brams = 0;               ///< block RAMs: the function tables (iCE40 EBR, xc7 RAMB)
  std::vector<double> fmax;    ///< nextpnr's, sorted
  std::vector<int> unrouted;   ///< seeds whose placement nextpnr did not route in time
  std::vector<double> icetime; ///< icetime's estimate of the same placements, sorted
  fs::path medianAsc;          ///< the placement whose Fmax is the median: the one packed
  int medianSeed = 0;
  int preAdders = -1; ///< DSP48E1 cells using the pre-adder (xc7 only)
  nlohmann::json utilisation;
  nlohmann::ordered_json criticalPath; ///< the median placement's, from nextpnr's report
  std::vector<FitProblem> problems;    ///< what does not fit the part (then nothing is placed)
  std::string placerOverflow; ///< the cell type nextpnr ran out of places for (the baseline)
  ResourceUse use() const {
    ResourceUse u{dsps, luts, ffs, carries, brams, std::nullopt};
    if (utilisation.contains("ICESTORM_LC"))
      u.placedLogicCells = utilisation["ICESTORM_LC"]["used"].get<int>();
    return u;
  }
};

/// nextpnr's own word that the design does not fit, from its log: "Unable to place cell ...,
/// no BELs remaining to implement cell type 'X'" (or nothing).
std::optional<std::string> nextpnrOverflow(const std::string& logPath) {
  std::string text;
  try {
    text = readFile(logPath);
  } catch (const UserError&) {
    return std::nullopt;
  }
  auto at = text.find("no BELs remaining to implement cell type '");
  if (at == std::string::npos) return std::nullopt;
  at += std::string("no BELs remaining to implement cell type '").size();
  return text.substr(at, text.find('\'', at) - at);
}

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

/// The bitstream: icepack on a routed .asc, checked by reading it back (iceunpack, then icepack
/// again must give the same bytes). Returns the .bin's bytes.
std::string packBitstream(const fs::path& asc, const fs::path& work, const std::string& tag) {
  fs::path bin = work / (tag + ".bin"), back = work / (tag + "-unpacked.asc"),
           again = work / (tag + "-repacked.bin");
  std::string log = (work / (tag + "-icepack.log")).string();
  if (runCommand({"icepack", asc.string(), bin.string()}, log) != 0)
    userError(nullptr, {}, "E-tool", fmt::format("icepack failed (see {})", log));
  if (runCommand({"iceunpack", bin.string(), back.string()}, log) != 0 ||
      runCommand({"icepack", back.string(), again.string()}, log) != 0)
    userError(nullptr, {}, "E-tool",
              fmt::format("iceunpack could not read back the bitstream (see {})", log));
  std::string bytes = readFile(bin);
  if (readFile(again) != bytes)
    userError(nullptr, {}, "E-tool",
              fmt::format("the bitstream does not survive iceunpack and icepack unchanged: {} "
                          "and {} differ",
                          bin.string(), again.string()));
  return bytes;
}

/// sha256sum's digest of a file (coreutils, on every Debian machine).
std::string sha256(const fs::path& file, const fs::path& work) {
  std::string out = (work / "sha256.log").string();
  if (runCommand({"sha256sum", file.string()}, out) != 0)
    userError(nullptr, {}, "E-tool", fmt::format("sha256sum failed (see {})", out));
  std::string text = readFile(out);
  return text.substr(0, text.find(' '));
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

/// What limits a placement's Fmax: the slowest clock's critical path in nextpnr's --report,
/// summarised (its ends, its length, the carry cells and logic levels on it).
nlohmann::ordered_json criticalPath(const nlohmann::json& pnr) {
  nlohmann::ordered_json out;
  if (!pnr.contains("critical_paths")) return out;
  const nlohmann::json* worst = nullptr;
  double worstNs = -1;
  for (const auto& p : pnr["critical_paths"]) {
    double ns = 0;
    for (const auto& step : p["path"])
      ns += step.value("delay", 0.0);
    if (p.value("from", "").find("posedge") != std::string::npos &&
        p.value("to", "").find("posedge") != std::string::npos && ns > worstNs) {
      worst = &p;
      worstNs = ns;
    }
  }
  if (!worst) return out;
  int carries = 0, luts = 0;
  double routing = 0;
  std::string from, to;
  for (const auto& step : (*worst)["path"]) {
    std::string type = step.value("type", ""), cell = step["to"].value("cell", "");
    if (from.empty()) from = step["from"].value("cell", "");
    to = cell;
    if (type == "routing") routing += step.value("delay", 0.0);
    if (type == "logic") (cell.find("CARRY") != std::string::npos ? carries : luts) += 1;
  }
  out["delay_ns"] = worstNs;
  out["routing_ns"] = routing;
  out["from"] = from;
  out["to"] = to;
  out["carry_cells"] = carries;
  out["logic_cells"] = luts;
  return out;
}

/// yosys on `sources` with top `top`; for a target the table places (the UP5K) also nextpnr
/// over `seeds` placements when the design fits the part's DSPs.
/// `tick` hears of each tool run that finishes (yosys once, then nextpnr per seed).
Netlist build(const fs::path& work, const std::string& tag, const std::string& sources,
              const std::string& top, const TargetCaps& target, const Placement& placement,
              int seeds, std::ostream* log, const std::function<void(const std::string&)>& tick) {
  Netlist n;
  std::vector<std::pair<double, nlohmann::ordered_json>> paths; // per seed
  std::vector<std::tuple<double, fs::path, int>> placements;    // Fmax, .asc and seed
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
  // What cannot fit is not placed: nextpnr would only fail on it, after minutes.
  n.problems = fitProblems(target, n.use());
  if (!place || !n.problems.empty()) return n;
  double limit = kPlaceAndRouteSeconds;
  for (int seed = 1; static_cast<int>(n.fmax.size()) < seeds; ++seed) {
    std::string pnrLog = (work / fmt::format("{}-nextpnr-{}.log", tag, seed)).string();
    fs::remove(pnrLog);
    fs::path rep = work / fmt::format("{}-nextpnr-{}.json", tag, seed);
    fs::path asc = work / fmt::format("{}-{}.asc", tag, seed);
    std::string device = "--" + target.nextpnrDevice;
    if (log)
      *log << fmt::format("synth: {} {} --package {} ({}), seed {}\n", target.nextpnr, device,
                          target.package, tag, seed);
    auto start = std::chrono::steady_clock::now();
    int rc = runCommand({target.nextpnr, device, "--package", target.package, "--json",
                         (work / (tag + "-netlist.json")).string(), "--pcf", placement.pcf.string(),
                         "--freq", std::to_string(placement.clockMhz), "--seed",
                         std::to_string(seed), "--report", rep.string(), "--asc", asc.string(),
                         // synth reports Fmax against the clock itself (SynthResult::timingMet)
                         "--timing-allow-fail"},
                        pnrLog, "", limit);
    double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (rc == kTimedOut && static_cast<int>(n.unrouted.size()) < kSpareSeeds) {
      // Another seed is another placement: the median stays over `seeds` routed ones.
      n.unrouted.push_back(seed);
      if (log)
        *log << fmt::format("synth: seed {} did not route in {:.0f} s (nextpnr's router loops on "
                            "some placements; see {}): trying seed {}\n",
                            seed, limit, pnrLog, seed + 1);
      continue;
    }
    if (rc == kTimedOut)
      userError(nullptr, {}, "E-tool",
                fmt::format("{} did not finish placing and routing seed {} in {:.0f} s, nor {} "
                            "seeds before it (its router can loop on a congested placement; see "
                            "{}){}",
                            target.nextpnr, seed, limit, kSpareSeeds, pnrLog,
                            n.fmax.empty() ? ""
                                           : fmt::format(": --seeds {} keeps the placements that "
                                                         "finished",
                                                         n.fmax.size())));
    std::optional<std::string> overflow = rc != 0 ? nextpnrOverflow(pnrLog) : std::nullopt;
    if (overflow && tag == "naive") {
      // The baseline may not fit; that is a finding, not an error.
      n.placerOverflow = *overflow;
      return n;
    }
    if (overflow)
      userError(nullptr, {}, "E-design",
                fmt::format("the design does not fit the {}: nextpnr has no {} left to place it "
                            "on, though the synthesised netlist's {} LUTs, {} FFs and {} carries "
                            "need at least {} of its {} logic cells (see {}); compile with "
                            "--dsp N, a looser --max-error, or fewer inputs",
                            target.name, *overflow, n.luts, n.ffs, n.carries,
                            n.use().logicCellsAtLeast(), target.logicCells, pnrLog));
    if (rc != 0)
      userError(nullptr, {}, "E-tool", fmt::format("{} failed (see {})", target.nextpnr, pnrLog));
    nlohmann::json pnr = nlohmann::json::parse(readFile(rep));
    double achieved = 1e9;
    for (auto& [clock, v] : pnr["fmax"].items())
      achieved = std::min(achieved, v["achieved"].get<double>());
    n.fmax.push_back(achieved);
    limit = std::min(limit, std::max(kShortestLimit, kRouteMargin * took));
    n.utilisation = pnr["utilization"];
    paths.push_back({achieved, criticalPath(pnr)});
    placements.push_back({achieved, asc, seed});
    n.icetime.push_back(
        icetimeMhz(target.nextpnrDevice, asc, work, fmt::format("{}-{}", tag, seed)));
    tick(fmt::format("{}: nextpnr seed {}", tag, seed));
  }
  std::sort(n.fmax.begin(), n.fmax.end());
  std::sort(n.icetime.begin(), n.icetime.end());
  std::sort(paths.begin(), paths.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  if (!paths.empty()) n.criticalPath = paths[paths.size() / 2].second;
  std::stable_sort(placements.begin(), placements.end(),
                   [](const auto& a, const auto& b) { return std::get<0>(a) < std::get<0>(b); });
  if (!placements.empty())
    std::tie(std::ignore, n.medianAsc, n.medianSeed) = placements[placements.size() / 2];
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
    if (!n.unrouted.empty()) j["unrouted_seeds"] = n.unrouted;
    j["utilization"] = n.utilisation;
    // Cross-check; icetime is pessimistic through SB_MAC16 paths (reference/fpga.md).
    j["icetime_mhz"] = n.icetime[n.icetime.size() / 2];
    j["icetime_mhz_per_seed"] = n.icetime;
  }
  if (n.preAdders >= 0) j["pre_adders"] = n.preAdders;
  if (!n.criticalPath.empty()) j["critical_path"] = n.criticalPath;
  return j;
}

} // namespace

SynthResult synthesize(const std::string& dirName, const SynthOptions& o) {
  fs::path dir = fs::absolute(dirName);
  sim::DesignFiles design = sim::readDesignDir(dirName);
  std::string reportText = design.reportText;
  nlohmann::json report = design.report;
  std::string top = design.top;
  const Board* board = o.board.empty() ? nullptr : &boardByName(o.board);
  std::string targetName = board ? board->target : o.target;
  std::string compiledFor = report.value("target", "generic");
  if (board && compiledFor != board->target)
    userError(nullptr, {}, "E-usage",
              fmt::format("'{}' was compiled for {}, and the {} carries an {}: compile it with "
                          "--target {} (its DSP ports and block RAMs are the board's)",
                          dirName, compiledFor, board->title, board->target, board->target));
  if (board && !o.target.empty() && o.target != board->target)
    userError(nullptr, {}, "E-usage",
              fmt::format("--target {} with --board {}: the board carries an {}", o.target,
                          board->name, board->target));
  const TargetCaps& caps =
      targetCaps(targetName.empty() ? report.value("target", "generic") : targetName);
  const std::string& target = caps.name;
  bool serial = !caps.serialPins.empty(); // placed on a package: behind the serial wrapper
  fs::path work = dir / ".synth" / (board ? board->name : target);
  fs::create_directories(work);
  std::string core = (dir / (top + ".v")).string();
  // The baseline writes every term as a product of inputs: a law with sin/cos/tanh has none.
  bool baseline = design.law.implementedFunctions.empty();
  if (baseline) std::ofstream(work / "naive.v") << naiveBaseline(top, reportText, design.law);
  std::string designSources = core, designTop = top, naiveSources = (work / "naive.v").string(),
              naiveTop = top + "_naive";
  Placement placement{work / "pins.pcf", static_cast<int>(caps.clockMhz)};
  std::vector<std::string> written; // files for the user, in DIR
  // Built in the work directory and copied into DIR only once the board's design is placed:
  // a design synth refuses leaves no board files behind.
  std::vector<std::pair<std::string, std::string>> deliverables;
  if (board) {
    // The deliverable: the SPI controller and the board's top and pins, beside the core.
    placement = {work / (board->name + ".pcf"), o.clockMhz};
    auto put = [&](const std::string& name, const std::string& text) {
      writeFileAtomic((work / name).string(), text);
      deliverables.push_back({name, text});
      written.push_back(name);
    };
    put("shiftlaw_spi.v", sim::spiPeripheral());
    put(top + "_spi.v", sim::spiWrapper(top, top, design));
    put(top + "_" + board->name + ".v", boardTop(*board, top, top, o.clockMhz));
    put(board->name + ".pcf", boardPins(*board));
    std::string spi = (work / "shiftlaw_spi.v").string();
    designSources += fmt::format(" {} {} {}", spi, (work / (top + "_spi.v")).string(),
                                 (work / (top + "_" + board->name + ".v")).string());
    designTop = top + "_" + board->name;
    if (baseline) {
      std::ofstream(work / "naive_spi.v") << sim::spiWrapper(top, top + "_naive", design);
      std::ofstream(work / "naive_board.v") << boardTop(*board, top, top + "_naive", o.clockMhz);
      naiveSources += fmt::format(" {} {} {}", spi, (work / "naive_spi.v").string(),
                                  (work / "naive_board.v").string());
      naiveTop = top + "_naive_" + board->name;
    }
  } else if (serial) {
    // Both designs inside the same serial wrapper, so they place on the SG48 package.
    std::ofstream(work / "wrapper.v") << serialWrapper(top, top, reportText);
    if (baseline)
      std::ofstream(work / "naive_wrapper.v") << serialWrapper(top, top + "_naive", reportText);
    std::ofstream(work / "pins.pcf") << serialPins(caps);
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
  Netlist ours =
      build(work, "design", designSources, designTop, caps, placement, o.seeds, o.log, tick);
  if (!ours.problems.empty()) {
    // What to change, resource by resource.
    std::vector<std::string> remedies;
    for (const FitProblem& p : ours.problems) {
      if (p.resource == "DSPs")
        remedies.push_back(
            fmt::format("compiling it with --target {} and --dsp N (N shared DSPs)", caps.name));
      if (p.resource == "logic cells")
        remedies.push_back("a looser --max-error or fewer or narrower inputs (a smaller datapath)");
      if (p.resource == "block RAMs")
        remedies.push_back("a looser --max-error (smaller tables) or --functions cordic");
    }
    userError(nullptr, {}, "E-design",
              fmt::format("'{}' does not fit the {}{}: it needs {}. Try {}", dirName,
                          board ? board->title + "'s " : "", caps.name,
                          describeFitProblems(ours.problems), fmt::join(remedies, "; or ")));
  }
  std::string bitstream, bitstreamName;
  if (board && !ours.medianAsc.empty()) {
    // What the board designer flashes: the median placement, packed.
    bitstreamName = top + "_" + board->name + ".bin";
    bitstream = packBitstream(ours.medianAsc, work, top + "_" + board->name);
    deliverables.push_back({bitstreamName, bitstream});
    written.push_back(bitstreamName);
  }
  for (const auto& [name, text] : deliverables)
    writeFileAtomic((dir / name).string(), text);
  Netlist naive;
  if (baseline)
    naive = build(work, "naive", naiveSources, naiveTop, caps, placement, o.seeds, o.log, tick);
  if (o.onProgress) o.onProgress(total, total, "done"); // a baseline too large to place
  SynthResult r;
  // A board's synthesis is its own record: the plain one (the core in the serial wrapper, what
  // run and the report read) stays as it was (issue 32: --board overwrote it).
  std::string recordName = board ? "synth_" + board->name + ".json" : "synth.json";
  r.record = recordName;
  r.target = caps.name;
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
  if (board) {
    sim::SpiFrame frame = sim::spiFrameOf(design);
    r.board = board->name;
    r.clockMhz = o.clockMhz;
    r.maxSclkMhz = static_cast<double>(o.clockMhz) / sim::kMinClocksPerSclk;
    r.timingMet = r.fmaxMhz >= o.clockMhz;
    out["board"] = board->name;
    out["board_top"] = designTop;
    out["clock"] = {{"source", "SB_HFOSC"}, {"mhz", o.clockMhz}, {"met", r.timingMet}};
    nlohmann::ordered_json fields = nlohmann::ordered_json::array();
    for (const auto* list : {&frame.inputs, &frame.outputs})
      for (const auto& f : *list)
        fields.push_back({{"name", f.name},
                          {"direction", list == &frame.inputs ? "mosi" : "miso"},
                          {"offset", f.offset},
                          {"bytes", f.bytes},
                          {"width", f.width}});
    out["spi"] = {{"mode", 0},
                  {"max_sclk_mhz", r.maxSclkMhz},
                  {"clocks_per_sclk_min", sim::kMinClocksPerSclk},
                  {"frame_bytes", frame.totalBytes()},
                  {"gap_bytes", frame.gapBytes},
                  {"status_byte", frame.statusByte},
                  {"fields", fields}};
    out["files"] = written;
    if (!bitstream.empty()) {
      r.bitstream = bitstreamName;
      r.bitstreamSha256 = sha256(dir / bitstreamName, work);
      out["bitstream"] = {{"file", bitstreamName},
                          {"bytes", bitstream.size()},
                          {"sha256", r.bitstreamSha256},
                          {"seed", ours.medianSeed},
                          {"flash", fmt::format("iceprog {}", bitstreamName)}};
    }
  }
  nlohmann::ordered_json mine = describe(ours);
  for (auto& [k, v] : mine.items())
    out[k] = v;
  out["placed"] = !ours.fmax.empty();
  if (fitKnown(caps)) out["fits"] = true; // a design that does not fit stopped above
  out["predicted_dsps"] = report["ops"]["dsp_mults"];
  if (caps.preAdder) out["predicted_pre_adders"] = report["ops"].value("pre_adders", 0);
  if (board)
    out["wrapper"] = "SPI peripheral (mode 0, oversampled), SB_HFOSC, power-on reset";
  else if (serial)
    out["wrapper"] = "serial (shift registers, 7 pins on UP5K SG48)";
  if (!baseline) {
    out["baseline"] = {{"skipped", "the law applies sin, cos or tanh; the naive baseline writes "
                                   "polynomials only"}};
    r.json = out.dump(2) + "\n";
    writeFileAtomic((dir / recordName).string(), r.json);
    return r;
  }
  nlohmann::ordered_json base = describe(naive);
  base["style"] = "a * for every product and every constant, one flat sum";
  base["placed"] = !naive.fmax.empty();
  if (fitKnown(caps)) base["fits"] = naive.problems.empty() && naive.placerOverflow.empty();
  if (!naive.problems.empty()) base["does_not_fit"] = describeFitProblems(naive.problems);
  if (!naive.placerOverflow.empty())
    base["does_not_fit"] = fmt::format("nextpnr has no {} left", naive.placerOverflow);
  out["baseline"] = base;
  auto ratio = [](int a, int b) { return b > 0 ? static_cast<double>(a) / b : 0.0; };
  out["baseline_over_design"] = {{"dsps", ratio(naive.dsps, ours.dsps)},
                                 {"luts", ratio(naive.luts, ours.luts)},
                                 {"ffs", ratio(naive.ffs, ours.ffs)}};
  r.json = out.dump(2) + "\n";
  writeFileAtomic((dir / recordName).string(), r.json);
  r.baselineDsps = naive.dsps;
  r.baselineLuts = naive.luts;
  return r;
}

} // namespace shiftlaw::synth
