#include "pipeline/report_format.h"

#include <fmt/format.h>

#include <cmath>

namespace shiftlaw::pipeline {

std::string fixedDigits(const nlohmann::ordered_json& v, int digits) {
  return v.is_number() ? fmt::format("{:.{}f}", v.get<double>(), digits) : "-";
}

std::string general(const nlohmann::ordered_json& v) {
  return v.is_number() ? fmt::format("{:.4g}", v.get<double>()) : "-";
}

std::string scientific(const nlohmann::ordered_json& v) {
  return v.is_number() ? fmt::format("{:.3g}", v.get<double>()) : "-";
}

std::string plusMinus(const nlohmann::ordered_json& mean, const nlohmann::ordered_json& std) {
  return mean.is_number() && std.is_number()
             ? fmt::format("{:.2f} ± {:.2f}", mean.get<double>(), std.get<double>())
             : "-";
}

std::string yesNo(const nlohmann::ordered_json& v) {
  return v.is_boolean() ? (v.get<bool>() ? "yes" : "no") : "-";
}

std::string percent(const nlohmann::ordered_json& rate) {
  return rate.is_number() ? fmt::format("{:.1f} %", 100 * rate.get<double>()) : "-";
}

std::string cell(const nlohmann::ordered_json& v, int digits) {
  if (v.is_boolean()) return yesNo(v);
  if (v.is_string()) return v.get<std::string>();
  if (!v.is_number()) return "-";
  double x = v.get<double>();
  if (x != 0 && std::abs(x) < std::pow(10.0, -digits)) return fmt::format("{:.2g}", x);
  return fmt::format("{:.{}f}", x, digits);
}

} // namespace shiftlaw::pipeline
