// The cosim front end of the harness: the design behind a small C ABI, built into a shared
// library that sim/rtl_model.cpp loads with dlopen and drives once per control step (or once
// per lockstep batch of episodes). Built with -DVM_TRACE=1 when a VCD may be asked for.
#include "harness.h"

extern "C" {

void* sl_create() {
  return new harness::Design;
}

void sl_destroy(void* design) {
  delete static_cast<harness::Design*>(design);
}

int sl_latency() {
  return ports::kLatency;
}

/// 0, or -1 when the library was built without tracing.
int sl_open_vcd(void* design, const char* path) {
#if VM_TRACE
  static_cast<harness::Design*>(design)->openVcd(path);
  return 0;
#else
  (void)design;
  (void)path;
  return -1;
#endif
}

/// Streams n vectors back to back; 0, or 1 when a result's timing was wrong.
int sl_run(void* design, const int64_t* in, int64_t* out, int n, uint64_t* cycles) {
  auto* d = static_cast<harness::Design*>(design);
  return d->stream(in, out, static_cast<uint64_t>(n), false, cycles).empty() ? 0 : 1;
}

} // extern "C"
