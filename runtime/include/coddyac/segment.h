// A decoded segment of animation: the PCA form of a run of frames, ready for reconstruction on
// the CPU (reconstruct_frame) or for upload to the GPU (the arrays are what the shaders read).
//
// Position of vertex v in frame f of the segment, for each axis a:
//   p[v][a](f) = mean[3f + a] + sum over k < basis_count of coefficients[v*K + k] * basis[k*3F + 3f + a]
// with K = basis_count and F = frame_count.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace coddyac {

struct DecodedSegment {
  uint32_t vertex_count = 0;  // rows: the asset's vertices in their input order (welded vertices)
  uint32_t frame_count = 0;
  uint32_t basis_count = 0;   // K

  std::vector<float> coefficients;  // vertex_count x K, row-major
  std::vector<float> basis;         // K x 3F, row-major: basis[k*3F + 3f + axis]
  std::vector<float> mean;          // 3F: the mean trajectory

  // Writes vertex_count x 3 floats for one frame of the segment (frame < frame_count).
  // `positions` must hold 3 * vertex_count floats. Uses only the first `basis_limit` bases
  // (all of them by default), which is how a cheaper, lower quality reconstruction is made.
  void reconstruct_frame(uint32_t frame, std::span<float> positions, uint32_t basis_limit = ~0u) const;

  // Writes frames [first, first + count), frame-major: positions[(f - first) * 3 * vertex_count
  // + 3 v + axis]. `positions` must hold count * 3 * vertex_count floats and first + count must not
  // exceed frame_count; otherwise nothing is written and false is returned. The same positions as
  // reconstruct_frame up to float summation order, several times faster per frame for runs of
  // frames (the coefficients are reordered once for the whole run). Thread-safe: only reads the
  // segment, so threads may reconstruct disjoint runs concurrently.
  bool reconstruct_frames(uint32_t first, uint32_t count, std::span<float> positions,
                          uint32_t basis_limit = ~0u) const;
};

}  // namespace coddyac
