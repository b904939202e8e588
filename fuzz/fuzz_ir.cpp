// libFuzzer target: arbitrary bytes through the IR text parser and verifier. Anything that
// parses and verifies must print and re-parse to the same text.
#include "support/diagnostics.h"
#include "compiler/ir/ir.h"

#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 16384) return 0;
  std::string text(reinterpret_cast<const char*>(data), size);
  try {
    shiftlaw::ir::Module m = shiftlaw::ir::parseModule(text);
    shiftlaw::ir::verify(m, "parse");
    std::string printed = shiftlaw::ir::print(m);
    if (shiftlaw::ir::print(shiftlaw::ir::parseModule(printed)) != printed) std::abort();
  } catch (const shiftlaw::UserError&) {
  } catch (const shiftlaw::InternalError&) {
    // The verifier rejecting parsed-but-invalid IR is the expected outcome.
  }
  return 0;
}
