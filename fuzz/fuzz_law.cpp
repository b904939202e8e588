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
    // w and x3 are wide: a function of them spans many periods (issue 32).
    o.frontend.inputs = "x=[-3.1,0.5],y=[-2.7,2.9],z=[-3.8,3.8],w=[-100,100],x0=[-1,1],x1=[-1,1],"
                        "x2=[-8,8],x3=[-20,20]";
    // Naming an output the text has no equation for is an error, so name u1 only where the text
    // has one: otherwise every one-output input would stop there, before the compiler.
    bool second = text.find("(u1)") != std::string::npos || text.find("Eq 1") != std::string::npos;
    o.frontend.outputs = second ? "u0=[-2,2],u1=[-1,1]" : "u0=[-2,2]";
  }
  try {
    shiftlaw::compileLawText("fuzz.law", text, o);
  } catch (const shiftlaw::UserError&) {
    // Rejecting bad input with a diagnostic is the correct outcome.
  }
  return 0;
}
