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
  if (!o.until.empty()) {
    // A stage forced past --until would silently not run.
    const auto& names = stageNames();
    auto stop = std::find(names.begin(), names.end(), o.until);
    for (const auto& f : o.force)
      if (f != "all" && std::find(names.begin(), stop + 1, f) == stop + 1)
        userError(nullptr, {}, "E-usage",
                  fmt::format("--force {} with --until {}: {} comes after {}, so it would not "
                              "run",
                              f, o.until, f, o.until));
  }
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
    const StageSpec& s = table[static_cast<size_t>(i)];
    StageKey key;
    key.stage = s.name;
    key.options = s.options(o.recipe);
    for (const std::string& up : s.upstream)
      key.inputs[up] = done.at(up).digest();
    if (!forced(o, s.name)) {
      if (std::optional<Manifest> m = cache.reusable(key)) {
        show.cached(i + 1, s.name, m->seconds, s.summary(m->facts));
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
      show.done(m.seconds, s.summary(m.facts));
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
