// How the report prints a number from a stage's result: one set of formats for every section,
// and "-" wherever the value is missing.
#pragma once

#include "pipeline/stage_results.h"

#include <string>

namespace shiftlaw::pipeline {

/// "3.142": `digits` decimals.
std::string fixedDigits(Number v, int digits);
/// "0.0001234": four significant digits.
std::string general(Number v);
/// "1.18e-04"-like: three significant digits, for error bounds.
std::string scientific(Number v);
/// "-142.70 ± 1.25".
std::string plusMinus(Number mean, Number std);
/// "yes" / "no".
std::string yesNo(bool v);
/// "91.6 %": a rate in [0, 1] with one decimal.
std::string percent(Number rate);
/// A number as a table cell: `digits` decimals, but small magnitudes with two significant
/// digits, so that -0.04 never prints as "-0.0"; "-" when missing.
std::string cell(Number v, int digits = 1);
/// The fixed decimals one column of numbers is printed with: enough for two significant digits
/// of its smallest nonzero value, within [least, most], so a column never mixes -0.9 with -0.044.
int columnDigits(const std::vector<Number>& column, int least = 1, int most = 5);

} // namespace shiftlaw::pipeline
