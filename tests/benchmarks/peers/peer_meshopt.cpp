// meshoptimizer's vertex codec on quantized frames, then zstd: what glTF pipelines (gltfpack,
// EXT_meshopt_compression) do for vertex data, applied to every frame.
//
// Prepared the way such a pipeline prepares a mesh, once for all frames (free for the peer):
// triangles reordered for the vertex cache, vertices reordered for fetch (meshopt's codec relies
// on neighbouring vertices being close). Positions quantized to `bits` per axis over the bounding
// box of all frames (one grid, so that frame deltas are exact), stored as 4 x 16 bits (the codec
// wants a stride that is a multiple of 4; the 4th lane is 0). Each frame (or its difference to the
// previous frame, modulo 2^16) is one meshopt vertex buffer, format version 0; all frames, behind
// a table of their sizes, are then compressed as one zstd stream. The index buffer is added once.
#include "peers.h"
#include "zstd_util.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace coddyac::bench {

namespace {

constexpr size_t kLanes = 4;  // x, y, z, 0

struct Grid {
  float lo[3];
  double step[3];
};

Grid make_grid(const BenchInput& input, int bits) {
  Grid grid;
  float hi[3];
  for (int k = 0; k < 3; ++k) {
    grid.lo[k] = std::numeric_limits<float>::max();
    hi[k] = std::numeric_limits<float>::lowest();
  }
  for (size_t i = 0; i + 2 < input.positions.size(); i += 3) {
    for (int k = 0; k < 3; ++k) {
      grid.lo[k] = std::min(grid.lo[k], input.positions[i + k]);
      hi[k] = std::max(hi[k], input.positions[i + k]);
    }
  }
  const double levels = double((1u << bits) - 1);
  for (int k = 0; k < 3; ++k) grid.step[k] = hi[k] > grid.lo[k] ? (double(hi[k]) - grid.lo[k]) / levels : 1.0;
  return grid;
}

}  // namespace

Result<CodecRun> run_meshopt(const BenchInput& input, const MeshoptSettings& settings) {
  if (settings.quantization_bits < 1 || settings.quantization_bits > 16) {
    return make_error(ErrorCode::invalid_argument, "meshopt: quantization bits must be 1..16");
  }
  const uint32_t V = input.vertex_count, F = input.frame_count;
  CodecRun run;
  run.codec = settings.frame_deltas ? "meshopt deltas+zstd" : "meshopt+zstd";
  run.settings = std::to_string(settings.quantization_bits) + " bits, zstd " + std::to_string(settings.zstd_level);
  meshopt_encodeVertexVersion(0);

  // Preparation, once per mesh; not timed (Coddyac's mesh preparation is: this favours the peer).
  std::vector<uint32_t> indices(input.triangles.size());
  meshopt_optimizeVertexCache(indices.data(), input.triangles.data(), input.triangles.size(), V);
  std::vector<uint32_t> remap(V);  // source vertex -> coded vertex
  size_t coded_vertices = meshopt_optimizeVertexFetchRemap(remap.data(), indices.data(), indices.size(), V);
  meshopt_remapIndexBuffer(indices.data(), indices.data(), indices.size(), remap.data());
  // Vertices in no triangle get ~0u from the remap: they are appended so nothing is lost.
  for (uint32_t v = 0; v < V; ++v) {
    if (remap[v] == ~0u) remap[v] = uint32_t(coded_vertices++);
  }
  const Grid grid = make_grid(input, settings.quantization_bits);

  std::vector<uint8_t> stream;
  std::vector<uint8_t> packed;  // the table of frame sizes, then the frames
  {
    Stopwatch watch;
    packed.resize(size_t(F) * 4);
    std::vector<uint16_t> current(coded_vertices * kLanes, 0), previous(coded_vertices * kLanes, 0), coded(current.size());
    std::vector<uint8_t> frame_bytes(meshopt_encodeVertexBufferBound(coded_vertices, kLanes * 2));
    for (uint32_t f = 0; f < F; ++f) {
      const float* p = input.positions.data() + size_t(f) * V * 3;
      for (uint32_t v = 0; v < V; ++v) {
        for (int k = 0; k < 3; ++k) {
          double q = std::round((double(p[size_t(v) * 3 + k]) - grid.lo[k]) / grid.step[k]);
          current[size_t(remap[v]) * kLanes + k] = uint16_t(std::clamp(q, 0.0, 65535.0));
        }
      }
      for (size_t i = 0; i < current.size(); ++i) {
        coded[i] = settings.frame_deltas ? uint16_t(current[i] - previous[i]) : current[i];
      }
      size_t size = meshopt_encodeVertexBuffer(frame_bytes.data(), frame_bytes.size(), coded.data(), coded_vertices,
                                               kLanes * 2);
      if (size == 0) return make_error(ErrorCode::internal, "meshopt_encodeVertexBuffer failed");
      uint32_t size32 = uint32_t(size);
      std::memcpy(packed.data() + size_t(f) * 4, &size32, 4);
      packed.insert(packed.end(), frame_bytes.begin(), frame_bytes.begin() + ptrdiff_t(size));
      std::swap(previous, current);
    }
    stream = zstd_compress(packed, settings.zstd_level);
    run.encode_seconds = watch.seconds();
  }
  if (stream.empty()) return make_error(ErrorCode::internal, "zstd compression failed");
  const char* method = "";
  run.connectivity_bytes = index_buffer_bytes(indices, uint32_t(coded_vertices), &method);
  run.bytes = stream.size() + run.connectivity_bytes;

  // Decode: zstd, then each frame's vertex buffer, undo the deltas, dequantize, source order.
  std::vector<float> decoded(size_t(F) * V * 3);
  {
    Stopwatch watch;
    auto bytes = zstd_decompress(stream, packed.size());
    if (!bytes) return bytes.error();
    std::vector<uint16_t> frame(coded_vertices * kLanes), accumulated(frame.size(), 0);
    size_t offset = size_t(F) * 4;
    for (uint32_t f = 0; f < F; ++f) {
      uint32_t size = 0;
      std::memcpy(&size, bytes->data() + size_t(f) * 4, 4);
      if (size > bytes->size() - offset) return make_error(ErrorCode::corrupt, "meshopt: frame size out of range");
      if (meshopt_decodeVertexBuffer(frame.data(), coded_vertices, kLanes * 2, bytes->data() + offset, size) != 0) {
        return make_error(ErrorCode::corrupt, "meshopt_decodeVertexBuffer failed at frame " + std::to_string(f));
      }
      offset += size;
      for (size_t i = 0; i < frame.size(); ++i) accumulated[i] = settings.frame_deltas ? uint16_t(accumulated[i] + frame[i]) : frame[i];
      float* out = decoded.data() + size_t(f) * V * 3;
      for (uint32_t v = 0; v < V; ++v) {
        const uint16_t* q = &accumulated[size_t(remap[v]) * kLanes];
        for (int k = 0; k < 3; ++k) out[size_t(v) * 3 + k] = float(grid.lo[k] + q[k] * grid.step[k]);
      }
    }
    run.decode_seconds = watch.seconds();
  }
  ErrorMeasure error = measure_error(input, decoded);
  run.kg_error_percent = error.kg_error_percent;
  run.max_error = error.max_error;
  run.note = std::string("index buffer once: ") + method + "; vertex/index reorder for meshopt not timed";
  return run;
}

}  // namespace coddyac::bench
