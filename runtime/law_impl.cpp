#include "runtime/law_impl.h"

#include "runtime/math_function.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <stdexcept>

namespace shiftlaw::runtime {

using nlohmann::ordered_json;

namespace {

ordered_json polynomialsJson(const std::vector<LawPolynomial>& polys) {
  ordered_json all = ordered_json::array();
  for (const auto& p : polys) {
    ordered_json terms = ordered_json::array();
    for (const auto& t : p)
      terms.push_back({{"exponents", t.exponents}, {"coefficient", t.coefficient}});
    all.push_back(terms);
  }
  return all;
}

std::vector<LawSignal> signalsFrom(const nlohmann::json& j, const char* key) {
  std::vector<LawSignal> out;
  if (!j.contains(key)) return out; // a law without inputs has no "inputs" key
  for (const auto& s : j.at(key))
    out.push_back({s.at("name").get<std::string>(), s.at("lo").get<std::string>(),
                   s.at("hi").get<std::string>()});
  return out;
}

std::vector<LawPolynomial> polynomialsFrom(const nlohmann::json& j, const char* key, size_t outputs,
                                           size_t inputs) {
  std::vector<LawPolynomial> polys;
  const auto& all = j.at(key);
  if (all.size() != outputs)
    throw std::runtime_error(std::string("law_impl.json: \"") + key + "\" has " +
                             std::to_string(all.size()) + " polynomials for " +
                             std::to_string(outputs) + " outputs");
  for (const auto& p : all) {
    LawPolynomial poly;
    for (const auto& t : p) {
      LawTerm term{t.at("exponents").get<std::vector<int>>(),
                   t.at("coefficient").get<std::string>()};
      if (term.exponents.size() != inputs)
        throw std::runtime_error("law_impl.json: exponent vector of the wrong length");
      poly.push_back(std::move(term));
    }
    polys.push_back(std::move(poly));
  }
  return polys;
}

ordered_json functionsJson(const std::vector<LawFunction>& functions) {
  ordered_json all = ordered_json::array();
  for (const auto& f : functions)
    all.push_back({{"function", f.function}, {"argument", polynomialsJson({f.argument})[0]}});
  return all;
}

std::vector<LawFunction> functionsFrom(const nlohmann::json& j, const char* key, size_t inputs) {
  std::vector<LawFunction> out;
  if (!j.contains(key)) return out; // a polynomial law has none
  size_t numVars = inputs + j.at(key).size();
  for (const auto& f : j.at(key)) {
    LawFunction fn{f.at("function").get<std::string>(), {}};
    if (!functionByName(fn.function))
      throw std::runtime_error("law_impl.json: unknown function '" + fn.function + "'");
    nlohmann::json wrapped = {{"p", nlohmann::json::array({f.at("argument")})}};
    fn.argument = polynomialsFrom(wrapped, "p", 1, numVars)[0];
    // An argument reads only the functions before it.
    for (const auto& t : fn.argument)
      for (size_t v = inputs + out.size(); v < t.exponents.size(); ++v)
        if (t.exponents[v]) throw std::runtime_error("law_impl.json: a function reads a later one");
    out.push_back(std::move(fn));
  }
  return out;
}

} // namespace

double lawFunctionValue(const std::string& function, double x) {
  return evaluateFunction(*functionByName(function), x); // read checks every name
}

std::string lawImplToJson(const ExpandedLaw& law) {
  ordered_json j;
  j["format"] = "shiftlaw-law-impl";
  j["version"] = 1;
  for (const auto& in : law.inputs)
    j["inputs"].push_back({{"name", in.name}, {"lo", in.lo}, {"hi", in.hi}});
  for (const auto& out : law.outputs)
    j["outputs"].push_back({{"name", out.name}, {"lo", out.lo}, {"hi", out.hi}});
  j["polynomials"] = polynomialsJson(law.implemented); // L_impl: what the hardware approximates
  j["requested"] = polynomialsJson(law.requested);     // L: the law as written
  if (!law.implementedFunctions.empty()) {
    j["functions"] = functionsJson(law.implementedFunctions);
    j["requested_functions"] = functionsJson(law.requestedFunctions);
  }
  return j.dump(1) + "\n";
}

ExpandedLaw lawImplFromJson(const std::string& text) {
  nlohmann::json j = nlohmann::json::parse(text); // throws on malformed JSON
  if (j.value("format", "") != "shiftlaw-law-impl" || j.value("version", 0) != 1)
    throw std::runtime_error("law_impl.json: not a shiftlaw-law-impl version 1 document");
  try {
    ExpandedLaw law;
    law.inputs = signalsFrom(j, "inputs");
    law.outputs = signalsFrom(j, "outputs");
    law.implementedFunctions = functionsFrom(j, "functions", law.inputs.size());
    law.requestedFunctions = functionsFrom(j, "requested_functions", law.inputs.size());
    if (law.implementedFunctions.size() != law.requestedFunctions.size())
      throw std::runtime_error("law_impl.json: \"functions\" and \"requested_functions\" differ");
    law.implemented = polynomialsFrom(j, "polynomials", law.outputs.size(), law.numVars());
    law.requested = polynomialsFrom(j, "requested", law.outputs.size(), law.numVars());
    return law;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("law_impl.json: ") + e.what());
  }
}

} // namespace shiftlaw::runtime
