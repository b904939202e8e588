// The rollout CSV, the distiller's data: one row per control step, columns
//   episode, step, <observations>, norm_<observations>, <actions>
// (observation and action names from registry.h; norm_ is the teacher's normalised input).
// shiftlaw rollout writes it; DAgger (trainer/sindy/dagger.cpp) adds rows to a data set read
// from it. The layout is defined here only.
#pragma once

#include "sim/plants/registry.h"

#include <cstdint>
#include <string>
#include <vector>

namespace shiftlaw::sim {

/// One control step as the teacher saw it.
struct RolloutStep {
  double episode = 0; ///< the episode's id (rollout: its reset seed)
  int step = 0;
  std::vector<float> observation, normalized; ///< raw and normalised, one per observation
  std::vector<double> action;                 ///< the teacher's action
};

class RolloutCsv {
public:
  explicit RolloutCsv(EnvId env);
  /// The columns, in the file's order.
  const std::vector<std::string>& columns() const { return columns_; }
  /// The header line (with its newline).
  std::string header() const;
  /// One step as a line: integer ids, the shortest text that reads back to each value.
  std::string line(const RolloutStep& step) const;
  /// The step's values for a data set's `columns` (a rollout CSV's, possibly reordered or a
  /// subset): each column of the layout takes its value, any other column 0.
  std::vector<double> values(const std::vector<std::string>& columns,
                             const RolloutStep& step) const;

private:
  std::vector<std::string> obs_, act_, columns_;
};

} // namespace shiftlaw::sim
