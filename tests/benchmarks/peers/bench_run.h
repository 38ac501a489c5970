// What every codec runner of coddyac-bench gets (the frames) and gives back (one measured point).
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace coddyac::bench {

// The frames every codec compresses: all clips one after another. The peers get the mesh welded
// like Coddyac welds it (source vertices with the same trajectory merged: glTF seams) and decode
// to that; errors and rates are measured over the source vertices, for every codec alike.
struct BenchInput {
  std::string name;
  uint32_t vertex_count = 0;  // coded (welded) vertices
  uint32_t frame_count = 0;   // all clips
  std::span<const float> positions;     // frame_count x vertex_count x 3
  std::span<const uint32_t> triangles;  // 3 coded vertex indices per triangle

  uint32_t source_vertex_count = 0;
  std::span<const float> source_positions;      // frame_count x source_vertex_count x 3
  std::span<const uint32_t> source_to_coded;     // source vertex -> coded vertex
  uint64_t source_index_count = 0;               // 3 x source triangles

  uint64_t raw_bytes() const {  // fp32 source positions of every frame + 32-bit indices once
    return uint64_t(source_positions.size()) * 4 + source_index_count * 4;
  }
  double vertex_frames() const { return double(source_vertex_count) * frame_count; }
};

// GPU memory a Coddyac asset needs once decoded (computed from the decoded sizes, no GPU needed).
// What a vk::GpuAsset holds (runtime/src/vulkan/gpu_asset.cpp), without the buffers' alignment
// padding and without the per-instance vertex buffers.
struct GpuMemory {
  uint64_t pca_values = 0;      // sum over segments of V*K + K*3F: coefficients and basis (fp16 or fp32)
  uint64_t mean_values = 0;     // sum over segments of 3F: the mean, fp32 in both precisions
  uint64_t topology_bytes = 0;  // u32 each: render triangles (index buffer), welded triangles, the
                                // vertex -> triangle adjacency (V + 1 offsets, a triangle per
                                // corner), render_to_vertex
  uint64_t fp32_bytes() const { return (pca_values + mean_values) * 4 + topology_bytes; }
  uint64_t fp16_bytes() const { return pca_values * 2 + mean_values * 4 + topology_bytes; }
};

struct CoddyacDetails {
  double target_kg_error_percent = 0.0;
  uint32_t max_bases = 0;
  uint32_t segments = 0;
  uint64_t connectivity_bytes = 0;
  double cook_reported_kg_error_percent = 0.0;  // what the cooker measured (cross-check)
  double pca_decode_seconds = 0.0;               // decode to the PCA form only, no reconstruction
  GpuMemory gpu;
};

// One point of one codec: its size, error and speeds on all frames of the input.
struct CodecRun {
  std::string codec;     // curve name: "coddyac", "draco", "meshopt+zstd", ...
  std::string settings;  // what distinguishes the points of a curve, e.g. "qp=12 speed=0"
  bool lossless = false;
  uint64_t bytes = 0;               // everything needed to get the frames back
  uint64_t connectivity_bytes = 0;  // of which connectivity (per frame for Draco, once for others)
  double kg_error_percent = 0.0;
  double max_error = 0.0;           // largest vertex displacement, model units
  double encode_seconds = 0.0;
  double decode_seconds = 0.0;      // all frames back to fp32 positions in source vertex order
  std::string note;                 // anything the reader must know about this point
  std::optional<CoddyacDetails> coddyac;

  double bits_per_frame_vertex(const BenchInput& input) const { return double(bytes) * 8.0 / input.vertex_frames(); }
  double decode_ns_per_vertex_frame(const BenchInput& input) const {
    return decode_seconds * 1e9 / input.vertex_frames();
  }
};

// Error of decoded frames against the input, with the largest displacement. `decoded` holds
// frame_count x vertex_count (coded vertices) or x source_vertex_count (source order) triples.
struct ErrorMeasure {
  double kg_error_percent = 0.0;
  double max_error = 0.0;
};
ErrorMeasure measure_error(const BenchInput& input, std::span<const float> decoded);

// A stopwatch in seconds.
class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace coddyac::bench
