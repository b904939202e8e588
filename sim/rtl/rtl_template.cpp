#include "sim/rtl/rtl_template.h"

#include "support/diagnostics.h"

#include <fmt/format.h>

#include <set>

namespace shiftlaw::sim {

namespace {

using detail::kNumRtlTemplates;
using detail::kRtlTemplates;

bool isNameChar(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

/// The length of the NAME in a "{{NAME}}" at text[at], or 0 if none starts there.
size_t placeholderAt(std::string_view text, size_t at) {
  if (text.substr(at, 2) != "{{") return 0;
  size_t end = at + 2;
  while (end < text.size() && isNameChar(text[end]))
    ++end;
  if (end == at + 2 || text.substr(end, 2) != "}}") return 0;
  return end - at - 2;
}

} // namespace

std::string_view rtlTemplate(std::string_view name) {
  for (size_t i = 0; i < kNumRtlTemplates; ++i)
    if (name == kRtlTemplates[i].name)
      return {reinterpret_cast<const char*>(kRtlTemplates[i].bytes), kRtlTemplates[i].size};
  internalError(fmt::format("no template rtl_templates/{} is embedded", name), __FILE__, __LINE__);
}

std::vector<std::string> rtlTemplateNames() {
  std::set<std::string> names;
  for (size_t i = 0; i < kNumRtlTemplates; ++i)
    names.insert(kRtlTemplates[i].name);
  return {names.begin(), names.end()};
}

std::string fillPlaceholders(std::string_view name, std::string_view text,
                             const TemplateValues& values) {
  std::string out;
  std::set<std::string> used;
  for (size_t at = 0; at < text.size();) {
    size_t length = placeholderAt(text, at);
    if (length == 0) {
      out += text[at++];
      continue;
    }
    std::string key(text.substr(at + 2, length));
    auto value = values.find(key);
    if (value == values.end())
      internalError(fmt::format("rtl_templates/{}: no value for {{{{{}}}}}", name, key), __FILE__,
                    __LINE__);
    out += value->second;
    used.insert(key);
    at += length + 4;
  }
  for (const auto& [key, value] : values)
    if (!used.count(key))
      internalError(fmt::format("rtl_templates/{} has no placeholder {{{{{}}}}}", name, key),
                    __FILE__, __LINE__);
  return out;
}

std::string instantiate(std::string_view name, const TemplateValues& values) {
  return fillPlaceholders(name, rtlTemplate(name), values);
}

} // namespace shiftlaw::sim
