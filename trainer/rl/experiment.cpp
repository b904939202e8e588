// shiftlaw train: grid x seeds in parallel, selection, results (trainer/rl/experiment.h).
#include "trainer/rl/experiment.h"

#include "sim/plot.h"
#include "support/atomic_file.h"
#include "support/diagnostics.h"
#include "support/progress.h"
#include "trainer/rl/evaluate.h"
#include "trainer/rl/presets.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <ostream>
#include <set>
#include <sstream>
#include <thread>

namespace shiftlaw::rl {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

struct Job {
  std::string name;
  RunConfig run;
};

ordered_json configJson(const RunConfig& r) {
  ordered_json j;
  j["algo"] = r.algo;
  j["label"] = r.label;
  j["steps"] = r.steps;
  j["seed"] = r.seed;
  j["normalize_observations"] = r.normalize.observations;
  j["normalize_rewards"] = r.normalize.rewards;
  if (r.algo == "ppo") {
    const PpoConfig& c = r.ppo;
    j["hyperparameters"] = {{"n_envs", c.nEnvs},
                            {"n_steps", c.nSteps},
                            {"batch_size", c.batchSize},
                            {"n_epochs", c.nEpochs},
                            {"learning_rate", c.learningRate},
                            {"gamma", c.gamma},
                            {"gae_lambda", c.gaeLambda},
                            {"clip_range", c.clipRange},
                            {"ent_coef", c.entCoef},
                            {"vf_coef", c.vfCoef},
                            {"max_grad_norm", c.maxGradNorm},
                            {"log_std_init", c.logStdInit},
                            {"net", c.net},
                            {"activation", activationName(c.activation)}};
  } else if (r.algo == "sac") {
    const SacConfig& c = r.sac;
    j["hyperparameters"] = {{"buffer_size", c.bufferSize},
                            {"learning_starts", c.learningStarts},
                            {"batch_size", c.batchSize},
                            {"train_freq", c.trainFreq},
                            {"gradient_steps", c.gradientSteps},
                            {"learning_rate", c.learningRate},
                            {"tau", c.tau},
                            {"gamma", c.gamma},
                            {"ent_coef", "auto"},
                            {"ent_coef_init", c.initEntCoef},
                            {"net", c.net},
                            {"activation", "relu"}};
  } else {
    const Td3Config& c = r.td3;
    j["hyperparameters"] = {{"buffer_size", c.bufferSize},
                            {"learning_starts", c.learningStarts},
                            {"batch_size", c.batchSize},
                            {"train_freq", c.trainFreq},
                            {"gradient_steps", c.gradientSteps},
                            {"policy_delay", c.policyDelay},
                            {"learning_rate", c.learningRate},
                            {"tau", c.tau},
                            {"gamma", c.gamma},
                            {"action_noise", c.actionNoise},
                            {"target_policy_noise", c.targetPolicyNoise},
                            {"target_noise_clip", c.targetNoiseClip},
                            {"net", c.net},
                            {"activation", "relu"}};
  }
  return j;
}

std::vector<Job> buildJobs(const ExperimentOptions& o) {
  std::vector<Job> jobs;
  for (const std::string& algo : o.algos) {
    std::vector<RunConfig> grid = presetGrid(o.preset, o.env, algo);
    for (size_t g = 0; g < grid.size(); ++g)
      for (uint64_t seed : o.seeds) {
        RunConfig r = grid[g];
        r.seed = seed;
        if (o.steps) r.steps = *o.steps;
        if (o.net) r.ppo.net = r.sac.net = r.td3.net = *o.net;
        if (o.normalizeObservations) r.normalize.observations = *o.normalizeObservations;
        std::string name = grid.size() == 1 ? fmt::format("{}-s{}", algo, seed)
                                            : fmt::format("{}-g{}-s{}", algo, g, seed);
        jobs.push_back({name, r});
      }
  }
  return jobs;
}

std::string seedsText(const std::vector<uint64_t>& s) {
  if (s.empty()) return "";
  return s.size() == 1 ? fmt::format("{}", s[0]) : fmt::format("{}..{}", s.front(), s.back());
}

/// Shared progress of the parallel runs: one status line on a terminal, milestones otherwise.
/// Rates and the ETA count learning steps only, measured over a recent window: the random
/// warm-up of an off-policy run is a hundred times faster and says nothing about the rest.
class ProgressBoard {
public:
  ProgressBoard(const std::vector<Job>& jobs, std::ostream* log, ProgressCallback onProgress)
      : log_(log), onProgress_(std::move(onProgress)), tty_(isatty(2) != 0), current_(jobs.size()),
        totals_(jobs.size()), names_(jobs.size()), rates_(jobs.size()) {
    for (size_t i = 0; i < jobs.size(); ++i) {
      totals_[i] = plannedSteps(jobs[i].run);
      names_[i] = jobs[i].name;
      current_[i].total = totals_[i];
    }
  }

  void update(size_t job, const Progress& p) {
    if (!log_ && !onProgress_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    current_[job] = p;
    if (onProgress_)
      onProgress_(stepsDone(), stepsTotal(), fmt::format("R {:.0f}", p.recentReturn));
    if (!log_) return;
    if (p.step > p.warmup) rates_[job].add(p.seconds, static_cast<double>(p.step));
    overall_.add(elapsed(), learningDone());
    auto now = std::chrono::steady_clock::now();
    if (tty_) {
      if (now - lastPrint_ < std::chrono::milliseconds(500) && p.step != p.total) return;
      lastPrint_ = now;
      *log_ << "\r" << statusLine() << "\x1b[K" << std::flush;
      return;
    }
    int decile = static_cast<int>(10 * p.step / std::max<long>(1, p.total));
    if (p.step == p.total || decile <= lastDecile_[job]) return;
    lastDecile_[job] = decile;
    *log_ << fmt::format("train: {} step {}/{} ({}), recent return {:.1f}; {}\n", names_[job],
                         p.step, p.total, rateText(job), p.recentReturn, eta());
  }

  void finished(size_t job, const RunRecord& r) {
    std::lock_guard<std::mutex> lock(mutex_);
    current_[job].step = totals_[job];
    ++done_;
    if (onProgress_) onProgress_(stepsDone(), stepsTotal(), fmt::format("{} done", r.name));
    if (!log_) return;
    *log_ << (tty_ ? "\r\x1b[K" : "")
          << fmt::format("train: {} done in {:.1f} s ({:.0f} steps/s): selection mean {:.1f} +- "
                         "{:.1f}{} [{}/{} runs]\n",
                         r.name, r.seconds, r.steps / std::max(r.seconds, 1e-9), r.selectMean,
                         r.selectStd, r.diverged ? " DIVERGED: " + r.divergence : "", done_,
                         totals_.size());
  }

private:
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  /// Environment steps over all runs, warm-up included: what a caller's progress bar shows.
  double stepsDone() const {
    double done = 0;
    for (size_t i = 0; i < current_.size(); ++i)
      done += static_cast<double>(std::min(current_[i].step, totals_[i]));
    return done;
  }
  double stepsTotal() const {
    double total = 0;
    for (long t : totals_)
      total += static_cast<double>(t);
    return total;
  }

  /// Learning steps done over all runs (warm-up steps excluded).
  double learningDone() const {
    double done = 0;
    for (const Progress& p : current_)
      done += static_cast<double>(std::max(0L, std::min(p.step, p.total) - p.warmup));
    return done;
  }

  double learningTotal() const {
    double total = 0;
    for (size_t i = 0; i < current_.size(); ++i)
      total += static_cast<double>(std::max(0L, totals_[i] - current_[i].warmup));
    return total;
  }

  std::string rateText(size_t job) const {
    const Progress& p = current_[job];
    if (p.step <= p.warmup) return "warm-up: random actions";
    std::optional<double> r = rates_[job].rate();
    return r ? fmt::format("{:.0f} steps/s", *r) : "measuring speed";
  }

  std::string eta() const {
    std::optional<double> s = overall_.eta(learningTotal());
    return s ? "ETA " + formatDuration(*s) : "ETA -";
  }

  std::string statusLine() const {
    std::string line = fmt::format("train [{}/{} runs]", done_, totals_.size());
    for (size_t i = 0; i < totals_.size(); ++i) {
      const Progress& p = current_[i];
      if (p.step == 0 || p.step >= totals_[i]) continue;
      std::optional<double> r = rates_[i].rate();
      line += fmt::format(" | {} {}k/{}k {} R {:.0f}", names_[i], p.step / 1000, totals_[i] / 1000,
                          p.step <= p.warmup ? "warm-up"
                          : r                ? fmt::format("{:.0f}/s", *r)
                                             : "-",
                          p.recentReturn);
    }
    return line + " | " + eta();
  }

  std::ostream* log_;
  ProgressCallback onProgress_;
  bool tty_;
  std::mutex mutex_;
  std::vector<Progress> current_;
  std::vector<long> totals_;
  std::vector<std::string> names_;
  std::vector<RateEstimator> rates_;
  RateEstimator overall_{20, 1.0};
  std::map<size_t, int> lastDecile_;
  size_t done_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), lastPrint_{};
};

double mean(const std::vector<sim::EpisodeRecord>& e) {
  double s = 0;
  for (const auto& r : e)
    s += r.ret;
  return e.empty() ? 0 : s / static_cast<double>(e.size());
}
double stdev(const std::vector<sim::EpisodeRecord>& e) {
  double m = mean(e), s = 0;
  for (const auto& r : e)
    s += (r.ret - m) * (r.ret - m);
  return e.empty() ? 0 : std::sqrt(s / static_cast<double>(e.size()));
}

ordered_json recordJson(const RunRecord& r) {
  return {{"name", r.name},
          {"algo", r.algo},
          {"label", r.label},
          {"seed", r.seed},
          {"steps", r.steps},
          {"seconds", r.seconds},
          {"steps_per_second", r.steps / std::max(r.seconds, 1e-9)},
          {"diverged", r.diverged},
          {"divergence", r.divergence},
          {"select_mean", r.selectMean},
          {"select_std", r.selectStd}};
}

RunRecord recordFrom(const nlohmann::json& j) {
  RunRecord r;
  r.name = j.at("name");
  r.algo = j.at("algo");
  r.label = j.at("label");
  r.seed = j.at("seed");
  r.steps = j.at("steps");
  r.seconds = j.at("seconds");
  r.diverged = j.at("diverged");
  r.divergence = j.at("divergence");
  r.selectMean = j.at("select_mean");
  r.selectStd = j.at("select_std");
  return r;
}

void writeCurve(const fs::path& path, const std::vector<CurvePoint>& curve) {
  std::ostringstream s;
  s << "step,episodes,mean_return,mean_shaped_return,seconds\n";
  for (const auto& p : curve)
    s << fmt::format("{},{},{},{},{:.3f}\n", p.step, p.episodes, p.meanReturn, p.meanShaped,
                     p.seconds);
  writeFileAtomic(path.string(), s.str());
}

RunRecord runJob(const Job& job, const ExperimentOptions& o, const fs::path& dir,
                 const ProgressFn& progress) {
  TrainResult t = train(o.env, o.envOptions, job.run, progress);
  RunRecord r{job.name,
              job.run.algo,
              job.run.label,
              job.run.seed,
              t.steps,
              t.seconds,
              t.diverged,
              t.divergence,
              0,
              0};
  fs::create_directories(dir);
  if (!t.diverged) {
    std::vector<sim::EpisodeRecord> e = evaluatePolicy(t.policy, o.selectSeeds, o.envOptions, 1);
    r.selectMean = mean(e);
    r.selectStd = stdev(e);
    t.policy.save(dir.string());
  }
  writeCurve(dir / "curve.csv", t.curve);
  ordered_json j = recordJson(r);
  j["select_seeds"] = seedsText(o.selectSeeds);
  j["env"] = sim::envName(o.env);
  j["config"] = configJson(job.run);
  j["threads"] = job.run.threadsPerRun; // what steps_per_second was measured with
  writeFileAtomic((dir / "run.json").string(), j.dump(2) + "\n"); // last: marks the run done
  return r;
}

void plotCurves(const fs::path& out, const std::vector<RunRecord>& runs, const std::string& env) {
  std::vector<sim::RunCurve> curves;
  for (const auto& r : runs)
    curves.push_back({r.name, (out / "runs" / r.name / "curve.csv").string()});
  if (curves.empty()) return;
  sim::renderFigure(sim::learningCurvesFigure(env, curves), (out / "curves.png").string());
}

void combineCurves(const fs::path& out, const std::vector<RunRecord>& runs) {
  std::ostringstream s;
  s << "run,step,episodes,mean_return,mean_shaped_return,seconds\n";
  for (const auto& r : runs) {
    std::ifstream in(out / "runs" / r.name / "curve.csv");
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line))
      s << r.name << "," << line << "\n";
  }
  writeFileAtomic((out / "curves.csv").string(), s.str());
}

/// Algorithm 1 on the finished runs: best per algorithm by the selection mean, then the teacher;
/// the winners are evaluated on the report seeds.
ExperimentResult select(const std::vector<RunRecord>& runs, const ExperimentOptions& o,
                        const fs::path& out, const std::string& shard) {
  ExperimentResult result;
  result.runs = runs;
  ordered_json j;
  j["format"] = "shiftlaw-train-results";
  j["version"] = 1;
  j["env"] = sim::envName(o.env);
  j["preset"] = o.preset;
  j["select_seeds"] = seedsText(o.selectSeeds);
  j["report_seeds"] = seedsText(o.reportSeeds);
  if (!shard.empty()) j["shard"] = shard;
  ordered_json list = ordered_json::array();
  for (const auto& r : runs)
    list.push_back(recordJson(r));
  j["runs"] = list;
  if (shard.empty()) {
    std::map<std::string, const RunRecord*> best;
    for (const auto& r : runs) {
      if (r.diverged) continue;
      auto& b = best[r.algo];
      if (!b || r.selectMean > b->selectMean) b = &r;
    }
    ordered_json perAlgo = ordered_json::object();
    const RunRecord* teacher = nullptr;
    for (auto& [algo, r] : best) {
      Policy p = Policy::load((out / "runs" / r->name).string());
      std::vector<sim::EpisodeRecord> e = evaluatePolicy(p, o.reportSeeds, o.envOptions, o.threads);
      perAlgo[algo] = {{"run", r->name},
                       {"select_mean", r->selectMean},
                       {"report_mean", mean(e)},
                       {"report_std", stdev(e)},
                       {"seconds", r->seconds}};
      if (!e.empty() && e.front().metrics.count("success")) { // a plant with a goal
        int success = 0;
        for (const auto& ep : e)
          success += ep.metrics.count("success") && ep.metrics.at("success") > 0;
        perAlgo[algo]["report_success_rate"] = static_cast<double>(success) / e.size();
      }
      if (!teacher || r->selectMean > teacher->selectMean) teacher = r;
    }
    j["best_per_algo"] = perAlgo;
    if (teacher) {
      result.teacher = teacher->name;
      j["teacher"] = teacher->name;
      fs::create_directories(out / "best");
      Policy::load((out / "runs" / teacher->name).string()).save((out / "best").string());
      ordered_json info = perAlgo[teacher->algo];
      info["algo"] = teacher->algo;
      writeFileAtomic((out / "best" / "info.json").string(), info.dump(2) + "\n");
    } else {
      j["teacher"] = nullptr;
    }
  }
  combineCurves(out, runs);
  if (o.plot) plotCurves(out, runs, sim::envName(o.env));
  result.resultsJson = j.dump(2) + "\n";
  writeFileAtomic((out / "results.json").string(), result.resultsJson);
  return result;
}

} // namespace

std::pair<int, int> parseShard(const std::string& text) {
  int i = -1, n = -1;
  char slash = 0;
  std::istringstream s(text);
  if (!(s >> i >> slash >> n) || slash != '/' || !s.eof() || n < 1 || i < 0 || i >= n)
    userError(nullptr, {}, "E-usage",
              fmt::format("--shard '{}': expected i/N with 0 <= i < N (e.g. 0/4)", text));
  return {i, n};
}

int threadsPerRun(const ExperimentOptions& o, size_t runsToTrain) {
  if (o.threadsPerRun > 0) return static_cast<int>(o.threadsPerRun);
  size_t atOnce = std::max<size_t>(1, std::min<size_t>(o.threads, runsToTrain));
  return static_cast<int>(std::clamp<size_t>(o.threads / atOnce, 1, 2));
}

ExperimentResult runExperiment(const ExperimentOptions& o) {
  std::vector<Job> all = buildJobs(o), jobs;
  for (size_t k = 0; k < all.size(); ++k)
    if (static_cast<int>(k % static_cast<size_t>(o.shardCount)) == o.shardIndex)
      jobs.push_back(all[k]);
  fs::path out = o.out;
  fs::create_directories(out / "runs");
  std::vector<RunRecord> records(jobs.size());
  std::vector<bool> have(jobs.size(), false);
  for (size_t k = 0; k < jobs.size(); ++k) {
    fs::path runJson = out / "runs" / jobs[k].name / "run.json";
    if (!fs::exists(runJson)) continue;
    records[k] = recordFrom(nlohmann::json::parse(readFile(runJson)));
    have[k] = true;
    if (o.log) *o.log << fmt::format("train: {} already done (resumed)\n", jobs[k].name);
  }
  const size_t toTrain = static_cast<size_t>(std::count(have.begin(), have.end(), false));
  const int perRun = threadsPerRun(o, toTrain);
  for (Job& job : jobs)
    job.run.threadsPerRun = perRun;
  const unsigned atOnce = static_cast<unsigned>(std::min<size_t>(o.threads, toTrain));
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  if (o.log && perRun > 1 && atOnce * static_cast<unsigned>(perRun) > cores)
    *o.log << fmt::format("train: warning: {} runs at once x {} threads each on {} cores: the "
                          "runs will slow each other down (try --threads {})\n",
                          atOnce, perRun, cores, std::max(1u, cores / 2));
  ProgressBoard board(jobs, o.log, o.onProgress);
  std::atomic<size_t> next{0};
  std::mutex errorMutex;
  std::optional<UserError> error;
  auto worker = [&] {
    while (true) {
      size_t k = next++;
      if (k >= jobs.size()) return;
      if (have[k]) continue;
      try {
        records[k] = runJob(jobs[k], o, out / "runs" / jobs[k].name,
                            [&, k](const Progress& p) { board.update(k, p); });
        board.finished(k, records[k]);
      } catch (const UserError& e) {
        std::lock_guard<std::mutex> lock(errorMutex);
        if (!error) error = e;
        next = jobs.size();
      }
    }
  };
  std::vector<std::thread> pool;
  unsigned n = std::max(1u, std::min<unsigned>(o.threads, static_cast<unsigned>(jobs.size())));
  for (unsigned t = 1; t < n; ++t)
    pool.emplace_back(worker);
  worker();
  for (auto& t : pool)
    t.join();
  if (error) throw *error;
  std::string shard = o.shardCount > 1 ? fmt::format("{}/{}", o.shardIndex, o.shardCount) : "";
  return select(records, o, out, shard);
}

ExperimentResult mergeExperiments(const std::vector<std::string>& dirs,
                                  const ExperimentOptions& o) {
  fs::path out = o.out;
  fs::create_directories(out / "runs");
  std::vector<RunRecord> records;
  std::set<std::string> seen;
  for (const std::string& d : dirs) {
    fs::path runs = fs::path(d) / "runs";
    if (!fs::exists(fs::path(d) / "results.json"))
      userError(nullptr, {}, "E-io", fmt::format("--merge: '{}' has no results.json", d));
    std::vector<fs::path> entries;
    for (const auto& e : fs::directory_iterator(runs))
      entries.push_back(e.path());
    std::sort(entries.begin(), entries.end());
    for (const fs::path& run : entries) {
      if (!fs::exists(run / "run.json")) continue;
      RunRecord r = recordFrom(nlohmann::json::parse(readFile(run / "run.json")));
      if (!seen.insert(r.name).second) continue; // the same run in two shards: keep the first
      fs::path dest = out / "runs" / r.name;
      if (fs::weakly_canonical(dest) != fs::weakly_canonical(run)) {
        fs::create_directories(dest);
        fs::copy(run, dest, fs::copy_options::overwrite_existing | fs::copy_options::recursive);
      }
      records.push_back(r);
    }
  }
  std::sort(records.begin(), records.end(),
            [](const RunRecord& a, const RunRecord& b) { return a.name < b.name; });
  if (o.log)
    *o.log << fmt::format("train: merged {} runs from {} directories\n", records.size(),
                          dirs.size());
  return select(records, o, out, "");
}

} // namespace shiftlaw::rl
