// DecodedSegment::reconstruct_frame: p = mean + sum_k c_k * b_k for one frame, on the CPU.
#include "geometry/segment_reconstruct.h"

#include <coddyac/segment.h>

#include <algorithm>
#if defined(__x86_64__) && defined(__GNUC__)
// GCC 12's AVX-512 shuffle intrinsics start from _mm512_undefined_ps(), which its
// maybe-uninitialized analysis flags (a known false positive).
#if !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>
#endif
#include <cassert>
#include <cstdint>
#include <vector>

namespace coddyac {

namespace {

constexpr uint32_t kLanes = 8;

// Where the compiler and the platform allow it, an AVX2 + FMA clone is picked at load time (the
// default build targets baseline x86-64, whose 4-wide SSE halves the throughput). Not under the
// sanitizers: the clone's resolver runs while the program loads, before their runtimes are up
// (under ThreadSanitizer it crashed every program that links the decoder).
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define CODDYAC_SANITIZED_BUILD 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define CODDYAC_SANITIZED_BUILD 1
#endif
#if defined(__x86_64__) && defined(__GNUC__) && defined(__ELF__) && !defined(CODDYAC_SANITIZED_BUILD)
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

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__SANITIZE_ADDRESS__)
#define CODDYAC_RECONSTRUCT_X86 1

// Sixteen vectors to the vector of their sixteen horizontal sums (lane p = sum of v[p]): a
// transpose-and-add tree, 46 instructions for 16 sums instead of ~4 each.
__attribute__((target("avx512f"))) inline __m512 sum_sixteen(const __m512 v[16]) {
  __m512 w[8], x[4], y[2];
  for (int i = 0; i < 8; ++i)  // halves: [v_2i (8) | v_2i+1 (8)]
    w[i] = _mm512_add_ps(_mm512_shuffle_f32x4(v[2 * i], v[2 * i + 1], 0x44),
                         _mm512_shuffle_f32x4(v[2 * i], v[2 * i + 1], 0xEE));
  for (int i = 0; i < 4; ++i)  // quarters: [v_4i | v_4i+1 | v_4i+2 | v_4i+3], 4 lanes each
    x[i] = _mm512_add_ps(_mm512_shuffle_f32x4(w[2 * i], w[2 * i + 1], 0x88),
                         _mm512_shuffle_f32x4(w[2 * i], w[2 * i + 1], 0xDD));
  for (int i = 0; i < 2; ++i)  // 128-bit lane j: [v_8i+j (2), v_8i+4+j (2)]
    y[i] = _mm512_add_ps(_mm512_shuffle_ps(x[2 * i], x[2 * i + 1], 0x44),
                         _mm512_shuffle_ps(x[2 * i], x[2 * i + 1], 0xEE));
  // lane j element e: v_4e+j
  __m512 s = _mm512_add_ps(_mm512_shuffle_ps(y[0], y[1], 0x88), _mm512_shuffle_ps(y[0], y[1], 0xDD));
  const __m512i order = _mm512_set_epi32(15, 11, 7, 3, 14, 10, 6, 2, 13, 9, 5, 1, 12, 8, 4, 0);
  return _mm512_permutexvar_ps(order, s);
}

// Five vertices per pass: fifteen dot products (vertex x axis) of 16-lane chunks, summed by one
// tree into the fifteen output floats, which are contiguous in `out`. The frame's basis rows are
// zero padded to a multiple of 16; the coefficient rows are read with masked loads (no access
// past a row's K values).
__attribute__((target("avx512f"))) void reconstruct_rows_avx512(const float* coefficients, uint32_t K,
                                                                 uint32_t used, const float* bx, const float* by,
                                                                 const float* bz, const float mean[3],
                                                                 uint32_t vertex_count, float* out) {
  const uint32_t chunks = (used + 15) / 16;
  const __mmask16 last = __mmask16((1u << (used - 16 * (chunks - 1))) - 1u);  // 1..16 lanes
  alignas(64) float mean_pattern[16];
  for (int i = 0; i < 15; ++i) mean_pattern[i] = mean[i % 3];
  mean_pattern[15] = 0.0f;
  const __m512 means = _mm512_load_ps(mean_pattern);
  for (uint32_t v = 0; v < vertex_count; v += 5) {
    const uint32_t n = std::min(5u, vertex_count - v);
    const float* rows[5];
    for (uint32_t i = 0; i < 5; ++i) rows[i] = coefficients + size_t(v + (i < n ? i : 0)) * K;
    __m512 acc[16];
    for (int i = 0; i < 16; ++i) acc[i] = _mm512_setzero_ps();
    for (uint32_t c = 0; c < chunks; ++c) {
      const __mmask16 mask = c + 1 == chunks ? last : __mmask16(0xFFFF);
      const __m512 px = _mm512_loadu_ps(bx + 16 * c), py = _mm512_loadu_ps(by + 16 * c),
                   pz = _mm512_loadu_ps(bz + 16 * c);
      for (int i = 0; i < 5; ++i) {
        const __m512 a = _mm512_maskz_loadu_ps(mask, rows[i] + 16 * c);
        acc[3 * i] = _mm512_fmadd_ps(a, px, acc[3 * i]);
        acc[3 * i + 1] = _mm512_fmadd_ps(a, py, acc[3 * i + 1]);
        acc[3 * i + 2] = _mm512_fmadd_ps(a, pz, acc[3 * i + 2]);
      }
    }
    const __m512 sums = _mm512_add_ps(sum_sixteen(acc), means);
    _mm512_mask_storeu_ps(out + 3 * size_t(v), __mmask16((1u << (3 * n)) - 1u), sums);
  }
}

// Many frames: vertices in blocks of 64, their coefficients transposed once into k-major lanes
// (64 floats per k), then for every frame 12 accumulators (4 x 16 vertices, 3 axes) take one
// broadcast basis value per axis and k: no horizontal sums, and the block stays in L1 across
// frames instead of the whole coefficient matrix streaming through the caches every frame.
constexpr uint32_t kBlock = 64;

__attribute__((target("avx512f"))) void reconstruct_block_frames_avx512(
    const float* transposed, uint32_t used, const float* frame_basis, const float* frame_means, uint32_t count,
    uint32_t vertices, size_t frame_stride, float* out) {
  // Interleaving x, y, z of 16 vertices into 48 floats: output lane e of vector j is element
  // 16 j + e, vertex (16 j + e) / 3, axis (16 j + e) % 3.
  alignas(64) int32_t xy_index[3][16], z_index[3][16];
  __mmask16 z_mask[3] = {0, 0, 0};
  for (int j = 0; j < 3; ++j)
    for (int e = 0; e < 16; ++e) {
      const int element = 16 * j + e, vertex = element / 3, axis = element % 3;
      xy_index[j][e] = axis == 1 ? 16 + vertex : vertex;
      z_index[j][e] = vertex;
      if (axis == 2) z_mask[j] = __mmask16(z_mask[j] | (1u << e));
    }
  __m512i xy_idx[3], z_idx[3];
  for (int j = 0; j < 3; ++j) {
    xy_idx[j] = _mm512_load_si512(xy_index[j]);
    z_idx[j] = _mm512_load_si512(z_index[j]);
  }
  alignas(64) float tail[3 * kBlock];
  for (uint32_t f = 0; f < count; ++f) {
    const float* bx = frame_basis + size_t(f) * 3 * used;
    const float* by = bx + used;
    const float* bz = by + used;
    __m512 acc[12];
    for (int g = 0; g < 4; ++g) {
      acc[3 * g] = _mm512_set1_ps(frame_means[3 * f]);
      acc[3 * g + 1] = _mm512_set1_ps(frame_means[3 * f + 1]);
      acc[3 * g + 2] = _mm512_set1_ps(frame_means[3 * f + 2]);
    }
    const float* c = transposed;
    for (uint32_t k = 0; k < used; ++k, c += kBlock) {
      const __m512 px = _mm512_set1_ps(bx[k]), py = _mm512_set1_ps(by[k]), pz = _mm512_set1_ps(bz[k]);
      for (int g = 0; g < 4; ++g) {
        const __m512 a = _mm512_load_ps(c + 16 * g);
        acc[3 * g] = _mm512_fmadd_ps(a, px, acc[3 * g]);
        acc[3 * g + 1] = _mm512_fmadd_ps(a, py, acc[3 * g + 1]);
        acc[3 * g + 2] = _mm512_fmadd_ps(a, pz, acc[3 * g + 2]);
      }
    }
    float* o = out + f * frame_stride;
    float* target = vertices == kBlock ? o : tail;
    for (int g = 0; g < 4; ++g)
      for (int j = 0; j < 3; ++j) {
        __m512 v = _mm512_permutex2var_ps(acc[3 * g], xy_idx[j], acc[3 * g + 1]);
        v = _mm512_mask_permutexvar_ps(v, z_mask[j], z_idx[j], acc[3 * g + 2]);
        _mm512_storeu_ps(target + 48 * g + 16 * j, v);
      }
    if (vertices != kBlock)
      for (uint32_t i = 0; i < 3 * vertices; ++i) o[i] = tail[i];
  }
}

// The AVX2 + FMA form of the same: 8 lanes and 16 registers, so blocks of 32 vertices (12
// accumulators, 3 broadcasts, 1 load). The axes are interleaved through a small buffer.
constexpr uint32_t kBlockAvx2 = 32;

__attribute__((target("avx2,fma"))) void reconstruct_block_frames_avx2(
    const float* transposed, uint32_t used, const float* frame_basis, const float* frame_means, uint32_t count,
    uint32_t vertices, size_t frame_stride, float* out) {
  alignas(32) float axes[3][kBlockAvx2];
  for (uint32_t f = 0; f < count; ++f) {
    const float* bx = frame_basis + size_t(f) * 3 * used;
    const float* by = bx + used;
    const float* bz = by + used;
    __m256 acc[12];
    for (int g = 0; g < 4; ++g) {
      acc[3 * g] = _mm256_set1_ps(frame_means[3 * f]);
      acc[3 * g + 1] = _mm256_set1_ps(frame_means[3 * f + 1]);
      acc[3 * g + 2] = _mm256_set1_ps(frame_means[3 * f + 2]);
    }
    const float* c = transposed;
    for (uint32_t k = 0; k < used; ++k, c += kBlockAvx2) {
      const __m256 px = _mm256_broadcast_ss(bx + k), py = _mm256_broadcast_ss(by + k), pz = _mm256_broadcast_ss(bz + k);
      for (int g = 0; g < 4; ++g) {
        const __m256 a = _mm256_load_ps(c + 8 * g);
        acc[3 * g] = _mm256_fmadd_ps(a, px, acc[3 * g]);
        acc[3 * g + 1] = _mm256_fmadd_ps(a, py, acc[3 * g + 1]);
        acc[3 * g + 2] = _mm256_fmadd_ps(a, pz, acc[3 * g + 2]);
      }
    }
    for (int g = 0; g < 4; ++g)
      for (int axis = 0; axis < 3; ++axis) _mm256_store_ps(&axes[axis][8 * g], acc[3 * g + axis]);
    float* o = out + f * frame_stride;
    for (uint32_t i = 0; i < vertices; ++i) {
      o[3 * i] = axes[0][i];
      o[3 * i + 1] = axes[1][i];
      o[3 * i + 2] = axes[2][i];
    }
  }
}

using BlockKernel = void (*)(const float* transposed, uint32_t used, const float* frame_basis,
                             const float* frame_means, uint32_t count, uint32_t vertices, size_t frame_stride,
                             float* out);

// Frames [first, first + count) by a block kernel: the frames' basis values gathered per axis,
// then vertex block by vertex block, the block's coefficients transposed into k-major lanes.
void reconstruct_frames_blocked(const DecodedSegment& s, uint32_t first, uint32_t count, uint32_t used, float* out,
                                uint32_t block, BlockKernel kernel) {
  const uint32_t K = s.basis_count, V = s.vertex_count;
  const size_t values = size_t(s.frame_count) * 3;
  thread_local std::vector<float> frame_basis, frame_means, transposed_storage;
  frame_basis.resize(size_t(count) * 3 * used);
  frame_means.resize(size_t(count) * 3);
  for (uint32_t f = 0; f < count; ++f) {
    float* b = &frame_basis[size_t(f) * 3 * used];
    for (uint32_t k = 0; k < used; ++k)
      for (uint32_t a = 0; a < 3; ++a) b[a * used + k] = s.basis[size_t(k) * values + 3 * size_t(first + f) + a];
    for (uint32_t a = 0; a < 3; ++a) frame_means[3 * size_t(f) + a] = s.mean[3 * size_t(first + f) + a];
  }
  transposed_storage.resize(size_t(used) * block + 16);
  // 64-byte aligned view for the aligned loads.
  float* transposed = transposed_storage.data();
  while (reinterpret_cast<uintptr_t>(transposed) % 64 != 0) ++transposed;
  const size_t frame_stride = size_t(V) * 3;
  for (uint32_t v0 = 0; v0 < V; v0 += block) {
    const uint32_t n = std::min(block, V - v0);
    for (uint32_t k = 0; k < used; ++k) {
      float* column = transposed + size_t(k) * block;
      for (uint32_t i = 0; i < n; ++i) column[i] = s.coefficients[size_t(v0 + i) * K + k];
      for (uint32_t i = n; i < block; ++i) column[i] = 0.0f;
    }
    kernel(transposed, used, frame_basis.data(), frame_means.data(), count, n, frame_stride, out + 3 * size_t(v0));
  }
}

bool cpu_has(geometry::ReconstructKernel kernel) {
  static const bool avx512 = __builtin_cpu_supports("avx512f");
  static const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  switch (kernel) {
    case geometry::ReconstructKernel::avx512: return avx512;
    case geometry::ReconstructKernel::avx2: return avx2;
    default: return true;
  }
}
#endif

}  // namespace

namespace geometry {

bool reconstruct_kernel_available(ReconstructKernel kernel) {
  if (kernel == ReconstructKernel::best || kernel == ReconstructKernel::portable) return true;
#ifdef CODDYAC_RECONSTRUCT_X86
  return cpu_has(kernel);
#else
  return false;
#endif
}

void reconstruct_frames(const DecodedSegment& segment, uint32_t first, uint32_t count, std::span<float> positions,
                        uint32_t basis_limit, ReconstructKernel kernel) {
  const size_t frame_floats = size_t(segment.vertex_count) * 3;
  if (uint64_t(first) + count > segment.frame_count || positions.size() < frame_floats * count) return;
#ifdef CODDYAC_RECONSTRUCT_X86
  const uint32_t used = std::min(basis_limit, segment.basis_count);
  if (kernel == ReconstructKernel::best)
    kernel = cpu_has(ReconstructKernel::avx512) ? ReconstructKernel::avx512
             : cpu_has(ReconstructKernel::avx2) ? ReconstructKernel::avx2
                                                : ReconstructKernel::portable;
  if (used > 0 && count > 1 && kernel != ReconstructKernel::portable && cpu_has(kernel)) {
    if (kernel == ReconstructKernel::avx512)
      reconstruct_frames_blocked(segment, first, count, used, positions.data(), kBlock, reconstruct_block_frames_avx512);
    else
      reconstruct_frames_blocked(segment, first, count, used, positions.data(), kBlockAvx2,
                                 reconstruct_block_frames_avx2);
    return;
  }
#else
  (void)kernel;
#endif
  for (uint32_t f = 0; f < count; ++f)
    segment.reconstruct_frame(first + f, positions.subspan(f * frame_floats, frame_floats), basis_limit);
}

}  // namespace geometry

bool DecodedSegment::reconstruct_frames(uint32_t first, uint32_t count, std::span<float> positions,
                                        uint32_t basis_limit) const {
  const size_t frame_floats = size_t(vertex_count) * 3;
  if (uint64_t(first) + count > frame_count || positions.size() / std::max<size_t>(frame_floats, 1) < count)
    return false;
  const size_t values = size_t(frame_count) * 3;
  if (coefficients.size() < size_t(vertex_count) * basis_count || basis.size() < values * basis_count ||
      mean.size() < values)
    return false;
  geometry::reconstruct_frames(*this, first, count, positions, basis_limit);
  return true;
}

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
  // The frame's basis values, gathered per axis (zero padded to 16) so each vertex reads three
  // contiguous rows.
  const uint32_t padded = (used + 15) / 16 * 16;
  thread_local std::vector<float> frame_basis;
  frame_basis.assign(3 * size_t(padded), 0.0f);
  float* bx = frame_basis.data();
  float* by = bx + padded;
  float* bz = by + padded;
  for (uint32_t k = 0; k < used; ++k) {
    const float* b = &basis[size_t(k) * values + 3 * size_t(frame)];
    bx[k] = b[0];
    by[k] = b[1];
    bz[k] = b[2];
  }
  const float frame_mean[3] = {mx, my, mz};
#ifdef CODDYAC_RECONSTRUCT_X86
  if (cpu_has(geometry::ReconstructKernel::avx512)) {
    reconstruct_rows_avx512(coefficients.data(), K, used, bx, by, bz, frame_mean, vertex_count, positions.data());
    return;
  }
#endif
  reconstruct_rows(coefficients.data(), K, used, bx, by, bz, frame_mean, 0, vertex_count, positions.data());
}

}  // namespace coddyac
