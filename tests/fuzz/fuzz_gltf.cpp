// Fuzz target: import_gltf on a .gltf or .glb (see gltf_harness.h), in a private temporary folder
// (under $TMPDIR) that is removed at exit.
#include "gltf_harness.h"

#include <cstdlib>
#include <string>
#include <unistd.h>

namespace {

std::string g_folder;

void remove_folder() {
  if (!g_folder.empty()) ::rmdir(g_folder.c_str());
}

const std::string& temp_folder() {
  if (g_folder.empty()) {
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base && *base ? base : "/tmp") + "/coddyac_fuzz_gltf_XXXXXX";
    if (!::mkdtemp(pattern.data())) std::abort();
    g_folder = pattern;
    std::atexit(remove_folder);
  }
  return g_folder;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  (void)coddyac::fuzz::run_gltf_input(data, size, temp_folder());
  return 0;
}
