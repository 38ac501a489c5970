// zstd on the raw fp32 frames: the lossless baseline a developer gets for free.
#include "peers.h"
#include "zstd_util.h"

#include <cstring>

namespace coddyac::bench {

Result<CodecRun> run_zstd_raw(const BenchInput& input, int level) {
  CodecRun run;
  run.codec = "zstd raw fp32";
  run.settings = "level " + std::to_string(level);
  run.lossless = true;
  std::span<const uint8_t> raw(reinterpret_cast<const uint8_t*>(input.positions.data()), input.positions.size() * 4);
  std::vector<uint8_t> stream;
  {
    Stopwatch watch;
    stream = zstd_compress(raw, level);
    run.encode_seconds = watch.seconds();
  }
  if (stream.empty() && !raw.empty()) return make_error(ErrorCode::internal, "zstd compression failed");
  const char* method = "";
  run.connectivity_bytes = index_buffer_bytes(input.triangles, input.vertex_count, &method);
  run.bytes = stream.size() + run.connectivity_bytes;
  std::vector<float> decoded;
  {
    Stopwatch watch;
    auto bytes = zstd_decompress(stream, raw.size());
    if (!bytes) return bytes.error();
    decoded.resize(input.positions.size());
    std::memcpy(decoded.data(), bytes->data(), bytes->size());
    run.decode_seconds = watch.seconds();
  }
  ErrorMeasure error = measure_error(input, decoded);
  run.kg_error_percent = error.kg_error_percent;
  run.max_error = error.max_error;
  run.note = std::string("index buffer once: ") + method;
  return run;
}

}  // namespace coddyac::bench
