// policy.json, written and read (the format: policy.h, docs/training.md).
//
// The reader trusts nothing in the file. Every field is checked for its type and range, and
// against the env (observation and action counts, discrete or not) and the actor's shape, so
// that a loaded policy acts without reading out of bounds. Sizes are checked before anything
// is allocated from them. Every error is a UserError (E-format) naming the file, with
// line:col for JSON syntax errors.
#include "trainer/rl/policy.h"

#include "support/atomic_file.h"
#include "support/diagnostics.h"
#include "support/json_file.h"
#include "trainer/rl/env.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cfloat>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <system_error>

namespace shiftlaw::rl {

namespace {

using Json = nlohmann::json;

/// The widest layer a policy file may declare (the trainer's nets are 64 or 256 wide).
constexpr long kMaxWidth = 1 << 16;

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

/// Checked access to the file's values; every failure names the file and the field.
class Reader {
public:
  explicit Reader(const SourceFile& file) : file_(file) {}

  [[noreturn]] void fail(const std::string& message) const {
    userError(&file_, {}, "E-format", message);
  }
  const Json& field(const Json& object, const std::string& key, const std::string& where) const {
    if (!object.is_object()) fail(fmt::format("\"{}\" must be an object", where));
    auto it = object.find(key);
    if (it == object.end()) fail(fmt::format("missing \"{}\"", name(where, key)));
    return *it;
  }
  std::string text(const Json& v, const std::string& what) const {
    if (!v.is_string()) fail(fmt::format("\"{}\" must be a string", what));
    return v.get<std::string>();
  }
  bool flag(const Json& v, const std::string& what) const {
    if (!v.is_boolean()) fail(fmt::format("\"{}\" must be true or false", what));
    return v.get<bool>();
  }
  long integer(const Json& v, const std::string& what, long lo, long hi) const {
    if (!v.is_number_integer()) fail(fmt::format("\"{}\" must be an integer", what));
    // Compared in the JSON's own integer type: no value wraps (lo <= 0 <= hi or 0 <= lo).
    bool inside = v.is_number_unsigned() ? v.get<uint64_t>() <= static_cast<uint64_t>(hi) &&
                                               static_cast<long>(v.get<uint64_t>()) >= lo
                                         : v.get<int64_t>() >= lo && v.get<int64_t>() <= hi;
    if (!inside) fail(fmt::format("\"{}\" is {}, expected {}..{}", what, v.dump(), lo, hi));
    return static_cast<long>(v.get<int64_t>());
  }
  /// A finite number, also representable as a float when `asFloat` (the actor's params).
  double number(const Json& v, const std::string& what, bool asFloat = false) const {
    if (!v.is_number()) fail(fmt::format("\"{}\" must be a number", what));
    double d = v.get<double>();
    if (!std::isfinite(d) || (asFloat && std::abs(d) > FLT_MAX))
      fail(fmt::format("\"{}\" is {}, not a finite {}", what, v.dump(),
                       asFloat ? "float" : "number"));
    return d;
  }
  /// An array of numbers; `size` >= 0 demands that many.
  std::vector<double> numbers(const Json& v, const std::string& what, long size = -1,
                              bool asFloat = false) const {
    if (!v.is_array()) fail(fmt::format("\"{}\" must be an array of numbers", what));
    if (size >= 0 && v.size() != static_cast<size_t>(size))
      fail(fmt::format("\"{}\" has {} numbers, expected {}", what, v.size(), size));
    std::vector<double> out;
    out.reserve(v.size());
    for (size_t i = 0; i < v.size(); ++i)
      out.push_back(number(v[i], fmt::format("{}[{}]", what, i), asFloat));
    return out;
  }
  static std::string name(const std::string& where, const std::string& key) {
    return where.empty() ? key : where + "." + key;
  }

private:
  const SourceFile& file_;
};

std::optional<sim::EnvId> envByName(const std::string& name) {
  const auto& names = sim::envNames();
  auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) return std::nullopt;
  return static_cast<sim::EnvId>(it - names.begin());
}

/// prior.inputs ([lo, hi] per observation) and prior.outputs ({"lo", "hi", "terms":
/// [[coefficient, [exponent per input]], ...]} per action): the law as written, in double.
sim::FloatLaw readPriorLaw(const Reader& in, const Json& prior, int obsSize, int actSize) {
  std::vector<std::pair<double, double>> ranges;
  const Json& inputs = in.field(prior, "inputs", "prior");
  if (!inputs.is_array() || static_cast<int>(inputs.size()) != obsSize)
    in.fail(fmt::format("\"prior.inputs\" must be {} [lo, hi] ranges", obsSize));
  for (size_t i = 0; i < inputs.size(); ++i) {
    std::vector<double> r = in.numbers(inputs[i], fmt::format("prior.inputs[{}]", i), 2);
    if (!(r[0] <= r[1])) in.fail(fmt::format("prior.inputs[{}] is empty", i));
    ranges.push_back({r[0], r[1]});
  }
  std::vector<sim::FloatPolynomial> polys;
  const Json& outputs = in.field(prior, "outputs", "prior");
  if (!outputs.is_array() || static_cast<int>(outputs.size()) != actSize)
    in.fail(fmt::format("\"prior.outputs\" must be {} polynomials", actSize));
  for (size_t k = 0; k < outputs.size(); ++k) {
    std::string where = fmt::format("prior.outputs[{}]", k);
    sim::FloatPolynomial poly;
    poly.lo = in.number(in.field(outputs[k], "lo", where), where + ".lo");
    poly.hi = in.number(in.field(outputs[k], "hi", where), where + ".hi");
    if (!(poly.lo <= poly.hi)) in.fail(where + " has lo > hi");
    const Json& terms = in.field(outputs[k], "terms", where);
    if (!terms.is_array() || terms.size() > 100000) in.fail(where + ".terms must be an array");
    for (size_t t = 0; t < terms.size(); ++t) {
      std::string w = fmt::format("{}.terms[{}]", where, t);
      if (!terms[t].is_array() || terms[t].size() != 2)
        in.fail(w + " must be [coefficient, [exponents]]");
      sim::FloatPolynomial::Term term;
      term.coefficient = in.number(terms[t][0], w + "[0]");
      const Json& exps = terms[t][1];
      if (!exps.is_array() || static_cast<int>(exps.size()) != obsSize)
        in.fail(fmt::format("{}[1] must hold {} exponents", w, obsSize));
      for (size_t i = 0; i < exps.size(); ++i)
        term.exponents.push_back(
            static_cast<int>(in.integer(exps[i], fmt::format("{}[1][{}]", w, i), 0, 64)));
      poly.terms.push_back(std::move(term));
    }
    polys.push_back(std::move(poly));
  }
  return sim::FloatLaw(std::move(polys), std::move(ranges));
}

Policy parsePolicy(const SourceFile& file) {
  Reader in(file);
  Json j = parseJsonFile(file);
  if (!j.is_object()) in.fail("not a shiftlaw policy (expected a JSON object)");
  const Json& format = in.field(j, "format", "");
  if (!format.is_string() || format.get<std::string>() != "shiftlaw-policy")
    in.fail("not a shiftlaw policy (\"format\" is not \"shiftlaw-policy\")");
  long version = in.integer(in.field(j, "version", ""), "version", 0, 1L << 30);
  if (version != 1 && version != 2)
    in.fail(fmt::format("policy format version {} (this build reads 1 and 2)", version));

  Policy p;
  p.algo = in.text(in.field(j, "algo", ""), "algo");
  std::string env = in.text(in.field(j, "env", ""), "env");
  std::optional<sim::EnvId> id = envByName(env);
  if (!id) in.fail(fmt::format("unknown env '{}' ({})", env, sim::envNameList()));
  p.env = *id;
  std::string head = in.text(in.field(j, "head", ""), "head");
  if (head == "gaussian")
    p.head = Head::Gaussian;
  else if (head == "squashed")
    p.head = Head::Squashed;
  else if (head == "categorical")
    p.head = Head::Categorical;
  else
    in.fail(fmt::format("unknown head '{}' (gaussian, squashed or categorical)", head));

  // The env fixes the sizes; the trainer's heads: categorical exactly for discrete actions.
  std::unique_ptr<Env> plant = makeEnv(*p.env);
  const bool categorical = p.head == Head::Categorical;
  if (categorical != plant->discrete())
    in.fail(fmt::format("head '{}' on {}, whose actions are {}", head, env,
                        plant->discrete() ? "discrete (head categorical)" : "continuous"));
  p.obsSize = static_cast<int>(in.integer(in.field(j, "obs_size", ""), "obs_size", 0, kMaxWidth));
  if (p.obsSize != plant->obsSize())
    in.fail(fmt::format("obs_size {}, but {} observes {}", p.obsSize, env, plant->obsSize()));
  p.actSize = static_cast<int>(in.integer(in.field(j, "act_size", ""), "act_size", 0, kMaxWidth));
  if (p.actSize != plant->actSize())
    in.fail(fmt::format("act_size {}, but {} has {} {}", p.actSize, env, plant->actSize(),
                        categorical ? "discrete actions" : "action dimensions"));
  p.actionScale =
      in.numbers(in.field(j, "action_scale", ""), "action_scale", categorical ? -1 : p.actSize);
  if (p.head == Head::Gaussian)
    for (size_t i = 0; i < p.actionScale.size(); ++i)
      if (!(p.actionScale[i] > 0))
        in.fail(fmt::format("action_scale[{}] is {}, expected > 0", i, p.actionScale[i]));
  if (!categorical)
    for (int i = 0; i < p.actSize; ++i)
      p.actionHalfRange.push_back(plant->actionHalfRange(i));

  const Json& a = in.field(j, "actor", "");
  MlpShape shape;
  shape.inputs =
      static_cast<int>(in.integer(in.field(a, "inputs", "actor"), "actor.inputs", 1, kMaxWidth));
  if (shape.inputs != p.obsSize)
    in.fail(fmt::format("actor.inputs {}, but obs_size is {}", shape.inputs, p.obsSize));
  const Json& hidden = in.field(a, "hidden", "actor");
  if (!hidden.is_array()) in.fail("\"actor.hidden\" must be an array of layer widths");
  for (size_t i = 0; i < hidden.size(); ++i)
    shape.hidden.push_back(
        static_cast<int>(in.integer(hidden[i], fmt::format("actor.hidden[{}]", i), 1, kMaxWidth)));
  shape.outputs =
      static_cast<int>(in.integer(in.field(a, "outputs", "actor"), "actor.outputs", 1, kMaxWidth));
  // Categorical: one logit per action; else the action, maybe followed by SAC's log-stds.
  if (categorical ? shape.outputs != p.actSize
                  : shape.outputs < p.actSize || shape.outputs > 2 * p.actSize)
    in.fail(fmt::format("actor.outputs {} for act_size {} (expected {})", shape.outputs, p.actSize,
                        categorical ? fmt::format("{}", p.actSize)
                                    : fmt::format("{}..{}", p.actSize, 2 * p.actSize)));
  std::string activation = in.text(in.field(a, "activation", "actor"), "actor.activation");
  if (activation != "tanh" && activation != "relu" && activation != "identity")
    in.fail(fmt::format("unknown actor.activation '{}' (tanh, relu or identity)", activation));
  shape.activation = parseActivation(activation);
  // The parameter count, before the network is allocated: the params must be in the file.
  const Json& params = in.field(a, "params", "actor");
  if (!params.is_array()) in.fail("\"actor.params\" must be an array of numbers");
  std::vector<long> dims{shape.inputs};
  dims.insert(dims.end(), shape.hidden.begin(), shape.hidden.end());
  dims.push_back(shape.outputs);
  const long have = static_cast<long>(params.size());
  long need = 0;
  size_t layer = 0;
  for (; layer + 1 < dims.size() && need <= have; ++layer)
    need += dims[layer + 1] * dims[layer] + dims[layer + 1]; // < 2^33 a layer: no overflow
  if (need != have)
    in.fail(fmt::format("{} actor parameters, the shape needs {}{}", have,
                        layer + 1 < dims.size() ? "more than " : "", need));
  std::vector<double> values = in.numbers(params, "actor.params", -1, true);
  p.actor = Mlp(shape);
  for (size_t i = 0; i < values.size(); ++i)
    p.actor.params(static_cast<long>(i)) = static_cast<float>(values[i]);

  const Json& n = in.field(j, "normalizer", "");
  NormalizerSettings ns;
  ns.observations = in.flag(in.field(n, "observations", "normalizer"), "normalizer.observations");
  // The clipped value becomes a float.
  ns.clipObs = in.number(in.field(n, "clip", "normalizer"), "normalizer.clip", true);
  if (!(ns.clipObs > 0)) in.fail(fmt::format("normalizer.clip is {}, expected > 0", ns.clipObs));
  ns.epsilon = in.number(in.field(n, "epsilon", "normalizer"), "normalizer.epsilon");
  if (ns.epsilon < 0) in.fail(fmt::format("normalizer.epsilon is {}, expected >= 0", ns.epsilon));
  std::vector<double> mean = in.numbers(in.field(n, "mean", "normalizer"), "normalizer.mean",
                                        p.obsSize),
                      var =
                          in.numbers(in.field(n, "var", "normalizer"), "normalizer.var", p.obsSize);
  for (size_t i = 0; i < var.size(); ++i)
    if (var[i] < 0 || (ns.observations && !(var[i] + ns.epsilon > 0)))
      in.fail(fmt::format("normalizer.var[{}] is {} (with epsilon {}): the scale must be > 0", i,
                          var[i], ns.epsilon));
  double count = in.number(in.field(n, "count", "normalizer"), "normalizer.count");
  if (count < 0) in.fail(fmt::format("normalizer.count is {}, expected >= 0", count));
  p.normalizer = Normalizer(p.obsSize, 1, ns);
  p.normalizer.obs.mean = Eigen::Map<Eigen::VectorXd>(mean.data(), p.obsSize);
  p.normalizer.obs.var = Eigen::Map<Eigen::VectorXd>(var.data(), p.obsSize);
  p.normalizer.obs.count = count;

  // Version 2: a residual policy's law. Version 1 has none (a reader that ignored it would act
  // without the law, hence the version).
  if (version >= 2) {
    const Json& prior = in.field(j, "prior", "");
    std::string law = in.text(in.field(prior, "law", "prior"), "prior.law");
    p.prior = Prior(file.path(), law, readPriorLaw(in, prior, p.obsSize, p.actSize), *p.env);
    std::vector<double> scale =
        in.numbers(in.field(prior, "residual_scale", "prior"), "prior.residual_scale", p.actSize);
    for (size_t i = 0; i < scale.size(); ++i) {
      double half = actionHalfRange(*p.env, static_cast<int>(i));
      if (!(scale[i] > 0 && scale[i] <= half))
        in.fail(fmt::format("prior.residual_scale[{}] is {}, expected in (0, {}] ({}'s half range)",
                            i, scale[i], half, env));
    }
    p.prior.setResidualScale(std::move(scale));
  }
  return p;
}

} // namespace

void Policy::save(const std::string& dir) const {
  nlohmann::ordered_json j;
  j["format"] = "shiftlaw-policy";
  j["version"] = prior.empty() ? 1 : 2;
  j["algo"] = algo;
  j["env"] = sim::envName(registeredPlant());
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
  if (!prior.empty()) {
    nlohmann::ordered_json inputs = nlohmann::ordered_json::array(),
                           outputs = nlohmann::ordered_json::array();
    for (const auto& [lo, hi] : prior.law().inputRanges())
      inputs.push_back({lo, hi});
    for (const auto& poly : prior.law().outputs()) {
      nlohmann::ordered_json terms = nlohmann::ordered_json::array();
      for (const auto& t : poly.terms)
        terms.push_back({t.coefficient, t.exponents});
      outputs.push_back({{"lo", poly.lo}, {"hi", poly.hi}, {"terms", terms}});
    }
    j["prior"] = {{"law", prior.lawText()},
                  {"inputs", inputs},
                  {"outputs", outputs},
                  {"residual_scale", prior.residualScale()}};
  }
  j["normalizer"] = {{"observations", normalizer.settings.observations},
                     {"mean", toList(normalizer.obs.mean)},
                     {"var", toList(normalizer.obs.var)},
                     {"count", normalizer.obs.count},
                     {"clip", normalizer.settings.clipObs},
                     {"epsilon", normalizer.settings.epsilon}};
  std::filesystem::create_directories(dir);
  writeFileAtomic((std::filesystem::path(dir) / "policy.json").string(), j.dump(1) + "\n");
}

Policy Policy::parse(const SourceFile& file) {
  try {
    return parsePolicy(file);
  } catch (const Json::exception& e) { // every access is checked; this is a safety net
    userError(&file, {}, "E-format", e.what());
  }
}

Policy Policy::load(const std::string& dir) {
  std::string path = (std::filesystem::path(dir) / "policy.json").string();
  std::error_code ec; // a path the OS refuses is a missing policy, not an exception
  if (!std::filesystem::exists(path, ec))
    userError(nullptr, {}, "E-io",
              fmt::format("'{}' is not a policy directory (no policy.json)", dir));
  return parse(SourceFile::load(path));
}

} // namespace shiftlaw::rl
