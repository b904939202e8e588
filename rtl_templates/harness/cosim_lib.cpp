// The cosim front end of the harness: the design behind a small C ABI, built into a shared
// library that sim/rtl/rtl_model.cpp loads with dlopen and drives once per control step (or once
// per lockstep batch of episodes).
#include "harness.h"

using CosimDesign = harness::Design;
#include "cosim_abi.h"

extern "C" {

/// Streams n vectors back to back; 0, or 1 when a result's timing was wrong.
int sl_run(void* design, const int64_t* in, int64_t* out, int n, uint64_t* cycles) {
  auto* d = static_cast<harness::Design*>(design);
  return d->stream(in, out, static_cast<uint64_t>(n), false, cycles).empty() ? 0 : 1;
}

} // extern "C"
