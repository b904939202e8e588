#include "trainer/sindy/columns.h"

#include "support/diagnostics.h"

#include <fmt/format.h>

#include <algorithm>

namespace shiftlaw::sindy {

namespace {

bool contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

} // namespace

void checkColumns(const Dataset& data, const std::string& dataName,
                  const std::vector<std::string>& inputs, const std::vector<std::string>& targets,
                  std::optional<sim::EnvId> env) {
  auto present = [&](const std::vector<std::string>& names, const char* flag) {
    if (names.empty()) userError(nullptr, {}, "E-usage", fmt::format("distill: no {} given", flag));
    for (size_t i = 0; i < names.size(); ++i) {
      if (data.column(names[i]) < 0)
        userError(nullptr, {}, "E-usage",
                  fmt::format("distill: {} has no column '{}' (columns: {})", dataName, names[i],
                              fmt::join(data.columns, ", ")));
      if (std::find(names.begin(), names.begin() + static_cast<long>(i), names[i]) !=
          names.begin() + static_cast<long>(i))
        userError(nullptr, {}, "E-usage",
                  fmt::format("distill: {} names '{}' twice", flag, names[i]));
    }
  };
  present(inputs, "--inputs");
  present(targets, "--targets");
  for (const std::string& t : targets)
    if (contains(inputs, t))
      userError(nullptr, {}, "E-usage",
                fmt::format("distill: '{}' is both an input and a target (a law cannot read its "
                            "own output)",
                            t));
  if (!env) return;
  // The law's ranges and the closed loop come from the env: its columns must be the env's.
  std::vector<std::string> obs = sim::observationNames(*env), act = sim::actionNames(*env);
  for (const std::string& in : inputs)
    if (!contains(obs, in) && !(in.rfind("norm_", 0) == 0 && contains(obs, in.substr(5))))
      userError(nullptr, {}, "E-usage",
                fmt::format("distill: input '{}' is not a {} observation (--env {} observes {}, "
                            "raw or as norm_NAME)",
                            in, sim::envName(*env), sim::envName(*env), fmt::join(obs, ", ")));
  for (const std::string& t : targets)
    if (!contains(act, t))
      userError(nullptr, {}, "E-usage",
                fmt::format("distill: target '{}' is not a {} action (--env {} acts with {})", t,
                            sim::envName(*env), sim::envName(*env), fmt::join(act, ", ")));
}

} // namespace shiftlaw::sindy
