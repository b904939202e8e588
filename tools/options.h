// Flag helpers that every subcommand uses, so that each class of bad value is rejected in one
// place and at parse time, before any work: a number outside its range (or negative for a
// count: CLI11 alone wraps "-5" into 2^64 - 5), an unknown choice, a malformed seed range, an
// output path that cannot be written.
#pragma once

#include <CLI/CLI.hpp>

#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace shiftlaw::tools {

/// The range a numeric flag accepts, as addNumber declared it (tests read it back).
struct NumberRange {
  long double lo, hi;
  bool integer;
};

/// The range of a flag added by addNumber (read from its validator), or nothing.
std::optional<NumberRange> numberRange(CLI::Option* option);

/// The validator of `option` called `name` (addNumber: in-range / in-range-int, addChoice:
/// choice, addSeeds: seeds, addOutputPath: output-path), or null.
CLI::Validator* findValidator(CLI::Option* option, const std::string& name);

/// Largest seed a flag accepts: seeds are written in decimal with at most 12 digits.
inline constexpr uint64_t kMaxSeed = 999'999'999'999ull;

namespace detail {
CLI::Validator numberValidator(NumberRange range);
template <class T> struct Unwrap { using type = T; };
template <class T> struct Unwrap<std::optional<T>> { using type = T; };
} // namespace detail

/// A numeric flag (T, or std::optional<T> for "not given") that accepts only decimal numbers
/// in [lo, hi]: no sign on an unsigned flag, no octal or hex, no NaN or infinity.
template <class V>
CLI::Option* addNumber(CLI::App& app, const std::string& name, V& value, const std::string& help,
                       typename detail::Unwrap<V>::type lo, typename detail::Unwrap<V>::type hi) {
  using T = typename detail::Unwrap<V>::type;
  static_assert(std::is_arithmetic_v<T>);
  NumberRange range{static_cast<long double>(lo), static_cast<long double>(hi),
                    std::is_integral_v<T>};
  CLI::Option* option =
      app.add_option(name, value, help)->transform(detail::numberValidator(range));
  if constexpr (!std::is_same_v<V, std::optional<T>>) option->capture_default_str();
  return option;
}

/// A flag that takes one of `choices` (the message lists them).
CLI::Option* addChoice(CLI::App& app, const std::string& name, std::string& value,
                       const std::string& help, const std::vector<std::string>& choices);

/// A seed range "A..B" or "A" (sim::parseSeeds), checked at parse time.
CLI::Option* addSeeds(CLI::App& app, const std::string& name, std::string& value,
                      const std::string& help);

/// A file this command will write: its directory must exist and be writable, checked at parse
/// time so that a long run cannot fail at its end. `isDirectory`: the flag names a directory
/// that the command creates (its parent must be writable) or fills.
CLI::Option* addOutputPath(CLI::App& app, const std::string& name, std::string& value,
                           const std::string& help, bool isDirectory = false);

/// The names --env accepts (sim). --target's are compiler/targets' targetNames().
std::vector<std::string> envChoices();

/// Checks that `path` can be written (see addOutputPath); the empty string if it can, else why
/// not. For library callers and for flags whose value is known only later.
std::string outputPathProblem(const std::string& path, bool isDirectory);

} // namespace shiftlaw::tools
