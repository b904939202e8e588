#include "sim/rollout_csv.h"

#include <fmt/format.h>

#include <algorithm>

namespace shiftlaw::sim {

RolloutCsv::RolloutCsv(EnvId env) : obs_(observationNames(env)), act_(actionNames(env)) {
  columns_ = {"episode", "step"};
  for (const auto& n : obs_)
    columns_.push_back(n);
  for (const auto& n : obs_)
    columns_.push_back("norm_" + n);
  for (const auto& n : act_)
    columns_.push_back(n);
}

std::string RolloutCsv::header() const {
  return fmt::format("{}\n", fmt::join(columns_, ","));
}

std::string RolloutCsv::line(const RolloutStep& s) const {
  std::string out = fmt::format("{},{}", static_cast<long long>(s.episode), s.step);
  for (float v : s.observation)
    out += fmt::format(",{}", v);
  for (float v : s.normalized)
    out += fmt::format(",{}", v);
  for (double v : s.action)
    out += fmt::format(",{}", v);
  return out + "\n";
}

std::vector<double> RolloutCsv::values(const std::vector<std::string>& columns,
                                       const RolloutStep& s) const {
  auto at = [](const std::vector<std::string>& names, const std::string& n) {
    return static_cast<size_t>(std::find(names.begin(), names.end(), n) - names.begin());
  };
  std::vector<double> row(columns.size(), 0.0);
  for (size_t c = 0; c < columns.size(); ++c) {
    const std::string& name = columns[c];
    if (name == "episode") row[c] = s.episode;
    if (name == "step") row[c] = s.step;
    if (size_t i = at(obs_, name); i < obs_.size()) row[c] = s.observation[i];
    if (name.rfind("norm_", 0) == 0)
      if (size_t i = at(obs_, name.substr(5)); i < obs_.size()) row[c] = s.normalized[i];
    if (size_t i = at(act_, name); i < act_.size()) row[c] = s.action[i];
  }
  return row;
}

} // namespace shiftlaw::sim
