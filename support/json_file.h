// JSON text read as a user's input: a syntax error is a located diagnostic (file:line:col, the
// line and a caret, code E-format), never an exception from the JSON library.
#pragma once

#include "support/diagnostics.h"

#include <nlohmann/json.hpp>

namespace shiftlaw {

/// The parsed text of `file`; a UserError (E-format) at the offending byte otherwise.
nlohmann::json parseJsonFile(const SourceFile& file);

} // namespace shiftlaw
