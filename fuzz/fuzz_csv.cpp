// libFuzzer target: arbitrary bytes through the distiller's CSV reader and its column checks.
// A UserError is the expected rejection; anything else (another exception, a sanitizer
// report, a hang) is a bug, and so is a Dataset that breaks the reader's guarantees.
#include "trainer/sindy/columns.h"
#include "trainer/sindy/dataset.h"

#include <cstdlib>
#include <set>
#include <string>

using namespace shiftlaw;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 16384) return 0; // large inputs only slow the search down
  std::string text(reinterpret_cast<const char*>(data), size);
  sindy::Dataset d;
  try {
    d = sindy::parseCsv(SourceFile("fuzz.csv", text));
  } catch (const UserError&) {
    return 0;
  }
  // dataset.h's guarantees.
  std::set<std::string> names(d.columns.begin(), d.columns.end());
  if (d.columns.empty() || names.size() != d.columns.size() || names.count("") ||
      d.values.rows() < 1 || d.values.cols() != static_cast<long>(d.columns.size()) ||
      !d.values.allFinite())
    std::abort();
  // The column checks on the data's own names: the last column as the target, the others
  // as inputs, with no env and with each env.
  std::vector<std::string> inputs(d.columns.begin(), d.columns.end() - 1),
      targets{d.columns.back()};
  for (int env = -1; env < 4; ++env) {
    try {
      sindy::checkColumns(d, "fuzz.csv", inputs, targets,
                          env < 0 ? std::nullopt
                                  : std::optional<sim::EnvId>(static_cast<sim::EnvId>(env)));
    } catch (const UserError&) {
    }
  }
  return 0;
}
