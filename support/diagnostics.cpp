#include "support/diagnostics.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace shiftlaw {

SourceFile::SourceFile(std::string path, std::string text)
    : path_(std::move(path)), text_(std::move(text)) {
  lineStarts_.push_back(0);
  for (size_t i = 0; i < text_.size(); ++i)
    if (text_[i] == '\n') lineStarts_.push_back(i + 1);
}

std::string readFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    userError(nullptr, {}, "E-io", fmt::format("'{}' is a directory, not a file", path));
  if (!std::filesystem::exists(path, ec))
    userError(nullptr, {}, "E-io", fmt::format("cannot read '{}': no such file", path));
  std::ifstream in(path, std::ios::binary);
  if (!in)
    userError(nullptr, {}, "E-io", fmt::format("cannot read '{}': {}", path, std::strerror(errno)));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

SourceFile SourceFile::load(const std::string& path) {
  return SourceFile(path, readFile(path));
}

std::string_view SourceFile::line(uint32_t line) const {
  if (line == 0 || line > lineStarts_.size()) return {};
  size_t begin = lineStarts_[line - 1];
  size_t end = text_.find('\n', begin);
  if (end == std::string::npos) end = text_.size();
  if (end > begin && text_[end - 1] == '\r') --end;
  return std::string_view(text_).substr(begin, end - begin);
}

SourceLoc SourceFile::locate(size_t offset) const {
  auto it = std::upper_bound(lineStarts_.begin(), lineStarts_.end(), offset);
  size_t lineIndex = static_cast<size_t>(it - lineStarts_.begin()) - 1;
  return {static_cast<uint32_t>(lineIndex + 1),
          static_cast<uint32_t>(offset - lineStarts_[lineIndex] + 1)};
}

namespace {

std::string formatAs(std::string_view severity, const SourceFile* file, SourceLoc loc,
                     std::string_view code, std::string_view message) {
  std::string out;
  if (file && loc.line > 0)
    out = fmt::format("{}:{}:{}: {}: {} [{}]", file->path(), loc.line, loc.col, severity, message,
                      code);
  else if (file)
    out = fmt::format("{}: {}: {} [{}]", file->path(), severity, message, code);
  else
    out = fmt::format("{}: {} [{}]", severity, message, code);
  if (file && loc.line > 0) {
    std::string_view text = file->line(loc.line);
    // Long or binary lines are clipped so a diagnostic stays readable.
    constexpr size_t kMaxShown = 160;
    size_t col = loc.col > 0 ? loc.col - 1 : 0;
    size_t begin = col > kMaxShown / 2 ? col - kMaxShown / 2 : 0;
    std::string shown;
    for (size_t i = begin; i < text.size() && i < begin + kMaxShown; ++i) {
      char ch = text[i];
      shown += (ch == '\t' || (ch >= 32 && ch < 127)) ? ch : '?';
    }
    std::string caret(col - begin, ' ');
    for (size_t i = 0; i < caret.size() && begin + i < text.size(); ++i)
      if (text[begin + i] == '\t') caret[i] = '\t';
    out += fmt::format("\n {} | {}\n {} | {}^", loc.line, shown,
                       std::string(std::to_string(loc.line).size(), ' '), caret);
  }
  return out;
}

} // namespace

std::string formatDiagnostic(const SourceFile* file, SourceLoc loc, std::string_view code,
                             std::string_view message) {
  return formatAs("error", file, loc, code, message);
}

std::string formatWarning(const SourceFile* file, SourceLoc loc, std::string_view code,
                          std::string_view message) {
  return formatAs("warning", file, loc, code, message);
}

void userError(const SourceFile* file, SourceLoc loc, std::string_view code,
               std::string_view message) {
  throw UserError(std::string(code), formatDiagnostic(file, loc, code, message));
}

void internalError(std::string_view message, const char* file, int line) {
  throw InternalError(fmt::format("internal error at {}:{}: {}", file, line, message));
}

} // namespace shiftlaw
