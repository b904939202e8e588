#include "sim/episode.h"
#include "support/diagnostics.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace shiftlaw::sim {

namespace {
double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}
} // namespace

double searchScore(EnvId env, const EpisodeRecord& e, double chatterWeight) {
  double chatter = 0;
  if (chatterWeight != 0 && e.hold)
    for (double step : e.hold->actionStep)
      chatter += chatterWeight * step;
  if (env != EnvId::DelFly || e.terminated) return e.ret - chatter;
  auto success = e.metrics.find("success");
  bool settled = success != e.metrics.end() && success->second > 0;
  return (settled ? e.ret : e.ret - 100) - chatter;
}

Summary summarize(const std::vector<EpisodeRecord>& episodes) {
  Summary s;
  if (episodes.empty()) return s;
  std::vector<double> r;
  for (const auto& e : episodes)
    r.push_back(e.ret);
  double sum = 0;
  for (double x : r)
    sum += x;
  s.mean = sum / static_cast<double>(r.size());
  double var = 0;
  for (double x : r)
    var += (x - s.mean) * (x - s.mean);
  s.std = std::sqrt(var / static_cast<double>(r.size()));
  s.median = median(r);
  s.min = *std::min_element(r.begin(), r.end());
  s.max = *std::max_element(r.begin(), r.end());
  if (episodes.front().hold) {
    double held = 0;
    std::vector<double> p2p;
    std::vector<std::vector<double>> steps;
    for (const auto& e : episodes) {
      if (!e.hold) continue;
      held += e.hold->holds;
      s.limitCycles += e.hold->limitCycle;
      if (!e.hold->complete) continue;
      p2p.push_back(e.hold->peakToPeak);
      steps.resize(e.hold->actionStep.size());
      for (size_t i = 0; i < e.hold->actionStep.size(); ++i)
        steps[i].push_back(e.hold->actionStep[i]);
    }
    s.holdFraction = held / static_cast<double>(episodes.size());
    if (!p2p.empty()) s.medianHoldPeakToPeak = median(p2p);
    for (const auto& v : steps)
      s.medianActionStep.push_back(median(v));
  }
  if (episodes.front().metrics.count("success")) {
    double settled = 0;
    for (const auto& e : episodes)
      settled += e.metrics.at("success") > 0;
    s.successRate = settled / static_cast<double>(episodes.size());
  }
  return s;
}

namespace {

using Json = nlohmann::ordered_json;

Json holdJson(const HoldRecord& h) {
  Json j;
  j["complete"] = h.complete;
  j["holds"] = h.holds;
  if (!h.complete) return j;
  j["peak_to_peak"] = h.peakToPeak;
  j["obs_peak_to_peak"] = h.obsPeakToPeak;
  j["action_step"] = h.actionStep;
  j["frequency_hz"] = h.frequencyHz;
  j["limit_cycle"] = h.limitCycle;
  return j;
}

/// The episodes' hold in one place, with what it was judged against (the plant's HoldSpec).
Json holdSummaryJson(const std::string& env, const Summary& s) {
  Json j;
  j["window"] = "the last half of each episode";
  if (std::find(envNames().begin(), envNames().end(), env) != envNames().end())
    withPlant(parseEnv(env), [&](auto p) {
      if constexpr (HasHoldSpec<decltype(p)>) {
        HoldSpec spec = p.holdSpec();
        const Signal& signal = decltype(p)::kStateSignals[static_cast<size_t>(spec.state)];
        j["signal"] = signal.name;
        j["unit"] = signal.unit;
        j["tolerance_peak_to_peak"] = spec.peakToPeak;
        j["tolerance_action_step"] = spec.actionStep;
      }
    });
  j["fraction"] = s.holdFraction;
  j["limit_cycles"] = s.limitCycles;
  j["median_peak_to_peak"] =
      std::isnan(s.medianHoldPeakToPeak) ? Json(nullptr) : Json(s.medianHoldPeakToPeak);
  j["median_action_step"] = s.medianActionStep;
  return j;
}

} // namespace

std::string summaryJson(const std::string& env, const std::string& mode,
                        const std::vector<EpisodeRecord>& episodes) {
  nlohmann::ordered_json j;
  j["env"] = env;
  j["mode"] = mode;
  nlohmann::ordered_json eps = nlohmann::ordered_json::array();
  std::map<std::string, std::vector<double>> metrics;
  for (const auto& e : episodes) {
    nlohmann::ordered_json row = {
        {"seed", e.seed}, {"return", e.ret}, {"steps", e.steps}, {"terminated", e.terminated}};
    for (const auto& [k, v] : e.metrics) {
      row[k] = v;
      metrics[k].push_back(v);
    }
    if (e.hold) row["hold"] = holdJson(*e.hold);
    eps.push_back(row);
  }
  Summary s = summarize(episodes);
  j["count"] = episodes.size();
  j["mean"] = s.mean;
  j["std"] = s.std;
  j["median"] = s.median;
  j["min"] = s.min;
  j["max"] = s.max;
  if (mode != "policy") {
    // How often the plant left the law's input box (the law then saw clamped values).
    long clamped = 0, steps = 0;
    for (const auto& e : episodes)
      clamped += e.clampedSteps, steps += e.steps;
    j["clamped_steps"] = clamped;
    j["clamped_step_fraction"] = steps > 0 ? static_cast<double>(clamped) / steps : 0.0;
  }
  for (const auto& [k, v] : metrics) {
    double sum = 0;
    for (double x : v)
      sum += x;
    std::string key = k == "success" ? "success_rate" : k + "_mean";
    j[key] = sum / static_cast<double>(v.size());
    if (k == "settling_time") j["settling_time_median"] = median(v);
  }
  if (env == envName(EnvId::DelFly)) {
    // The settling figures are over the episodes that settled: say how many, and null where
    // none did.
    j["settled_episodes"] = metrics.count("settling_time") ? metrics["settling_time"].size() : 0;
    if (!metrics.count("settling_time")) j["settling_time_median"] = nullptr;
  }
  if (!std::isnan(s.holdFraction)) j["hold"] = holdSummaryJson(env, s);
  j["episodes"] = eps;
  return j.dump(1) + "\n";
}

std::vector<uint64_t> parseSeeds(const std::string& text, const std::string& flag) {
  auto number = [&](const std::string& s) {
    if (s.empty() || s.size() > 12 || s.find_first_not_of("0123456789") != std::string::npos)
      userError(nullptr, {}, "E-usage",
                fmt::format("{} '{}': expected A..B or a number of at most 12 digits", flag, text));
    return std::stoull(s);
  };
  size_t dots = text.find("..");
  uint64_t a = number(dots == std::string::npos ? text : text.substr(0, dots));
  uint64_t b = dots == std::string::npos ? a : number(text.substr(dots + 2));
  if (b < a || b - a > 10000000)
    userError(nullptr, {}, "E-usage",
              fmt::format("{} '{}': need A <= B and at most 10^7 seeds", flag, text));
  std::vector<uint64_t> seeds;
  for (uint64_t s = a; s <= b; ++s)
    seeds.push_back(s);
  return seeds;
}

} // namespace shiftlaw::sim
