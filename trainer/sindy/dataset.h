// The distiller's data: a CSV of named numeric columns, as `shiftlaw rollout` writes it
// (episode,step,<obs...>,norm_<obs...>,<actions...>), read whole into a matrix.
//
// Guarantees: at least one column and one row; column names are non-empty and distinct; every
// row has one cell per column; every cell is a finite double. Anything else is a UserError
// (E-data) at file:line:col. Memory is linear in the file's size.
#pragma once

#include "support/diagnostics.h"

#include <Eigen/Dense>

#include <string>
#include <vector>

namespace shiftlaw::sindy {

struct Dataset {
  std::vector<std::string> columns;
  Eigen::MatrixXd values;                     ///< rows x columns
  long column(const std::string& name) const; ///< -1 when absent
};

/// The CSV text of `file`: a header row of names, then rows of numbers (blank lines skipped,
/// CRLF accepted).
Dataset parseCsv(const SourceFile& file);
/// parseCsv of the file at `path` (E-io when it cannot be read).
Dataset readCsv(const std::string& path);

} // namespace shiftlaw::sindy
