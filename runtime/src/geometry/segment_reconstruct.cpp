// DecodedSegment::reconstruct_frame: p = mean + sum_k c_k * b_k for one frame, on the CPU.
#include <coddyac/segment.h>

#include <algorithm>
#include <cassert>
#include <vector>

namespace coddyac {

namespace {

constexpr uint32_t kLanes = 8;

// Where the compiler and the platform allow it, an AVX2 + FMA clone is picked at load time (the
// default build targets baseline x86-64, whose 4-wide SSE halves the throughput).
#if defined(__x86_64__) && defined(__GNUC__) && defined(__ELF__) && !defined(__SANITIZE_ADDRESS__)
#define CODDYAC_RECONSTRUCT_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define CODDYAC_RECONSTRUCT_CLONES
#endif

// Eight floats as one value (GCC / Clang vector extension): the partial sums stay in registers.
typedef float Lanes __attribute__((vector_size(kLanes * sizeof(float))));

// Loads and sums by reference: passing or returning these by value would change the ABI between
// the clones.
#define CODDYAC_LOAD_LANES(name, pointer) \
  Lanes name;                             \
  __builtin_memcpy(&name, (pointer), sizeof(Lanes))

inline float sum_lanes(const Lanes& v) {
  float s = 0.0f;
  for (uint32_t j = 0; j < kLanes; ++j) s += v[j];
  return s;
}

// Positions of vertices [begin, end) for one frame. Per vertex, three dot products of its
// coefficient row with the frame's x, y and z basis values; two vertices at a time, eight partial
// sums each, so six independent multiply-add chains overlap.
CODDYAC_RECONSTRUCT_CLONES
void reconstruct_rows(const float* coefficients, uint32_t K, uint32_t used, const float* bx, const float* by,
                      const float* bz, const float mean[3], uint32_t begin, uint32_t end, float* out) {
  uint32_t v = begin;
  for (; v + 2 <= end; v += 2) {
    const float* r0 = coefficients + size_t(v) * K;
    const float* r1 = r0 + K;
    Lanes x0 = {}, y0 = {}, z0 = {}, x1 = {}, y1 = {}, z1 = {};
    uint32_t k = 0;
    for (; k + kLanes <= used; k += kLanes) {
      CODDYAC_LOAD_LANES(a, r0 + k);
      CODDYAC_LOAD_LANES(b, r1 + k);
      CODDYAC_LOAD_LANES(px, bx + k);
      CODDYAC_LOAD_LANES(py, by + k);
      CODDYAC_LOAD_LANES(pz, bz + k);
      x0 += a * px;
      y0 += a * py;
      z0 += a * pz;
      x1 += b * px;
      y1 += b * py;
      z1 += b * pz;
    }
    float p0[3] = {mean[0] + sum_lanes(x0), mean[1] + sum_lanes(y0), mean[2] + sum_lanes(z0)};
    float p1[3] = {mean[0] + sum_lanes(x1), mean[1] + sum_lanes(y1), mean[2] + sum_lanes(z1)};
    for (; k < used; ++k) {
      p0[0] += r0[k] * bx[k];
      p0[1] += r0[k] * by[k];
      p0[2] += r0[k] * bz[k];
      p1[0] += r1[k] * bx[k];
      p1[1] += r1[k] * by[k];
      p1[2] += r1[k] * bz[k];
    }
    float* o = out + 3 * size_t(v);
    o[0] = p0[0];
    o[1] = p0[1];
    o[2] = p0[2];
    o[3] = p1[0];
    o[4] = p1[1];
    o[5] = p1[2];
  }
  for (; v < end; ++v) {
    const float* r = coefficients + size_t(v) * K;
    float p[3] = {mean[0], mean[1], mean[2]};
    for (uint32_t k = 0; k < used; ++k) {
      p[0] += r[k] * bx[k];
      p[1] += r[k] * by[k];
      p[2] += r[k] * bz[k];
    }
    out[3 * size_t(v)] = p[0];
    out[3 * size_t(v) + 1] = p[1];
    out[3 * size_t(v) + 2] = p[2];
  }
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
  const float frame_mean[3] = {mx, my, mz};
  reconstruct_rows(coefficients.data(), K, used, bx, by, bz, frame_mean, 0, vertex_count, positions.data());
}

}  // namespace coddyac
