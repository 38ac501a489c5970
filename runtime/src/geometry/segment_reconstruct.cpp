// DecodedSegment::reconstruct_frame: p = mean + sum_k c_k * b_k for one frame, on the CPU.
#include <coddyac/segment.h>

#include <algorithm>
#include <cassert>
#include <vector>

namespace coddyac {

namespace {

constexpr uint32_t kLanes = 8;

// Dot products of one coefficient row with the frame's x, y and z basis columns. Eight
// independent partial sums per axis, so the compiler vectorises without reassociating.
inline void row_times_frame_basis(const float* row, const float* bx, const float* by, const float* bz,
                                  uint32_t K, float out[3]) {
  float sx[kLanes] = {}, sy[kLanes] = {}, sz[kLanes] = {};
  uint32_t k = 0;
  for (; k + kLanes <= K; k += kLanes) {
    for (uint32_t j = 0; j < kLanes; ++j) {
      float c = row[k + j];
      sx[j] += c * bx[k + j];
      sy[j] += c * by[k + j];
      sz[j] += c * bz[k + j];
    }
  }
  float x = 0, y = 0, z = 0;
  for (; k < K; ++k) {
    x += row[k] * bx[k];
    y += row[k] * by[k];
    z += row[k] * bz[k];
  }
  for (uint32_t j = 0; j < kLanes; ++j) {
    x += sx[j];
    y += sy[j];
    z += sz[j];
  }
  out[0] = x;
  out[1] = y;
  out[2] = z;
}

}  // namespace

void DecodedSegment::reconstruct_frame(uint32_t frame, std::span<float> positions, uint32_t basis_limit) const {
  assert(frame < frame_count && positions.size() >= size_t(vertex_count) * 3);
  if (frame >= frame_count || positions.size() < size_t(vertex_count) * 3) return;
  const uint32_t K = basis_count;
  const uint32_t used = std::min(basis_limit, K);
  const size_t values = size_t(frame_count) * 3;
  const float mx = mean[3 * size_t(frame)], my = mean[3 * size_t(frame) + 1], mz = mean[3 * size_t(frame) + 2];
  if (used == 0) {
    for (uint32_t v = 0; v < vertex_count; ++v) {
      positions[3 * size_t(v)] = mx;
      positions[3 * size_t(v) + 1] = my;
      positions[3 * size_t(v) + 2] = mz;
    }
    return;
  }
  // The frame's basis values, gathered per axis so each vertex reads three contiguous rows.
  thread_local std::vector<float> frame_basis;
  frame_basis.resize(3 * size_t(used));
  float* bx = frame_basis.data();
  float* by = bx + used;
  float* bz = by + used;
  for (uint32_t k = 0; k < used; ++k) {
    const float* b = &basis[size_t(k) * values + 3 * size_t(frame)];
    bx[k] = b[0];
    by[k] = b[1];
    bz[k] = b[2];
  }
  const float* c = coefficients.data();
  float* out = positions.data();
  for (uint32_t v = 0; v < vertex_count; ++v) {
    float p[3];
    row_times_frame_basis(c + size_t(v) * K, bx, by, bz, used, p);
    out[3 * size_t(v)] = mx + p[0];
    out[3 * size_t(v) + 1] = my + p[1];
    out[3 * size_t(v) + 2] = mz + p[2];
  }
}

}  // namespace coddyac
