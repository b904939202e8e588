#include "pipeline/report_format.h"

#include <fmt/format.h>

#include <cmath>

namespace shiftlaw::pipeline {

std::string fixedDigits(Number v, int digits) {
  return v ? fmt::format("{:.{}f}", *v, digits) : "-";
}

std::string general(Number v) {
  return v ? fmt::format("{:.4g}", *v) : "-";
}

std::string scientific(Number v) {
  return v ? fmt::format("{:.3g}", *v) : "-";
}

std::string plusMinus(Number mean, Number std) {
  return mean && std ? fmt::format("{:.2f} ± {:.2f}", *mean, *std) : "-";
}

std::string yesNo(bool v) {
  return v ? "yes" : "no";
}

std::string percent(Number rate) {
  return rate ? fmt::format("{:.1f} %", 100 * *rate) : "-";
}

int columnDigits(const std::vector<Number>& column, int least, int most) {
  int digits = least;
  for (const Number& v : column)
    if (v && *v != 0 && std::isfinite(*v))
      digits = std::max(digits, 1 - static_cast<int>(std::floor(std::log10(std::abs(*v)))));
  return std::min(digits, most);
}

std::string cell(Number v, int digits) {
  if (!v) return "-";
  double x = *v;
  if (x != 0 && std::abs(x) < std::pow(10.0, -digits)) return fmt::format("{:.2g}", x);
  return fmt::format("{:.{}f}", x, digits);
}

} // namespace shiftlaw::pipeline
