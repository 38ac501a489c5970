#include "geometry/coefficient_smoothing.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace coddyac::geometry {

RowNeighbours build_row_neighbours(const DecodedConnectivity& connectivity) {
  const uint32_t rows = connectivity.input_vertex_count;
  const std::vector<uint32_t>& triangles = connectivity.triangles;
  const std::vector<uint32_t>& row_of = connectivity.input_vertex;
  // Each proper triangle's three edges, both ways, bucketed by row; then sorted and deduplicated
  // per row.
  RowNeighbours out;
  out.offsets.assign(size_t(rows) + 1, 0);
  auto for_each_edge = [&](auto visit) {
    for (size_t t = 0; t + 2 < triangles.size(); t += 3) {
      const uint32_t r[3] = {row_of[triangles[t]], row_of[triangles[t + 1]], row_of[triangles[t + 2]]};
      if (r[0] == r[1] || r[1] == r[2] || r[0] == r[2]) continue;
      for (int i = 0; i < 3; ++i) {
        visit(r[i], r[(i + 1) % 3]);
        visit(r[(i + 1) % 3], r[i]);
      }
    }
  };
  for_each_edge([&](uint32_t a, uint32_t) { ++out.offsets[size_t(a) + 1]; });
  for (uint32_t v = 0; v < rows; ++v) out.offsets[size_t(v) + 1] += out.offsets[v];
  std::vector<uint32_t> fill(out.offsets.begin(), out.offsets.end() - 1);
  out.rows.resize(out.offsets[rows]);
  for_each_edge([&](uint32_t a, uint32_t b) { out.rows[fill[a]++] = b; });
  // Compact: each row's sorted distinct neighbours, in place.
  uint32_t write = 0;
  for (uint32_t v = 0; v < rows; ++v) {
    const uint32_t begin = out.offsets[v], end = out.offsets[size_t(v) + 1];
    std::sort(out.rows.begin() + begin, out.rows.begin() + end);
    const uint32_t first = write;
    for (uint32_t i = begin; i < end && write - first < kMaxRowNeighbours; ++i)
      if (i == begin || out.rows[i] != out.rows[i - 1]) out.rows[write++] = out.rows[i];
    out.offsets[v] = first;
  }
  out.offsets[rows] = write;
  out.rows.resize(write);
  out.rows.shrink_to_fit();
  return out;
}

std::vector<float> neighbour_weights(const RowNeighbours& neighbours, std::span<const float> coefficients,
                                     std::span<const float> basis, uint32_t basis_count, uint32_t frame_count,
                                     float step) {
  assert(step > 0.0f);
  const uint32_t K = basis_count, rows = uint32_t(neighbours.offsets.size() - 1);
  const size_t values = size_t(frame_count) * 3;
  // Frame averages of each basis vector per axis; the mean trajectory is the same for every vertex
  // and drops out of the edges.
  std::vector<float> average(size_t(K) * 3, 0.0f);
  for (uint32_t k = 0; k < K; ++k)
    for (size_t j = 0; j < values; ++j) average[size_t(k) * 3 + j % 3] += basis[size_t(k) * values + j];
  for (float& a : average) a /= float(frame_count);
  // Each row's dot products with the three averages, in four partial sums per axis (k mod 4) added
  // in a fixed order: vectorizable without reassociating anything.
  std::vector<float> shape(size_t(rows) * 3, 0.0f);
  for (uint32_t v = 0; v < rows; ++v) {
    const float* c = coefficients.data() + size_t(v) * K;
    float s[4][3] = {};
    uint32_t k = 0;
    for (; k + 4 <= K; k += 4)
      for (uint32_t j = 0; j < 4; ++j)
        for (int a = 0; a < 3; ++a) s[j][a] += c[k + j] * average[size_t(k + j) * 3 + a];
    for (; k < K; ++k)
      for (int a = 0; a < 3; ++a) s[0][a] += c[k] * average[size_t(k) * 3 + a];
    for (int a = 0; a < 3; ++a) shape[size_t(v) * 3 + a] = (s[0][a] + s[1][a]) + (s[2][a] + s[3][a]);
  }
  std::vector<float> weights(neighbours.rows.size());
  for (uint32_t v = 0; v < rows; ++v)
    for (uint32_t i = neighbours.offsets[v]; i < neighbours.offsets[size_t(v) + 1]; ++i) {
      const uint32_t u = neighbours.rows[i];
      float d2 = 0.0f;
      for (int a = 0; a < 3; ++a) {
        const float d = shape[size_t(u) * 3 + a] - shape[size_t(v) * 3 + a];
        d2 += d * d;
      }
      // Not finite only from hostile values (overflowing shapes): such a neighbour weighs nothing.
      const float w = 1.0f / std::max(std::sqrt(d2), step);
      weights[i] = std::isfinite(w) ? w : 0.0f;
    }
  return weights;
}

namespace {

// Row v's weighted mean of its neighbours' values minus its own, for `columns` values read by
// load(row, i): into sum[0 .. columns). One definition for the encoder's floats and the decoder's
// integers, so that both give the same floats in the same order.
template <class Load>
inline void weighted_difference(const RowNeighbours& neighbours, std::span<const float> weights, uint32_t v,
                                uint32_t columns, Load load, float* sum) {
  std::fill(sum, sum + columns, 0.0f);
  float total = 0.0f;
  for (uint32_t n = neighbours.offsets[v]; n < neighbours.offsets[size_t(v) + 1]; ++n) {
    const float w = weights[n];
    const uint32_t u = neighbours.rows[n];
    for (uint32_t i = 0; i < columns; ++i) sum[i] += w * load(u, i);
    total += w;
  }
  if (total > 0.0f) {
    const float inverse = 1.0f / total;
    for (uint32_t i = 0; i < columns; ++i) sum[i] = sum[i] * inverse - load(v, i);
  }
  // A difference that overflowed (only hostile streams reach such values) moves nothing.
  for (uint32_t i = 0; i < columns; ++i)
    if (!std::isfinite(sum[i])) sum[i] = 0.0f;
}

// The strengths of columns [first, first + columns) as factors, by (column, class).
std::vector<float> strength_factors(std::span<const uint8_t> strengths, uint32_t first, uint32_t columns) {
  std::vector<float> a(size_t(columns) * kSmoothingClasses);
  for (size_t i = 0; i < a.size(); ++i) a[i] = float(strengths[size_t(first) * kSmoothingClasses + i]) * kSmoothingUnit;
  return a;
}

}  // namespace

void neighbour_differences(const RowNeighbours& neighbours, std::span<const float> weights, uint32_t basis_count,
                           std::span<const float> coefficients, std::span<float> out) {
  const uint32_t K = basis_count, rows = uint32_t(neighbours.offsets.size() - 1);
  for (uint32_t v = 0; v < rows; ++v)
    weighted_difference(neighbours, weights, v, K,
                        [&](uint32_t row, uint32_t k) { return coefficients[size_t(row) * K + k]; },
                        out.data() + size_t(v) * K);
}

bool smoothing_active(std::span<const uint8_t> strengths) {
  return std::any_of(strengths.begin(), strengths.end(), [](uint8_t s) { return s != 0; });
}

void apply_smoothing(std::span<const float> differences, std::span<const uint8_t> residuals,
                     std::span<const int32_t> values, std::span<const uint8_t> strengths, uint32_t basis_count,
                     std::span<float> coefficients) {
  const uint32_t K = basis_count;
  if (K == 0) return;
  const std::vector<float> a = strength_factors(strengths, 0, K);
  for (size_t at = 0; at < coefficients.size(); ++at)
    coefficients[at] += a[(at % K) * kSmoothingClasses + smoothing_class(residuals[at], values[at])] * differences[at];
}

void smooth_block(const RowNeighbours& neighbours, std::span<const float> weights, std::span<const int32_t> values,
                  std::span<const uint8_t> residuals, float step, std::span<const uint8_t> strengths,
                  uint32_t basis_count, uint32_t first, uint32_t columns, std::span<float> coefficients) {
  const uint32_t K = basis_count, rows = uint32_t(neighbours.offsets.size() - 1);
  if (columns == 0) return;
  const std::vector<float> a = strength_factors(strengths, first, columns);
  std::vector<float> difference(columns);
  auto value = [&](uint32_t row, uint32_t i) { return float(values[size_t(row) * columns + i]) * step; };
  for (uint32_t v = 0; v < rows; ++v) {
    weighted_difference(neighbours, weights, v, columns, value, difference.data());
    const int32_t* own = values.data() + size_t(v) * columns;
    const uint8_t* r = residuals.data() + size_t(v) * columns;
    float* out = coefficients.data() + size_t(v) * K + first;
    // As apply_smoothing: the unsmoothed value plus its strength times its difference.
    for (uint32_t i = 0; i < columns; ++i)
      out[i] = value(v, i) + a[size_t(i) * kSmoothingClasses + smoothing_class(r[i], own[i])] * difference[i];
  }
}

void smooth_segment(const RowNeighbours& neighbours, DecodedSegment& segment, float step,
                    std::span<const uint8_t> residuals, std::span<const int32_t> values,
                    std::span<const uint8_t> strengths) {
  const uint32_t K = segment.basis_count;
  if (K == 0 || !smoothing_active(strengths)) return;
  const std::vector<float> weights =
      neighbour_weights(neighbours, segment.coefficients, segment.basis, K, segment.frame_count, step);
  smooth_block(neighbours, weights, values, residuals, step, strengths, K, 0, K, segment.coefficients);
}

}  // namespace coddyac::geometry
