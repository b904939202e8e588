// The one reader of a directory written by `shiftlaw compile`: verify, eval --rtl, cosim and
// synth all open designs through it, so every one of them says the same clear thing about a
// path that is missing, is not a design, or holds a damaged file (naming the file).
#pragma once

#include "runtime/law_impl.h"
#include "runtime/tape.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace shiftlaw::sim {

struct DesignFiles {
  std::filesystem::path dir;
  std::string top;
  std::string reportText; ///< report.json as written
  nlohmann::json report;
  runtime::Tape tape;       ///< model.json
  runtime::ExpandedLaw law; ///< law_impl.json: L and L_impl, exact
  int latency = 0, initiationInterval = 1;
};

/// Reads and checks a design directory; a UserError (E-io or E-design) that names the path and
/// what is wrong otherwise.
DesignFiles readDesignDir(const std::string& dir);

/// Parses a JSON file; a UserError naming the file and the position of a syntax error.
nlohmann::json readJsonFile(const std::filesystem::path& path);

} // namespace shiftlaw::sim
