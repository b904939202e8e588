// Which of the data's columns a distill may use. distill() checks them, and so does a search
// once before its grid (else every candidate would fail alike).
//
// Errors (E-usage): no inputs or no targets; a name missing from the data; a name given twice;
// a target that is also an input; with an env, an input that is not one of its observations
// (raw or norm_) or a target that is not one of its actions (the first such column is named).
#pragma once

#include "sim/plants/registry.h"
#include "trainer/sindy/dataset.h"

#include <optional>
#include <string>
#include <vector>

namespace shiftlaw::sindy {

/// Throws UserError on the first problem; `dataName` names the data in messages.
void checkColumns(const Dataset& data, const std::string& dataName,
                  const std::vector<std::string>& inputs, const std::vector<std::string>& targets,
                  std::optional<sim::EnvId> env);

} // namespace shiftlaw::sindy
