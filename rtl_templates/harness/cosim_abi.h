// The C ABI both cosim front ends share (sim/rtl/rtl_model.cpp's RtlLibrary::Api): create, destroy,
// latency and VCD, written once for whichever design type the front end names as CosimDesign
// before including this. Each front end adds its own sl_run (and the SPI one its transaction
// calls). Built with -DVM_TRACE=1 when a VCD may be asked for.
#pragma once

extern "C" {

void* sl_create() {
  return new CosimDesign;
}

void sl_destroy(void* design) {
  delete static_cast<CosimDesign*>(design);
}

int sl_latency() {
  return ports::kLatency;
}

/// 0, or -1 when the library was built without tracing.
int sl_open_vcd(void* design, const char* path) {
#if VM_TRACE
  static_cast<CosimDesign*>(design)->openVcd(path);
  return 0;
#else
  (void)design;
  (void)path;
  return -1;
#endif
}

} // extern "C"
