// Diagnostics: source files, locations, and user errors.
//
// A UserError is the only way the compiler reports a problem with its input. It carries a
// stable code (e.g. "E-unknown-name"), a file:line:col location, the source line and a caret,
// in Verilator's style. Internal invariant violations use internalAssert() instead and are
// never shown as user diagnostics.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace shiftlaw {

/// A 1-based line and column; line 0 means "no location" (e.g. a command-line option).
struct SourceLoc {
  uint32_t line = 0;
  uint32_t col = 0;
};

/// A whole input file held in memory, with a line index for diagnostics.
class SourceFile {
public:
  SourceFile(std::string path, std::string text);
  /// Reads a file; throws UserError (E-io) when it cannot be read.
  static SourceFile load(const std::string& path);

  const std::string& path() const { return path_; }
  const std::string& text() const { return text_; }
  /// The text of 1-based line `line`, without its newline.
  std::string_view line(uint32_t line) const;
  /// The location of byte offset `offset`.
  SourceLoc locate(size_t offset) const;

private:
  std::string path_;
  std::string text_;
  std::vector<size_t> lineStarts_;
};

/// The whole content of a file; throws UserError (E-io) naming it when it cannot be read.
std::string readFile(const std::string& path);
inline std::string readFile(const std::filesystem::path& path) {
  return readFile(path.string());
}

/// A problem with the user's input or command line. what() is the fully formatted message.
class UserError : public std::runtime_error {
public:
  UserError(std::string code, std::string formatted)
      : std::runtime_error(std::move(formatted)), code_(std::move(code)) {}
  const std::string& code() const { return code_; }

private:
  std::string code_;
};

/// Formats "file:line:col: error: message [code]" plus the source line and a caret.
std::string formatDiagnostic(const SourceFile* file, SourceLoc loc, std::string_view code,
                             std::string_view message);

/// The same as a warning ("file:line:col: warning: message [W-...]"): the input is legal but
/// probably not what was meant.
std::string formatWarning(const SourceFile* file, SourceLoc loc, std::string_view code,
                          std::string_view message);

/// Throws a UserError located in `file` (which may be null for command-line problems).
[[noreturn]] void userError(const SourceFile* file, SourceLoc loc, std::string_view code,
                            std::string_view message);

/// A broken compiler invariant: a bug in shiftlaw, never the user's fault.
class InternalError : public std::logic_error {
public:
  using std::logic_error::logic_error;
};

[[noreturn]] void internalError(std::string_view message, const char* file, int line);

#define SHIFTLAW_ASSERT(cond, msg)                                                                 \
  do {                                                                                             \
    if (!(cond)) ::shiftlaw::internalError(msg, __FILE__, __LINE__);                               \
  } while (0)

} // namespace shiftlaw
