#include "sim/plants/registry.h"

#include "support/diagnostics.h"

#include <fmt/format.h>

#include <algorithm>

namespace shiftlaw::sim {

namespace {

/// f(P{}) for every plant in the list, in order.
template <typename F, typename... Ps> void forEachPlant(F&& f, PlantList<Ps...>) {
  (f(Ps{}), ...);
}

template <size_t N> std::vector<std::string> names(const std::array<Signal, N>& signals) {
  std::vector<std::string> out;
  for (const auto& s : signals)
    out.push_back(s.name);
  return out;
}

template <size_t N> std::vector<std::string> units(const std::array<Signal, N>& signals) {
  std::vector<std::string> out;
  for (const auto& s : signals)
    out.push_back(s.unit);
  return out;
}

} // namespace

const std::vector<std::string>& envNames() {
  static const std::vector<std::string> all = [] {
    std::vector<std::string> v;
    forEachPlant([&](auto p) { v.push_back(decltype(p)::kName); }, Plants{});
    return v;
  }();
  return all;
}

std::string envNameList() {
  const auto& n = envNames();
  std::string list;
  for (size_t i = 0; i < n.size(); ++i)
    list += (i == 0 ? "" : i + 1 == n.size() ? " or " : ", ") + n[i];
  return list;
}

EnvId parseEnv(const std::string& name) {
  const auto& n = envNames();
  auto it = std::find(n.begin(), n.end(), name);
  if (it == n.end())
    userError(nullptr, {}, "E-usage",
              fmt::format("unknown --env '{}' (expected {})", name, envNameList()));
  return static_cast<EnvId>(it - n.begin());
}

const char* envName(EnvId id) {
  return withPlant(id, [](auto p) { return decltype(p)::kName; });
}

std::vector<std::string> observationNames(EnvId id) {
  return withPlant(id, [](auto p) { return names(decltype(p)::kObservations); });
}

std::vector<std::string> actionNames(EnvId id) {
  return withPlant(id, [](auto p) { return names(decltype(p)::kActions); });
}

std::vector<std::string> observationUnits(EnvId id) {
  return withPlant(id, [](auto p) { return units(decltype(p)::kObservations); });
}

std::vector<std::string> actionUnits(EnvId id) {
  return withPlant(id, [](auto p) { return units(decltype(p)::kActions); });
}

std::optional<std::pair<double, double>> signalRange(EnvId id, const std::string& name) {
  using Range = std::optional<std::pair<double, double>>;
  auto find = [&](const auto& signals) -> Range {
    for (const Signal& s : signals)
      if (name == s.name && s.bounded()) return std::pair{s.lo, s.hi};
    return std::nullopt;
  };
  return withPlant(id, [&](auto p) -> Range {
    if (Range r = find(decltype(p)::kObservations)) return r;
    return find(decltype(p)::kActions);
  });
}

bool discreteActions(EnvId id) {
  return withPlant(id, [](auto p) { return kDiscrete<decltype(p)>; });
}

bool shapedByDefault(EnvId id) {
  return withPlant(id, [](auto p) { return kShaped<decltype(p)>; });
}

double actionHalfRange(EnvId id, int i) {
  return withPlant(id, [&](auto p) { return p.actionHalfRange(i); });
}

InputBinding bindLawInputs(EnvId env, const std::vector<std::string>& law) {
  std::vector<std::string> obs = observationNames(env);
  auto list = [](const std::vector<std::string>& v) {
    return fmt::format("{}", fmt::join(v, ", "));
  };
  if (law.size() != obs.size())
    userError(nullptr, {}, "E-usage",
              fmt::format("the law has {} input(s) ({}); {} observes {} values ({})", law.size(),
                          list(law), envName(env), obs.size(), list(obs)));
  if (law == obs) return InputBinding::ByName;
  for (size_t i = 0; i < law.size(); ++i) {
    bool isObservation = std::find(obs.begin(), obs.end(), law[i]) != obs.end();
    bool isNormalised = law[i].rfind("norm_", 0) == 0 &&
                        std::find(obs.begin(), obs.end(), law[i].substr(5)) != obs.end();
    if (isNormalised)
      userError(nullptr, {}, "E-usage",
                fmt::format("the law's input '{}' is a normalised observation, but {} gives raw "
                            "ones ({}): fit the student on the raw columns, or normalise inside "
                            "the law with lets",
                            law[i], envName(env), list(obs)));
    if (isObservation && law[i] != obs[i])
      userError(nullptr, {}, "E-usage",
                fmt::format("the law's inputs ({}) name {}'s observations in another order ({}): "
                            "input {} '{}' would read '{}'",
                            list(law), envName(env), list(obs), i + 1, law[i], obs[i]));
  }
  return InputBinding::ByPosition;
}

} // namespace shiftlaw::sim
