#include "zstd_util.h"

#include <zstd.h>

#include <string>

#ifdef CODDYAC_HAVE_MESHOPT
#include <meshoptimizer.h>
#endif

namespace coddyac::bench {

std::vector<uint8_t> zstd_compress(std::span<const uint8_t> data, int level) {
  std::vector<uint8_t> out(ZSTD_compressBound(data.size()));
  size_t size = ZSTD_compress(out.data(), out.size(), data.data(), data.size(), level);
  out.resize(ZSTD_isError(size) ? 0 : size);
  return out;
}

Result<std::vector<uint8_t>> zstd_decompress(std::span<const uint8_t> stream, size_t size) {
  std::vector<uint8_t> out(size);
  size_t got = ZSTD_decompress(out.data(), out.size(), stream.data(), stream.size());
  if (ZSTD_isError(got) || got != size) {
    return make_error(ErrorCode::corrupt, std::string("zstd: ") + (ZSTD_isError(got) ? ZSTD_getErrorName(got) : "short"));
  }
  return out;
}

uint64_t index_buffer_bytes(std::span<const uint32_t> triangles, uint32_t vertex_count, const char** method) {
#ifdef CODDYAC_HAVE_MESHOPT
  std::vector<uint8_t> encoded(meshopt_encodeIndexBufferBound(triangles.size(), vertex_count));
  encoded.resize(meshopt_encodeIndexBuffer(encoded.data(), encoded.size(), triangles.data(), triangles.size()));
  if (method) *method = "meshopt_encodeIndexBuffer + zstd -19";
  return zstd_compress(encoded, 19).size();
#else
  (void)vertex_count;
  if (method) *method = "zstd -19 of 32-bit indices";
  return zstd_compress({reinterpret_cast<const uint8_t*>(triangles.data()), triangles.size() * 4}, 19).size();
#endif
}

}  // namespace coddyac::bench
