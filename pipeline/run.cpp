// The driver of `shiftlaw run` (pipeline/run.h).
#include "pipeline/run.h"

#include "pipeline/stage_cache.h"
#include "pipeline/stage_display.h"
#include "pipeline/stages.h"
#include "support/atomic_file.h"
#include "support/diagnostics.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace shiftlaw::pipeline {

namespace fs = std::filesystem;

namespace {

using StageFn = Facts (*)(const StageContext&);

struct StageInfo {
  const char* name;
  StageFn run;
  const char* what; ///< the display's words while it runs
};

const std::vector<StageInfo>& stageTable() {
  static const std::vector<StageInfo> table{
      {"train", runTrain, "training the teacher"},
      {"rollout", runRollout, "recording the teacher's episodes"},
      {"distill", runDistill, "searching students (fit, quantise, closed-loop rank)"},
      {"compile", runCompile, "compiling the student"},
      {"verify", runVerify, "verifying RTL == C model == interpreter, and the error bound"},
      {"synth", runSynth, "yosys and nextpnr, the design and the naive baseline"},
      {"cosim", runCosim, "co-simulating the Verilog in closed loop"},
      {"eval", runEval, "evaluating the teacher and the float student"},
      {"scenarios", runScenarios, "every controller on every scenario (RTL checked in the loop)"},
      {"sweep", runSweep, "sweeping the SBQ range and the port precision"},
      {"thesis", runThesis, "the thesis's Tables 3, 5 and 6, its method and the corrected one"},
      {"report", runReport, "writing the report"}};
  return table;
}

bool forced(const RunOptions& o, const std::string& stage) {
  return std::find(o.force.begin(), o.force.end(), "all") != o.force.end() ||
         std::find(o.force.begin(), o.force.end(), stage) != o.force.end();
}

/// DIR exists or can be made, and can be written: checked before any work.
void prepareRunDir(const std::string& dir) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    userError(nullptr, {}, "E-io", fmt::format("--out '{}' is a file, not a directory", dir));
  fs::create_directories(dir, ec);
  if (ec)
    userError(nullptr, {}, "E-io",
              fmt::format("--out '{}': cannot create it: {}", dir, ec.message()));
  fs::path probe = fs::path(dir) / fmt::format(".write-test-{}", ::getpid());
  {
    std::ofstream test(probe);
    if (!test) userError(nullptr, {}, "E-io", fmt::format("--out '{}' is not writable", dir));
  }
  fs::remove(probe, ec);
}

/// One run at a time in a directory: an advisory lock on DIR/.lock while the run lasts (the
/// kernel releases it however the process ends, so a killed run never blocks the next).
class RunDirLock {
public:
  explicit RunDirLock(const std::string& dir) {
    std::string path = (fs::path(dir) / ".lock").string();
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) userError(nullptr, {}, "E-io", fmt::format("cannot open '{}'", path));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      userError(nullptr, {}, "E-io",
                fmt::format("another shiftlaw run is working in '{}'; wait for it to end, or "
                            "give another --out",
                            dir));
    }
  }
  ~RunDirLock() { ::close(fd_); }
  RunDirLock(const RunDirLock&) = delete;
  RunDirLock& operator=(const RunDirLock&) = delete;

private:
  int fd_ = -1;
};

/// The report's files, copied from DIR/report/ to DIR when they differ (a cached run leaves
/// them alone, a hand-removed one comes back).
void publish(const StageCache& cache) {
  for (const char* file : {"summary.json", "report.md", "report.html"}) {
    fs::path from = fs::path(cache.stageDir("report")) / file, to = fs::path(cache.runDir()) / file;
    std::string text = readFile(from);
    std::error_code ec;
    if (fs::exists(to, ec) && readFile(to) == text) continue;
    writeFileAtomic(to.string(), text);
  }
}

} // namespace

namespace {

/// A return for a progress line: one decimal when it is large (the pendulum's -142.7), three
/// significant digits when it is small (the DelFly's -0.0426, which one decimal shows as -0.0).
std::string returnText(double v) {
  return std::abs(v) >= 10 ? fmt::format("{:.1f}", v) : fmt::format("{:.3g}", v);
}

} // namespace

std::string factsLine(const std::string& stage, const Facts& f) {
  auto d = [&](const char* key) { return f.value(key, 0.0); };
  auto ret = [&](const char* key) { return returnText(d(key)); };
  auto i = [&](const char* key) { return f.value(key, 0); };
  if (stage == "train")
    return fmt::format("teacher {} (selection mean {})", f.value("teacher", ""),
                       ret("select_mean"));
  if (stage == "rollout")
    return fmt::format("{} episodes, mean return {}", i("episodes"), ret("mean_return"));
  if (stage == "distill")
    return fmt::format("{} candidates; the best has {} terms, return {}", i("candidates"),
                       i("terms"), ret("rank_return"));
  if (stage == "compile")
    return fmt::format("{} DSP multiplies, latency {} cycles, error_bound {:.3g}", i("dsp_mults"),
                       i("latency_cycles"), d("error_bound"));
  if (stage == "verify")
    return fmt::format("PASSED {} vectors, worst error {:.3g} <= bound {:.3g}", i("vectors"),
                       d("max_observed_error"), d("error_bound"));
  if (stage == "synth")
    return fmt::format("{} DSPs, {} LUTs, {} FFs, {} (baseline {} DSPs)", i("dsps"), i("luts"),
                       i("ffs"),
                       d("fmax_mhz") > 0 ? fmt::format("Fmax {:.1f} MHz", d("fmax_mhz"))
                                         : std::string("not placed"),
                       i("baseline_dsps"));
  if (stage == "cosim")
    return fmt::format("RTL == fixed point on {} episodes, mean {}", i("episodes"),
                       ret("rtl_mean"));
  if (stage == "eval")
    return fmt::format("teacher {}, float student {}", ret("teacher_mean"),
                       ret("student_float_mean"));
  if (stage == "scenarios") {
    if (i("scenarios") == 0) return "none for this plant";
    std::string text;
    for (const auto& [name, row] : f.items()) {
      if (name == "scenarios") continue;
      text += fmt::format("{}{}: RTL {:.1f} % vs baseline {:.1f} %", text.empty() ? "" : "; ", name,
                          100 * row.value("rtl_success", 0.0),
                          100 * row.value("baseline_success", 0.0));
    }
    return text;
  }
  if (stage == "sweep")
    return fmt::format("{} points; unquantised {}", i("points"),
                       f.value("float_return", Facts()).is_number() ? ret("float_return")
                                                                    : std::string("n/a"));
  if (stage == "thesis") {
    if (!f.value("tables", false)) return "not in this preset (--preset thesis)";
    auto best = [&](const char* k) {
      const Facts& b = f.at(k);
      if (!b.at("mean").is_number()) return std::string("none");
      std::string text =
          fmt::format("{} {:.1f}", b.at("variant").get<std::string>(), b.at("mean").get<double>());
      if (b.contains("ptq_mean"))
        text += fmt::format(" ({:.1f} quantised)", b.at("ptq_mean").get<double>());
      return text;
    };
    return fmt::format("teacher {} (10 episodes) vs {}; best student {} vs {}",
                       f.value("thesis_teacher", ""), f.value("corrected_teacher", ""),
                       best("thesis_best"), best("corrected_best"));
  }
  if (stage == "report") return fmt::format("{} figures", i("figures"));
  return "";
}

void checkStageName(const std::string& name, const std::string& flag, bool allowAll) {
  const auto& names = stageNames();
  if ((allowAll && name == "all") || std::find(names.begin(), names.end(), name) != names.end())
    return;
  userError(nullptr, {}, "E-usage",
            fmt::format("{} '{}': not a stage (the stages: {}{})", flag, name,
                        fmt::join(names, ", "), allowAll ? ", or all" : ""));
}

RunResult runPipeline(const RunOptions& o) {
  for (const auto& f : o.force)
    checkStageName(f, "--force", true);
  if (!o.until.empty()) checkStageName(o.until, "--until", false);
  auto start = std::chrono::steady_clock::now();
  prepareRunDir(o.out);
  RunDirLock lock(o.out);
  StageCache cache(o.out);
  cache.clearLeftovers();
  std::ostringstream sink;
  std::ostream& display = o.display ? *o.display : sink;
  const auto& table = stageTable();
  int last = static_cast<int>(table.size());
  if (!o.until.empty())
    for (int i = 0; i < last; ++i)
      if (o.until == table[static_cast<size_t>(i)].name) last = i + 1;
  StageDisplay show(display, o.terminal, last);
  std::map<std::string, Manifest> done;
  RunResult result;
  for (int i = 0; i < last; ++i) {
    const StageInfo& s = table[static_cast<size_t>(i)];
    StageKey key;
    key.stage = s.name;
    key.options = stageOptions(o.recipe, s.name);
    for (const std::string& up : upstreamOf(s.name))
      key.inputs[up] = done.at(up).digest();
    if (!forced(o, s.name)) {
      if (std::optional<Manifest> m = cache.reusable(key)) {
        show.cached(i + 1, s.name, m->seconds, factsLine(s.name, m->facts));
        result.cached.push_back(s.name);
        done[s.name] = *m;
        continue;
      }
    }
    show.begin(i + 1, s.name, s.what);
    std::ostringstream log;
    try {
      Manifest m = cache.run(key, [&](const std::string& work) {
        StageContext c{o.recipe, o.out, work, show.callback(), log, o.threads};
        Facts facts = s.run(c);
        writeFileAtomic((fs::path(work) / "log.txt").string(), log.str());
        return facts;
      });
      show.done(m.seconds, factsLine(s.name, m.facts));
      result.ran.push_back(s.name);
      done[s.name] = m;
    } catch (const CheckFailed& e) {
      show.failed();
      result.status = 1;
      result.verdict = e.what();
      result.seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      return result;
    } catch (...) {
      show.failed();
      throw;
    }
  }
  cache.clearLeftovers(); // the empty DIR/.work/ the stages were written in
  if (done.count("report")) {
    publish(cache);
    result.verdict = done.at("report").facts.value("verdict", "");
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

} // namespace shiftlaw::pipeline
