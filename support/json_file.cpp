#include "support/json_file.h"

#include <fmt/format.h>

#include <algorithm>

namespace shiftlaw {

nlohmann::json parseJsonFile(const SourceFile& file) {
  try {
    return nlohmann::json::parse(file.text());
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte counts the bytes read, so the offending one is e.byte - 1.
    size_t at = std::min(e.byte > 0 ? e.byte - 1 : 0, file.text().size());
    std::string what = e.what();
    size_t colon = what.find(": ");
    userError(&file, file.locate(at), "E-format",
              "invalid JSON: " + (colon == std::string::npos ? what : what.substr(colon + 2)));
  } catch (const nlohmann::json::exception& e) {
    userError(&file, {}, "E-format", fmt::format("invalid JSON: {}", e.what()));
  }
}

} // namespace shiftlaw
