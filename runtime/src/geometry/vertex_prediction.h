// Which already decoded vertices predict each vertex's PCA coefficients.
//
// The plan depends only on a DecodedConnectivity, so the encoder and the decoder derive exactly the
// same one. It lists every row of the segment (input vertex) once, in coding order. The whole mesh
// is known before any geometry, so the order is free: greedy, always the row with the most
// triangles whose two other corners are known (ties to the earliest in the Edgebreaker
// traversal), each new component started at its first row in traversal order, isolated vertices
// and any input vertex the connectivity never mentions last. A row is then predicted by the
// average of up to kMaxParallelograms parallelograms. Each entry names its predictor by rows that
// come earlier in the plan. Decoded vertices that stand for the same input vertex (non-manifold
// cuts) share one row: it is known as soon as any of its copies is.
#pragma once

#include <coddyac/connectivity.h>
#include <coddyac/result.h>

#include "geometry/coefficient_smoothing.h"
#include "geometry/row_fit.h"

#include <cstdint>
#include <vector>

namespace coddyac::geometry {

enum class PredictorKind : uint8_t {
  zero,           // no known neighbour (first vertex of a component, isolated vertex)
  copy,           // ref[0]: the one known neighbour
  midpoint,       // floor((ref[0] + ref[1]) / 2): two known neighbours, no triangle across their edge
  linear,         // 2 * ref[0] - ref[1]: extrapolation along the edge chain ref[1] -> ref[0] -> vertex
  parallelogram,  // ref[0] + ref[1] - ref[2]: across the edge ref[0]-ref[1] of a decoded triangle
};

inline constexpr uint32_t kMaxParallelograms = 4;

struct VertexPrediction {
  uint32_t row = 0;  // the input vertex this entry codes
  PredictorKind kind = PredictorKind::zero;
  // parallelogram only: how many parallelograms are averaged (1..kMaxParallelograms); the first
  // is ref[], the others are triples at VertexPredictionPlan::more_refs[more ...].
  uint32_t parallelograms = 1;
  uint32_t ref[3] = {0, 0, 0};  // rows coded earlier in the plan
  uint32_t more = 0;
  // parallelogram only: the row fit's regressors (row_fit.h), the first distinct rows its
  // parallelograms name (at most RowFit::kMaxRegressors):
  // VertexPredictionPlan::regressor_rows[regressors ... regressors + regressor_count).
  uint32_t regressors = 0;
  uint32_t regressor_count = 0;
};

struct VertexPredictionPlan {
  uint32_t row_count = 0;                // = connectivity.input_vertex_count
  std::vector<VertexPrediction> entries;  // row_count entries, every row exactly once
  std::vector<uint32_t> more_refs;        // further parallelogram triples, rows coded earlier
  std::vector<uint32_t> regressor_rows;   // see VertexPrediction::regressors
  RowNeighbours neighbours;               // every row's mesh neighbours (coefficient_smoothing.h)
};

// Builds the plan. Fails (invalid_argument) on a connectivity that breaks its own contract:
// triangle indices beyond the decoded vertices, input_vertex entries beyond input_vertex_count.
Result<VertexPredictionPlan> build_vertex_prediction(const DecodedConnectivity& connectivity);

// The prediction of one integer value (one coefficient index) from the rows' values.
// `values` is indexed by row; |values| <= 2^28 keeps every intermediate inside int64 and the
// result inside int32 range.
inline int64_t predict_value(const VertexPrediction& entry, const int32_t* values, uint32_t stride) {
  auto at = [&](int i) { return int64_t(values[size_t(entry.ref[i]) * stride]); };
  switch (entry.kind) {
    case PredictorKind::zero: return 0;
    case PredictorKind::copy: return at(0);
    case PredictorKind::midpoint: return (at(0) + at(1)) >> 1;  // arithmetic shift: floor
    case PredictorKind::linear: return 2 * at(0) - at(1);
    case PredictorKind::parallelogram: return at(0) + at(1) - at(2);
  }
  return 0;
}

// Weighted parallelogram for coefficient k: m + w/4 (m - ref[2]) with m the midpoint of the edge
// ref[0]-ref[1], w in [0, kMaxParallelogramWeight]; w = 4 is the plain parallelogram, w = 0 the edge
// midpoint. Smooth (low k) coefficients want the full parallelogram, noisy ones less of it.
// Other predictor kinds ignore the weight.
inline constexpr uint8_t kMaxParallelogramWeight = 4;
inline int64_t floor_divide(int64_t num, int64_t den) {
  int64_t q = num / den;
  return (num % den != 0 && num < 0) ? q - 1 : q;
}
// The weighted prediction from the sum over an entry's parallelograms of 4 (a + b) + w (a + b - 2 c):
// their average, /8 per parallelogram, rounded.
inline int64_t average_weighted_parallelograms(int64_t sum, uint32_t parallelograms) {
  switch (parallelograms) {
    case 1: return (sum + 4) >> 3;  // >> floors
    case 2: return (sum + 8) >> 4;
    case 4: return (sum + 16) >> 5;
    default: return floor_divide(sum + 4 * int64_t(parallelograms), 8 * int64_t(parallelograms));
  }
}
// A parallelogram entry's sums over its parallelograms: ab of ref0 + ref1, c of ref2. Its weighted
// prediction is average_weighted_parallelograms(4 ab + w (ab - 2 c)) (predict_weighted for every
// weight) and its bend ab - 2 c (prediction_bend): one pass over the parallelograms for both.
struct ParallelogramSums {
  int64_t ab = 0, c = 0;
};
inline ParallelogramSums parallelogram_sums(const VertexPrediction& entry, const uint32_t* more_refs,
                                            const int32_t* values, uint32_t stride) {
  auto at = [&](uint32_t row) { return int64_t(values[size_t(row) * stride]); };
  ParallelogramSums sums{at(entry.ref[0]) + at(entry.ref[1]), at(entry.ref[2])};
  const uint32_t* m = more_refs + entry.more;
  for (uint32_t i = 1; i < entry.parallelograms; ++i, m += 3) {
    sums.ab += at(m[0]) + at(m[1]);
    sums.c += at(m[2]);
  }
  return sums;
}
inline int64_t weighted_prediction(const ParallelogramSums& sums, uint32_t parallelograms, uint32_t weight) {
  return average_weighted_parallelograms(4 * sums.ab + int64_t(weight) * (sums.ab - 2 * sums.c), parallelograms);
}

// `more_refs` is the plan's (entries with several parallelograms average them all, rounded).
inline int64_t predict_weighted(const VertexPrediction& entry, const uint32_t* more_refs, const int32_t* values,
                                uint32_t stride, uint32_t weight) {
  if (entry.kind != PredictorKind::parallelogram) return predict_value(entry, values, stride);
  return weighted_prediction(parallelogram_sums(entry, more_refs, values, stride), entry.parallelograms, weight);
}

// The predictions of all K coefficients of one entry's row at once (predict_weighted for each k;
// they read only earlier rows). `values` is the V x K matrix, `weights` K, `out` K.
inline void predict_row(const VertexPrediction& entry, const uint32_t* more_refs, const int32_t* values, uint32_t K,
                        const uint8_t* weights, int64_t* out) {
  const int32_t* a = values + size_t(entry.ref[0]) * K;
  const int32_t* b = values + size_t(entry.ref[1]) * K;
  const int32_t* c = values + size_t(entry.ref[2]) * K;
  switch (entry.kind) {
    case PredictorKind::zero:
      for (uint32_t k = 0; k < K; ++k) out[k] = 0;
      return;
    case PredictorKind::copy:
      for (uint32_t k = 0; k < K; ++k) out[k] = a[k];
      return;
    case PredictorKind::midpoint:
      for (uint32_t k = 0; k < K; ++k) out[k] = (int64_t(a[k]) + b[k]) >> 1;
      return;
    case PredictorKind::linear:
      for (uint32_t k = 0; k < K; ++k) out[k] = 2 * int64_t(a[k]) - b[k];
      return;
    case PredictorKind::parallelogram:
      break;
  }
  if (entry.parallelograms == 1) {
    for (uint32_t k = 0; k < K; ++k) {
      const int64_t ab = int64_t(a[k]) + b[k];
      out[k] = weights[k] == kMaxParallelogramWeight ? ab - c[k]
                                                     : (4 * ab + int64_t(weights[k]) * (ab - 2 * int64_t(c[k])) + 4) >> 3;
    }
    return;
  }
  for (uint32_t k = 0; k < K; ++k) out[k] = predict_weighted(entry, more_refs, values + k, K, weights[k]);
}

// Sign context of a coefficient's residual: the sign of its prediction and the sign of the bend
// (the full parallelograms minus the edge midpoints, 0 for other predictor kinds), 3 x 3 values.
// Measured: the residual's sign follows both (predictions overshoot in magnitude; the weighted
// parallelogram under- or over-shoots the bend), ~8-12 % fewer sign bits.
inline int sign_context(int64_t prediction, int64_t bend) {
  return 3 * (int(prediction > 0) - int(prediction < 0) + 1) + int(bend > 0) - int(bend < 0) + 1;
}
// The bend of coefficient column `values` (stride as in predict_value): sum over the entry's
// parallelograms of ref0 + ref1 - 2 ref2; its sign is what sign_context reads.
inline int64_t prediction_bend(const VertexPrediction& entry, const uint32_t* more_refs, const int32_t* values,
                               uint32_t stride) {
  if (entry.kind != PredictorKind::parallelogram) return 0;
  const ParallelogramSums sums = parallelogram_sums(entry, more_refs, values, stride);
  return sums.ab - 2 * sums.c;
}
inline uint32_t bend_activity_of(uint32_t parallelograms, int64_t bend, int shift);
// How strongly the surface bends at this coefficient (|prediction_bend| above the residual
// shift, per parallelogram), added to the neighbours' residual magnitudes of the activity
// context: the parallelogram misses more where the field bends. Half of it (measured: 1 to 1/8
// of it all help, 1/2 most: horse -0.5 %, cow and chicken -0.15 %).
// `bend`: the entry's prediction_bend (callers that already have it pass it).
inline uint32_t bend_activity(const VertexPrediction& entry, int64_t bend, int shift) {
  return entry.kind == PredictorKind::parallelogram ? bend_activity_of(entry.parallelograms, bend, shift) : 0;
}
inline uint32_t bend_activity(const VertexPrediction& entry, const uint32_t* more_refs, const int32_t* values,
                              uint32_t stride, int shift) {
  return bend_activity(entry, prediction_bend(entry, more_refs, values, stride), shift);
}
// The same from the bend of a parallelogram entry with this many parallelograms (a count known
// at compile time folds the table away).
inline uint32_t bend_activity_of(uint32_t parallelograms, int64_t bend, int shift) {
  // log2 of the parallelogram count, rounded (3 counts as 4: a context needs no exact mean).
  static constexpr int kPerParallelogram[kMaxParallelograms + 1] = {0, 0, 1, 2, 2};
  const uint64_t m = (uint64_t(bend < 0 ? -bend : bend) >> shift) >> (kPerParallelogram[parallelograms] + 1);
  return uint32_t(m < 255 ? m : 255);
}

// sign_context of every coefficient of a row, `predictions` from predict_row.
inline void sign_contexts_of_row(const VertexPrediction& entry, const uint32_t* more_refs, const int32_t* values,
                                 uint32_t K, const int64_t* predictions, uint8_t* out) {
  for (uint32_t k = 0; k < K; ++k)
    out[k] = uint8_t(sign_context(predictions[k], prediction_bend(entry, more_refs, values + k, K)));
}

// How many earlier rows a predictor reads (the residual context looks at theirs).
inline uint32_t reference_count(PredictorKind kind) {
  switch (kind) {
    case PredictorKind::zero: return 0;
    case PredictorKind::copy: return 1;
    case PredictorKind::midpoint:
    case PredictorKind::linear: return 2;
    case PredictorKind::parallelogram: return 3;
  }
  return 0;
}

// Context for the residual models: parallelogram residuals are much smaller than the others.
inline int prediction_context(PredictorKind kind) { return kind == PredictorKind::parallelogram ? 0 : 1; }
inline constexpr int kPredictionContexts = 2;

}  // namespace coddyac::geometry
