// Fuzz target: decode_geometry on raw bytes against the fixed connectivity of geometry_fuzz_mesh()
// (see fuzz_harness.h), encoded and decoded once.
#include <coddyac/cooker/connectivity_encoder.h>

#include "fuzz_harness.h"

namespace {

const coddyac::DecodedConnectivity& fixed_connectivity() {
  static const coddyac::DecodedConnectivity connectivity = [] {
    const coddyac::fuzz::FuzzMesh mesh = coddyac::fuzz::geometry_fuzz_mesh();
    auto bytes = coddyac::cooker::encode_connectivity(mesh.triangles, mesh.vertex_count);
    coddyac::fuzz::require(bytes.ok());
    auto decoded = coddyac::decode_connectivity(*bytes);
    coddyac::fuzz::require(decoded.ok());
    return std::move(decoded.value());
  }();
  return connectivity;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  (void)coddyac::fuzz::run_geometry_input(data, size, fixed_connectivity());
  return 0;
}
