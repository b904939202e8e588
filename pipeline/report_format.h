// How the report prints a number read from a stage's JSON: one set of formats for every
// section, and "-" wherever the value is missing or not a number.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace shiftlaw::pipeline {

/// "3.142": `digits` decimals.
std::string fixedDigits(const nlohmann::ordered_json& v, int digits);
/// "0.0001234": four significant digits.
std::string general(const nlohmann::ordered_json& v);
/// "1.18e-04"-like: three significant digits, for error bounds.
std::string scientific(const nlohmann::ordered_json& v);
/// "-142.70 ± 1.25".
std::string plusMinus(const nlohmann::ordered_json& mean, const nlohmann::ordered_json& std);
/// "yes" / "no".
std::string yesNo(const nlohmann::ordered_json& v);
/// "91.6 %": a rate in [0, 1] with one decimal.
std::string percent(const nlohmann::ordered_json& rate);
/// A table cell of any type: strings as they are, booleans as yes / no, null as "-", and
/// numbers with `digits` decimals, but small magnitudes with two significant digits, so that
/// -0.04 never prints as "-0.0".
std::string cell(const nlohmann::ordered_json& v, int digits = 1);

} // namespace shiftlaw::pipeline
