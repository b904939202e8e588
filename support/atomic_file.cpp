#include "support/atomic_file.h"

#include "support/diagnostics.h"
#include "support/cancellation.h"

#include <fmt/format.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace shiftlaw {

void writeFileAtomic(const std::string& path, const std::string& text) {
  std::string tmp = fmt::format("{}.tmp-{}", path, ::getpid());
  TemporaryPath guard(tmp);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      userError(nullptr, {}, "E-io",
                fmt::format("cannot write '{}': {}", path, std::strerror(errno)));
    out << text;
    out.flush();
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      userError(nullptr, {}, "E-io", fmt::format("cannot write '{}'", path));
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    userError(nullptr, {}, "E-io", fmt::format("cannot write '{}': {}", path, ec.message()));
  }
}

} // namespace shiftlaw
