// Writing files so that a reader never sees a partial one: a temporary file in the same
// directory, then rename(2). An interrupted process leaves no temporary behind
// (support/cancellation.h).
#pragma once

#include <string>

namespace shiftlaw {

/// Writes `text` to `path` atomically; a UserError (E-io) naming the path if it cannot.
void writeFileAtomic(const std::string& path, const std::string& text);

} // namespace shiftlaw
