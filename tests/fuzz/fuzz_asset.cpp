// Fuzz target: a whole .cmp from memory, as a game loads a downloaded or modded file (see
// fuzz_harness.h: open, decode everything, reconstruct frames; checksums recomputed first).
#include "fuzz_harness.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  (void)coddyac::fuzz::run_asset_input(data, size);
  return 0;
}
