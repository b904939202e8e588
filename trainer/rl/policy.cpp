#include "trainer/rl/policy.h"

#include "compiler/driver/compile.h"
#include "compiler/frontend/diagnostics.h"
#include "trainer/rl/env.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <filesystem>

namespace shiftlaw::rl {

namespace {

const char* headName(Head h) {
  switch (h) {
  case Head::Gaussian:
    return "gaussian";
  case Head::Squashed:
    return "squashed";
  case Head::Categorical:
    return "categorical";
  }
  return "squashed";
}

template <typename V> std::vector<double> toList(const V& v) {
  std::vector<double> out(static_cast<size_t>(v.size()));
  for (long i = 0; i < v.size(); ++i)
    out[static_cast<size_t>(i)] = static_cast<double>(v(i));
  return out;
}

} // namespace

void Policy::normalizedObservation(const float* obs, float* out) const {
  std::copy(obs, obs + obsSize, out);
  normalizer.normalize(out, obsSize);
}

void Policy::act(const float* obs, float* u) const {
  Matrix x(obsSize, 1);
  normalizedObservation(obs, x.data());
  Matrix y = actor.predict(x);
  switch (head) {
  case Head::Gaussian:
    for (int i = 0; i < actSize; ++i)
      u[i] =
          static_cast<float>(std::clamp(y(i, 0) / actionScale[static_cast<size_t>(i)], -1.0, 1.0));
    break;
  case Head::Squashed:
    for (int i = 0; i < actSize; ++i)
      u[i] = std::tanh(y(i, 0));
    break;
  case Head::Categorical: {
    Eigen::Index best = 0;
    y.col(0).maxCoeff(&best);
    u[0] = static_cast<float>(best);
    break;
  }
  }
}

void Policy::plantAction(const float* obs, double* action) const {
  float u[8] = {};
  act(obs, u);
  toPlantAction(env, u, action);
}

void Policy::save(const std::string& dir) const {
  nlohmann::ordered_json j;
  j["format"] = "shiftlaw-policy";
  j["version"] = 1;
  j["algo"] = algo;
  j["env"] = sim::envName(env);
  j["head"] = headName(head);
  j["obs_size"] = obsSize;
  j["act_size"] = actSize;
  j["action_scale"] = actionScale;
  const MlpShape& s = actor.shape();
  j["actor"] = {{"inputs", s.inputs},
                {"hidden", s.hidden},
                {"outputs", s.outputs},
                {"activation", activationName(s.activation)},
                {"params", toList(actor.params)}};
  j["normalizer"] = {{"observations", normalizer.settings.observations},
                     {"mean", toList(normalizer.obs.mean)},
                     {"var", toList(normalizer.obs.var)},
                     {"count", normalizer.obs.count},
                     {"clip", normalizer.settings.clipObs},
                     {"epsilon", normalizer.settings.epsilon}};
  std::filesystem::create_directories(dir);
  writeFileAtomic((std::filesystem::path(dir) / "policy.json").string(), j.dump(1) + "\n");
}

Policy Policy::load(const std::string& dir) {
  std::string path = (std::filesystem::path(dir) / "policy.json").string();
  if (!std::filesystem::exists(path))
    userError(nullptr, {}, "E-io",
              fmt::format("'{}' is not a policy directory (no policy.json)", dir));
  Policy p;
  try {
    nlohmann::json j = nlohmann::json::parse(readFile(path));
    if (j.at("format") != "shiftlaw-policy")
      userError(nullptr, {}, "E-format", fmt::format("{}: not a shiftlaw policy", path));
    if (j.at("version").get<int>() != 1)
      userError(nullptr, {}, "E-format",
                fmt::format("{}: policy format version {} (this build reads 1)", path,
                            j.at("version").get<int>()));
    p.algo = j.at("algo");
    p.env = sim::parseEnv(j.at("env"));
    std::string head = j.at("head");
    p.head = head == "gaussian"      ? Head::Gaussian
             : head == "categorical" ? Head::Categorical
                                     : Head::Squashed;
    p.obsSize = j.at("obs_size");
    p.actSize = j.at("act_size");
    p.actionScale = j.at("action_scale").get<std::vector<double>>();
    const auto& a = j.at("actor");
    MlpShape shape{a.at("inputs"), a.at("hidden").get<std::vector<int>>(), a.at("outputs"),
                   parseActivation(a.at("activation"))};
    p.actor = Mlp(shape);
    auto params = a.at("params").get<std::vector<double>>();
    if (static_cast<long>(params.size()) != p.actor.params.size())
      userError(nullptr, {}, "E-format",
                fmt::format("{}: {} actor parameters, the shape needs {}", path, params.size(),
                            p.actor.params.size()));
    for (size_t i = 0; i < params.size(); ++i)
      p.actor.params(static_cast<long>(i)) = static_cast<float>(params[i]);
    const auto& n = j.at("normalizer");
    NormalizerSettings ns;
    ns.observations = n.at("observations");
    ns.clipObs = n.at("clip");
    ns.epsilon = n.at("epsilon");
    p.normalizer = Normalizer(p.obsSize, 1, ns);
    auto mean = n.at("mean").get<std::vector<double>>(),
         var = n.at("var").get<std::vector<double>>();
    if (static_cast<int>(mean.size()) != p.obsSize || static_cast<int>(var.size()) != p.obsSize)
      userError(nullptr, {}, "E-format", fmt::format("{}: normalizer size mismatch", path));
    p.normalizer.obs.mean = Eigen::Map<Eigen::VectorXd>(mean.data(), p.obsSize);
    p.normalizer.obs.var = Eigen::Map<Eigen::VectorXd>(var.data(), p.obsSize);
    p.normalizer.obs.count = n.at("count");
  } catch (const nlohmann::json::exception& e) {
    userError(nullptr, {}, "E-format", fmt::format("{}: {}", path, e.what()));
  }
  return p;
}

} // namespace shiftlaw::rl
