// Closed-loop episodes: a plant, a policy, a seed. Templates, so the step loop is direct calls.
//
// A policy is any type with `void act(const float* obs, double* action)` (and optionally
// `void beginEpisode(uint64_t seed)`, told which episode starts). The action vector is
// zeroed before each call, so a law with fewer outputs than the plant has actions leaves the
// rest at zero. Episodes run until the plant terminates or truncates.
#pragma once

#include "sim/hold.h"
#include "sim/plant_setup.h"
#include "sim/plants/registry.h"
#include "support/progress.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace shiftlaw::sim {

struct EpisodeRecord {
  uint64_t seed = 0;
  double ret = 0;
  int steps = 0;
  bool terminated = false;
  int clampedSteps = 0; ///< steps where an observation lay outside the law's input ranges
  std::map<std::string, double> metrics; ///< task metrics (TaskMetrics below)
  std::optional<HoldRecord> hold;        ///< for plants with a HoldSpec (sim/hold.h)
};

/// One row per control step, for --csv and plots.
struct TrajectoryLog {
  int obsSize = 0, actSize = 0;
  std::vector<float> obs;
  std::vector<double> act, reward;
};

/// Task metrics, per plant type. The default has none, but for a plant whose episode ends only
/// at its goal (kTerminatesAtGoal): success is reaching it.
template <typename Plant> struct TaskMetrics {
  void begin(const Plant&) {}
  void step(const Plant&, const double*) {}
  void end(const Plant&, EpisodeRecord& r) {
    if constexpr (requires { Plant::kTerminatesAtGoal; })
      if (Plant::kTerminatesAtGoal) r.metrics["success"] = r.terminated ? 1 : 0;
  }
};

/// DelFly: success (no failure, |pitch error| < 2 deg over the last 0.5 s), the 5 % settling time
/// of pitch (successful episodes only), RMS pitch and altitude errors, mean |Gamma_cmd| (deg) and
/// mean |delta_f| (Hz).
template <> struct TaskMetrics<DelFly> {
  double e0 = 0, sumTh2 = 0, sumZ2 = 0, sumGamma = 0, sumDf = 0, lastOutside = 0, maxTailErr = 0;
  int n = 0;
  void begin(const DelFly& p) { e0 = std::fabs(p.s[DelFly::Theta] - p.thetaRef); }
  void step(const DelFly& p, const double* action) {
    double e = p.s[DelFly::Theta] - p.thetaRef, ez = p.s[DelFly::Z] - p.zRef;
    ++n;
    double t = n * p.controlDt();
    sumTh2 += e * e;
    sumZ2 += ez * ez;
    sumGamma += std::fabs(std::clamp(action[0], -p.params.maxDihedral, p.params.maxDihedral));
    sumDf += p.task == DelFly::Task::A ? 0 : std::fabs(action[1]);
    double band = std::max(0.05 * e0, 0.5 * 3.14159265358979323846 / 180);
    if (std::fabs(e) > band) lastOutside = t;
    if (t > p.maxSteps * p.controlDt() - 0.5) maxTailErr = std::max(maxTailErr, std::fabs(e));
  }
  void end(const DelFly& p, EpisodeRecord& r) {
    constexpr double kDeg = 3.14159265358979323846 / 180;
    int steps = std::max(n, 1);
    bool success = !r.terminated && maxTailErr < 2 * kDeg;
    r.metrics["success"] = success ? 1 : 0;
    // Only an episode that settles has a settling time: a fallen one's last time outside the
    // band is the time it fell (issue 32: "success 0.0 %, median settling 1.000 s").
    if (success) r.metrics["settling_time"] = lastOutside;
    r.metrics["rms_pitch_error_deg"] = std::sqrt(sumTh2 / steps) / kDeg;
    r.metrics["rms_altitude_error"] = std::sqrt(sumZ2 / steps);
    r.metrics["effort_gamma_deg"] = sumGamma / steps / kDeg;
    r.metrics["effort_delta_f"] = sumDf / steps;
    (void)p;
  }
};

/// What every episode runner records beside the return: the task's metrics and the hold.
template <typename Plant> struct Metrics {
  TaskMetrics<Plant> task;
  HoldTracker<Plant> hold;
  void begin(const Plant& p) {
    task.begin(p);
    hold.begin(p);
  }
  void step(const Plant& p, const double* action) {
    task.step(p, action);
    hold.step(p, action);
  }
  void end(const Plant& p, EpisodeRecord& r) {
    task.end(p, r);
    hold.end(p, r.terminated, r.hold);
  }
};

template <typename Plant, typename Policy>
EpisodeRecord runEpisode(Plant plant, Policy& policy, uint64_t seed, TrajectoryLog* log = nullptr) {
  plant.reset(seed);
  if constexpr (requires { policy.beginEpisode(seed); }) policy.beginEpisode(seed);
  float obs[Plant::kObs];
  double action[Plant::kAct];
  EpisodeRecord r;
  r.seed = seed;
  Metrics<Plant> metrics;
  metrics.begin(plant);
  if (log) {
    log->obsSize = Plant::kObs;
    log->actSize = Plant::kAct;
  }
  while (true) {
    plant.observe(obs);
    std::fill(action, action + Plant::kAct, 0.0);
    policy.act(obs, action);
    // A law sees observations clamped to its input ranges: count how often that happens.
    if constexpr (requires { policy.clampedInputs(obs); })
      if (policy.clampedInputs(obs) > 0) ++r.clampedSteps;
    StepResult s = plant.step(action);
    if (log) {
      log->obs.insert(log->obs.end(), obs, obs + Plant::kObs);
      log->act.insert(log->act.end(), action, action + Plant::kAct);
      log->reward.push_back(s.reward);
    }
    metrics.step(plant, action);
    r.ret += s.reward;
    ++r.steps;
    if (s.terminated || s.truncated) {
      r.terminated = s.terminated;
      break;
    }
  }
  metrics.end(plant, r);
  return r;
}

/// Runs `seeds` over `threads` workers; `makePolicy()` builds one policy per worker. Results
/// come back in seed order, whatever the thread count. `progress`, when given, hears of each
/// finished episode (done of seeds.size()).
template <typename Plant, typename MakePolicy>
std::vector<EpisodeRecord> evaluate(const Plant& prototype, MakePolicy&& makePolicy,
                                    const std::vector<uint64_t>& seeds, unsigned threads,
                                    const ProgressCallback& progress = {}) {
  std::vector<EpisodeRecord> out(seeds.size());
  threads = std::max(1u, std::min<unsigned>(threads, static_cast<unsigned>(seeds.size())));
  std::atomic<size_t> finished{0};
  auto work = [&](unsigned t) {
    auto policy = makePolicy();
    for (size_t i = t; i < seeds.size(); i += threads) {
      out[i] = runEpisode(prototype, *policy, seeds[i]);
      size_t n = ++finished;
      if (progress)
        progress(static_cast<double>(n), static_cast<double>(seeds.size()), std::string());
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t)
    pool.emplace_back(work, t);
  work(0);
  for (auto& th : pool)
    th.join();
  return out;
}

/// mean, std (population, as numpy), median, min, max of the returns, plus each metric's mean
/// (and the DelFly's success_rate and settling_time_median), as JSON with the episodes.
std::string summaryJson(const std::string& env, const std::string& mode,
                        const std::vector<EpisodeRecord>& episodes);
struct Summary {
  double mean = 0, std = 0, median = 0, min = 0, max = 0;
  /// The share of episodes with a "success" metric above 0 (the DelFly's settling, a goal
  /// reached); NaN for plants without one.
  double successRate = std::numeric_limits<double>::quiet_NaN();
  /// Hold quality (sim/hold.h) over the episodes that have a record; NaN / 0 without any.
  double holdFraction = std::numeric_limits<double>::quiet_NaN();
  int limitCycles = 0;
  double medianHoldPeakToPeak = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> medianActionStep; ///< per action
};
Summary summarize(const std::vector<EpisodeRecord>& episodes);

/// evaluate() on the plant `env` set up as `setup`, for callers that hold the plant by name.
template <typename MakePolicy>
std::vector<EpisodeRecord> evaluateOn(EnvId env, const PlantSetup& setup, MakePolicy&& makePolicy,
                                      const std::vector<uint64_t>& seeds, unsigned threads,
                                      const ProgressCallback& progress = {}) {
  return withPlant(env, setup, [&](auto prototype) {
    return evaluate(prototype, makePolicy, seeds, threads, progress);
  });
}

/// The mean return of evaluateOn.
template <typename MakePolicy>
double meanReturn(EnvId env, const PlantSetup& setup, MakePolicy&& makePolicy,
                  const std::vector<uint64_t>& seeds, unsigned threads) {
  return summarize(evaluateOn(env, setup, makePolicy, seeds, threads)).mean;
}

/// What the student search and closed-loop refinement maximise for one episode: its return,
/// except that a DelFly episode that stays up but does not settle (not within 2 deg over the
/// last 0.5 s) scores as a fall would (-100 more). The DelFly's acceptance is a success rate,
/// and its return alone pays little for the last degrees (a 3 deg offset costs 0.014 over 5 s).
/// Less `chatterWeight` x the mean |u_k - u_(k-1)| a step over the hold window, summed over the
/// actions (sim/hold.h): a return barely pays for a torque that never rests.
double searchScore(EnvId env, const EpisodeRecord& episode, double chatterWeight = 0);

/// The mean searchScore of evaluateOn (a search's score for one controller).
template <typename MakePolicy>
double meanScore(EnvId env, const PlantSetup& setup, MakePolicy&& makePolicy,
                 const std::vector<uint64_t>& seeds, unsigned threads, double chatterWeight = 0) {
  std::vector<EpisodeRecord> episodes = evaluateOn(env, setup, makePolicy, seeds, threads);
  double total = 0;
  for (const auto& e : episodes)
    total += searchScore(env, e, chatterWeight);
  return episodes.empty() ? 0 : total / static_cast<double>(episodes.size());
}

/// meanScore averaged over several set-ups of one plant, each on the same `seeds` (a search's
/// objective that weighs a learning scenario and a harder margin scenario alike).
template <typename MakePolicy>
double meanScore(EnvId env, const std::vector<PlantSetup>& setups, MakePolicy&& makePolicy,
                 const std::vector<uint64_t>& seeds, unsigned threads, double chatterWeight = 0) {
  double total = 0;
  for (const PlantSetup& setup : setups)
    total += meanScore(env, setup, makePolicy, seeds, threads, chatterWeight);
  return setups.empty() ? 0 : total / static_cast<double>(setups.size());
}

/// Parses "A..B" (inclusive) or a single seed.
std::vector<uint64_t> parseSeeds(const std::string& text, const std::string& flag = "--seeds");

} // namespace shiftlaw::sim
