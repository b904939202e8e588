#include "sim/episode.h"
#include "support/diagnostics.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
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

double searchScore(EnvId env, const EpisodeRecord& e) {
  if (env != EnvId::DelFly || e.terminated) return e.ret;
  auto success = e.metrics.find("success");
  bool settled = success != e.metrics.end() && success->second > 0;
  return settled ? e.ret : e.ret - 100;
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
  if (episodes.front().metrics.count("success")) {
    double settled = 0;
    for (const auto& e : episodes)
      settled += e.metrics.at("success") > 0;
    s.successRate = settled / static_cast<double>(episodes.size());
  }
  return s;
}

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
