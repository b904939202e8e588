// libFuzzer target: arbitrary bytes through one dialect's frontend, sema and the whole
// compiler. Any crash, hang, sanitizer report or escaping exception other than UserError is a
// bug. The dialect is chosen at build time (SHIFTLAW_FUZZ_DIALECT).
#include "compiler/driver/compile.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 8192) return 0; // large inputs only slow the search down
  std::string text(reinterpret_cast<const char*>(data), size);
  shiftlaw::CompileOptions o;
  o.frontend.dialect = shiftlaw::Dialect::SHIFTLAW_FUZZ_DIALECT;
  if (o.frontend.dialect != shiftlaw::Dialect::Native) {
    o.frontend.inputs = "x=[-3.1,0.5],y=[-2.7,2.9],z=[-3.8,3.8],x0=[-1,1],x1=[-1,1],x2=[-8,8]";
    o.frontend.outputs = "u0=[-2,2],u1=[-1,1]";
  }
  try {
    shiftlaw::compileLawText("fuzz.law", text, o);
  } catch (const shiftlaw::UserError&) {
    // Rejecting bad input with a diagnostic is the correct outcome.
  }
  return 0;
}
