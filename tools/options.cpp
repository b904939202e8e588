#include "tools/options.h"

#include "sim/episode.h"
#include "sim/plants/registry.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <unistd.h>

namespace shiftlaw::tools {

namespace {

std::string show(long double v, bool integer) {
  if (integer) return fmt::format("{}", static_cast<long long>(v));
  return fmt::format("{:g}", static_cast<double>(v));
}

/// Strict decimal: digits with an optional leading '-', nothing else.
bool parseInteger(const std::string& s, long double& out) {
  if (s.empty()) return false;
  size_t i = s[0] == '-' ? 1 : 0;
  if (i == s.size() || s.size() > 20) return false;
  for (size_t k = i; k < s.size(); ++k)
    if (s[k] < '0' || s[k] > '9') return false;
  out = std::strtold(s.c_str(), nullptr);
  return true;
}

/// A double, as the flag's variable will hold it (so the range compares what is used).
bool parseReal(const std::string& s, long double& out) {
  if (s.empty() || std::isspace(static_cast<unsigned char>(s[0]))) return false;
  // strtod also reads hex floats, "nan" and "inf": only plain decimals are numbers here.
  for (char c : s)
    if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.' ||
          c == 'e' || c == 'E'))
      return false;
  char* end = nullptr;
  double v = std::strtod(s.c_str(), &end);
  out = v;
  return *end == '\0' && std::isfinite(v);
}

} // namespace

CLI::Validator* findValidator(CLI::Option* option, const std::string& name) {
  try {
    return option->get_validator(name);
  } catch (const CLI::OptionNotFound&) {
    return nullptr;
  }
}

std::optional<NumberRange> numberRange(CLI::Option* option) {
  for (const char* name : {"in-range", "in-range-int"}) {
    CLI::Validator* v = findValidator(option, name);
    if (!v) continue;
    // The description is "[lo, hi]", written by numberValidator.
    std::string d = v->get_description();
    long double lo = 0, hi = 0;
    if (std::sscanf(d.c_str(), "[%Lf, %Lf]", &lo, &hi) != 2) return std::nullopt;
    return NumberRange{lo, hi, v->get_name() == "in-range-int"};
  }
  return std::nullopt;
}

namespace detail {

CLI::Validator numberValidator(NumberRange range) {
  std::string interval =
      fmt::format("[{}, {}]", show(range.lo, range.integer), show(range.hi, range.integer));
  std::string kind = range.integer ? "an integer" : "a number";
  return CLI::Validator(
      [range, interval, kind](std::string& text) -> std::string {
        long double v = 0;
        bool ok = range.integer ? parseInteger(text, v) : parseReal(text, v);
        if (!ok)
          return fmt::format("'{}' is not {} (expected {} in {})", text, kind, kind, interval);
        long double lo = range.integer ? range.lo : static_cast<double>(range.lo);
        long double hi = range.integer ? range.hi : static_cast<double>(range.hi);
        if (v < lo || v > hi)
          return fmt::format("{} is out of range: expected {} in {}", text, kind, interval);
        // CLI11 converts integers with base 0 (010 is octal 8): hand it the plain decimal.
        if (range.integer) {
          bool negative = text[0] == '-';
          size_t first = text.find_first_not_of('0', negative ? 1 : 0);
          std::string digits = first == std::string::npos ? "0" : text.substr(first);
          text = (negative && digits != "0" ? "-" : "") + digits;
        }
        return {};
      },
      interval, range.integer ? "in-range-int" : "in-range");
}

} // namespace detail

CLI::Option* addChoice(CLI::App& app, const std::string& name, std::string& value,
                       const std::string& help, const std::vector<std::string>& choices) {
  std::string list = fmt::format("{}", fmt::join(choices, ", "));
  return app.add_option(name, value, help)
      ->capture_default_str()
      ->check(CLI::Validator(
          [choices, list](std::string& text) -> std::string {
            for (const auto& c : choices)
              if (c == text) return {};
            return fmt::format("unknown value '{}' (expected one of: {})", text, list);
          },
          "{" + list + "}", "choice"));
}

CLI::Option* addSeeds(CLI::App& app, const std::string& name, std::string& value,
                      const std::string& help) {
  return app.add_option(name, value, help)
      ->capture_default_str()
      ->check(CLI::Validator(
          [name](std::string& text) -> std::string {
            try {
              sim::parseSeeds(text, name);
            } catch (const std::exception& e) {
              std::string m = e.what();
              // The flag name is prefixed by CLI11 already; keep the reason only.
              auto colon = m.find(": ");
              return colon == std::string::npos ? m : m.substr(colon + 2);
            }
            return {};
          },
          "A..B", "seeds"));
}

std::vector<std::string> envChoices() {
  return sim::envNames();
}

std::string outputPathProblem(const std::string& path, bool isDirectory) {
  namespace fs = std::filesystem;
  if (path.empty()) return "an empty path";
  std::error_code ec;
  fs::path p(path);
  if (isDirectory && fs::exists(p, ec)) {
    if (!fs::is_directory(p, ec)) return fmt::format("'{}' exists and is not a directory", path);
    if (::access(path.c_str(), W_OK) != 0) return fmt::format("'{}' is not writable", path);
    return {};
  }
  if (!isDirectory && fs::is_directory(p, ec))
    return fmt::format("'{}' is a directory, not a file", path);
  // The nearest existing ancestor must be a writable directory (a command creates the rest
  // only for directories; a file's parent must exist).
  fs::path parent = p.parent_path();
  if (parent.empty()) parent = ".";
  if (!isDirectory) {
    if (!fs::exists(parent, ec))
      return fmt::format("the directory '{}' does not exist", parent.string());
  } else {
    while (!parent.empty() && !fs::exists(parent, ec))
      parent = parent.parent_path();
    if (parent.empty()) parent = ".";
  }
  if (!fs::is_directory(parent, ec)) return fmt::format("'{}' is not a directory", parent.string());
  if (::access(parent.c_str(), W_OK) != 0)
    return fmt::format("the directory '{}' is not writable", parent.string());
  return {};
}

CLI::Option* addOutputPath(CLI::App& app, const std::string& name, std::string& value,
                           const std::string& help, bool isDirectory) {
  return app.add_option(name, value, help)
      ->check(CLI::Validator([isDirectory](std::string& text)
                                 -> std::string { return outputPathProblem(text, isDirectory); },
                             isDirectory ? "DIR" : "FILE", "output-path"));
}

} // namespace shiftlaw::tools
