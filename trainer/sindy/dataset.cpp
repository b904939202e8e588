#include "trainer/sindy/dataset.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string_view>
#include <unordered_map>

namespace shiftlaw::sindy {

namespace {

/// One line at a time, without its newline (nor a CR before it), with its 1-based number.
class Lines {
public:
  explicit Lines(std::string_view text) : text_(text) {}
  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    size_t end = std::min(text_.find('\n', pos_), text_.size());
    line = text_.substr(pos_, end - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = end + 1;
    ++number_;
    return true;
  }
  uint32_t number() const { return number_; }

private:
  std::string_view text_;
  size_t pos_ = 0;
  uint32_t number_ = 0;
};

/// Calls f(cell, 1-based column of its first byte) for each comma-separated cell.
template <typename F> void forEachCell(std::string_view line, F&& f) {
  size_t start = 0;
  while (true) {
    size_t end = line.find(',', start);
    f(line.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start),
      static_cast<uint32_t>(start + 1));
    if (end == std::string_view::npos) return;
    start = end + 1;
  }
}

/// A cell as a diagnostic shows it: printable, and clipped when long.
std::string shown(std::string_view cell) {
  constexpr size_t kMax = 40;
  std::string out;
  for (size_t i = 0; i < cell.size() && i < kMax; ++i)
    out += cell[i] >= 32 && cell[i] < 127 ? cell[i] : '?';
  return cell.size() > kMax ? out + "..." : out;
}

} // namespace

long Dataset::column(const std::string& name) const {
  auto it = std::find(columns.begin(), columns.end(), name);
  return it == columns.end() ? -1 : static_cast<long>(it - columns.begin());
}

Dataset parseCsv(const SourceFile& file) {
  Lines lines(file.text());
  std::string_view line;
  if (!lines.next(line)) userError(&file, {1, 1}, "E-data", "empty CSV (expected a header)");
  if (line.empty())
    userError(&file, {1, 1}, "E-data", "the header line is empty (expected column names)");
  Dataset d;
  std::unordered_map<std::string_view, uint32_t> seen; // name -> its column, in one pass
  forEachCell(line, [&](std::string_view name, uint32_t col) {
    if (name.empty()) userError(&file, {1, col}, "E-data", "empty column name");
    auto [it, fresh] = seen.emplace(name, col);
    if (!fresh)
      userError(&file, {1, col}, "E-data",
                fmt::format("duplicate column '{}' (first at 1:{})", shown(name), it->second));
    d.columns.emplace_back(name);
  });
  const size_t width = d.columns.size();
  std::vector<double> cells;
  while (lines.next(line)) {
    if (line.empty()) continue;
    size_t count = 0;
    uint32_t extraCol = 0; // the first cell past the header's width
    forEachCell(line, [&](std::string_view cell, uint32_t col) {
      if (++count > width) {
        if (extraCol == 0) extraCol = col;
        return;
      }
      // strtod needs a terminator; the whole cell must be the number (no embedded NUL).
      std::string text(cell);
      char* stop = nullptr;
      double v = std::strtod(text.c_str(), &stop);
      if (text.empty() || stop != text.c_str() + text.size() || !std::isfinite(v))
        userError(&file, {lines.number(), col}, "E-data",
                  fmt::format("'{}' is not a finite number", shown(text)));
      cells.push_back(v);
    });
    if (count != width)
      userError(&file,
                {lines.number(), count > width ? extraCol : static_cast<uint32_t>(line.size() + 1)},
                "E-data", fmt::format("{} cells, the header has {}", count, width));
  }
  long rows = static_cast<long>(cells.size() / width);
  if (rows == 0) userError(&file, {1, 1}, "E-data", "no data rows");
  d.values = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      cells.data(), rows, static_cast<long>(width));
  return d;
}

Dataset readCsv(const std::string& path) {
  return parseCsv(SourceFile::load(path));
}

} // namespace shiftlaw::sindy
