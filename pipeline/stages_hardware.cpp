// The hardware's stages: compile the student for the target, verify it bit for bit, synthesise
// and place it (with the naive baseline), and co-simulate the Verilog in closed loop. Each stage
// after compile works on its own copy of the design, so tools' caches and outputs (synth.json,
// .cosim/) never change a finished stage's files.
#include "compiler/driver/compile.h"
#include "compiler/targets/targets.h"
#include "pipeline/stage_results.h"
#include "pipeline/stages.h"
#include "sim/plant_setup.h"
#include "sim/rtl/cosim.h"
#include "sim/rtl/design_dir.h"
#include "sim/verify/verify.h"
#include "support/atomic_file.h"
#include "support/diagnostics.h"
#include "synth/synthesize.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <filesystem>

namespace shiftlaw::pipeline {

namespace fs = std::filesystem;

void copyDesign(const std::string& from, const std::string& to) {
  fs::create_directories(to);
  for (const auto& e : fs::directory_iterator(from))
    if (e.is_regular_file() && e.path().filename() != "manifest.json")
      fs::copy_file(e.path(), fs::path(to) / e.path().filename(),
                    fs::copy_options::overwrite_existing);
}

namespace {

std::string designCopy(const StageContext& c) {
  std::string dir = (fs::path(c.work) / "design").string();
  copyDesign(c.input("compile"), dir);
  return dir;
}

} // namespace

Facts runCompile(const StageContext& c) {
  CompileOptions o;
  o.target = c.recipe.target;
  o.top = "student";
  CompiledDesign d = compileLaw(c.input("distill", "student.law"), o);
  for (const auto& w : d.warnings)
    c.log << w << "\n";
  writeDesign(d, c.work);
  Facts f;
  f["top"] = d.top;
  f["target"] = c.recipe.target;
  f["dsp_mults"] = d.dspMultiplies;
  f["latency_cycles"] = d.latency;
  f["error_bound"] = d.errorBound;
  return f;
}

Facts runVerify(const StageContext& c) {
  sim::VerifyOptions o;
  o.log = &c.log;
  o.netlist = true; // what the board runs, not only the RTL
  sim::VerifyResult r = sim::verifyDesign(designCopy(c), o);
  Facts j = VerifyRecord::of(r).json();
  writeFileAtomic((fs::path(c.work) / "verify.json").string(), j.dump(2) + "\n");
  if (!r.passed) throw CheckFailed("verify: FAILED\n" + r.failure);
  j.erase("failure");
  return j;
}

Facts runSynth(const StageContext& c) {
  synth::SynthOptions o;
  o.seeds = c.recipe.synthSeeds;
  o.log = &c.log;
  o.onProgress = c.progress;
  std::string dir = designCopy(c);
  synth::SynthResult r = synth::synthesize(dir, o);
  writeFileAtomic((fs::path(c.work) / "synth.json").string(), r.json);
  Facts f;
  f["dsps"] = r.dsps;
  f["luts"] = r.luts;
  f["ffs"] = r.ffs;
  f["fmax_mhz"] = r.fmaxMhz;
  f["baseline_dsps"] = r.baselineDsps;
  f["baseline_luts"] = r.baselineLuts;
  return f;
}

Facts runCosim(const StageContext& c) {
  const Recipe& r = c.recipe;
  std::string dir = designCopy(c);
  sim::DesignFiles design = sim::readDesignDir(dir);
  auto lib = sim::RtlLibrary::load(dir);
  sim::CosimOptions o;
  o.seeds = r.reportSeeds.seeds();
  o.threads = c.threads;
  o.trajectories = true;
  o.onProgress = c.progress;
  sim::CosimRun run = sim::withPlant(r.env, r.plant, [&](auto prototype) {
    return sim::cosimulate(prototype, lib, design.tape, design.law, o);
  });
  if (!run.failure.empty()) throw CheckFailed("cosim: FAILED\n" + run.failure);
  // The clock the report quotes latency at: the placed design's Fmax is not known here, so
  // the target's own (TargetCaps::clockMhz), as `shiftlaw cosim` assumes.
  double clockMhz = targetCaps(r.target).clockMhz;
  int latency = lib->api().latency();
  const char* env = sim::envName(r.env);
  writeFileAtomic((fs::path(c.work) / "cosim.json").string(),
                  sim::cosimJson(r.env, run, latency, clockMhz));
  writeFileAtomic((fs::path(c.work) / "fixed.json").string(),
                  sim::summaryJson(env, "fixed", run.fixed));
  writeFileAtomic((fs::path(c.work) / "trajectory.csv").string(), run.csv);
  Facts f;
  f["rtl_mean"] = sim::summarize(run.rtl).mean;
  f["fixed_mean"] = sim::summarize(run.fixed).mean;
  f["float_mean"] = sim::summarize(run.flt).mean;
  f["episodes"] = run.rtl.size();
  f["latency_cycles"] = latency;
  return f;
}

namespace {

Json compileOptions(const Recipe& r) {
  Json j = plantOptions(r);
  j["target"] = r.target;
  return j;
}

std::string compileSummary(const Facts& f) {
  return fmt::format("{} DSP multiplies, latency {} cycles, error_bound {:.3g}",
                     f.value("dsp_mults", 0), f.value("latency_cycles", 0),
                     f.value("error_bound", 0.0));
}

Json verifyOptions(const Recipe& r) {
  return plantOptions(r);
}

std::string verifySummary(const Facts& f) {
  double worst = std::max(f.value("max_observed_error", 0.0), f.value("searched_error", 0.0));
  std::string netlist;
  if (f.contains("netlist") && f["netlist"].is_object()) {
    const Json& n = f["netlist"];
    netlist = n.value("simulated", false)
                  ? fmt::format("; the {} netlist on the same vectors too",
                                n.value("target", std::string()))
                  : fmt::format("; the {} netlist not simulated (no model of {})",
                                n.value("target", std::string()),
                                fmt::join(n.value("unmodelled", std::vector<std::string>{}), ", "));
  }
  return fmt::format("PASSED {} vectors and a {}-evaluation search, worst error {:.3g} <= bound "
                     "{:.3g}{}",
                     f.value("vectors", 0), f.value("search_evaluations", 0), worst,
                     f.value("error_bound", 0.0), netlist);
}

Json synthOptions(const Recipe& r) {
  Json j = plantOptions(r);
  j["seeds"] = r.synthSeeds;
  return j;
}

std::string synthSummary(const Facts& f) {
  double fmax = f.value("fmax_mhz", 0.0);
  return fmt::format("{} DSPs, {} LUTs, {} FFs, {} (baseline {} DSPs)", f.value("dsps", 0),
                     f.value("luts", 0), f.value("ffs", 0),
                     fmax > 0 ? fmt::format("Fmax {:.1f} MHz", fmax) : std::string("not placed"),
                     f.value("baseline_dsps", 0));
}

Json cosimOptions(const Recipe& r) {
  Json j = plantOptions(r);
  j["report_seeds"] = r.reportSeeds.text();
  return j;
}

std::string cosimSummary(const Facts& f) {
  return fmt::format("RTL == fixed point on {} episodes, mean {}", f.value("episodes", 0),
                     returnText(f.value("rtl_mean", 0.0)));
}

} // namespace

const StageSpec& compileStage() {
  static const StageSpec s{"compile",      {"distill"}, "compiling the student",
                           compileOptions, runCompile,  compileSummary};
  return s;
}

const StageSpec& verifyStage() {
  static const StageSpec s{
      "verify",
      {"compile"},
      "verifying RTL == netlist == C model == interpreter, and the error bound",
      verifyOptions,
      runVerify,
      verifySummary};
  return s;
}

const StageSpec& synthStage() {
  static const StageSpec s{
      "synth",      {"compile"}, "yosys and nextpnr, the design and the naive baseline",
      synthOptions, runSynth,    synthSummary};
  return s;
}

const StageSpec& cosimStage() {
  static const StageSpec s{"cosim",      {"compile"}, "co-simulating the Verilog in closed loop",
                           cosimOptions, runCosim,    cosimSummary};
  return s;
}

} // namespace shiftlaw::pipeline
