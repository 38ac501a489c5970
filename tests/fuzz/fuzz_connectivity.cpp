// Fuzz target: decode_connectivity on raw bytes (see fuzz_harness.h).
#include "fuzz_harness.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  (void)coddyac::fuzz::run_connectivity_input(data, size);
  return 0;
}
