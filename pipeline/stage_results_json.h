// Reading and writing the stage files' JSON (pipeline/stage_results*.cpp only): a key's value,
// an optional number, and null for a missing one.
#pragma once

#include "pipeline/stage_results.h"

namespace shiftlaw::pipeline::result_json {

/// The value of `key`, which must be there.
template <typename T> T at(const Json& j, const char* key) {
  return j.at(key).get<T>();
}

/// The value of `key`, or `fallback` when it is missing or null.
template <typename T> T valueOr(const Json& j, const char* key, T fallback) {
  auto it = j.find(key);
  return it == j.end() || it->is_null() ? fallback : it->template get<T>();
}

/// The number at `key`; none when it is missing, null or not a number.
inline Number number(const Json& j, const char* key) {
  auto it = j.find(key);
  return it != j.end() && it->is_number() ? Number(it->get<double>()) : std::nullopt;
}

/// The count at `key`; none when it is missing or null.
inline Count count(const Json& j, const char* key) {
  auto it = j.find(key);
  return it != j.end() && it->is_number() ? Count(it->get<long>()) : std::nullopt;
}

inline Json numberJson(Number v) {
  return v ? Json(*v) : Json();
}

inline Json countJson(Count v) {
  return v ? Json(*v) : Json();
}

} // namespace shiftlaw::pipeline::result_json
