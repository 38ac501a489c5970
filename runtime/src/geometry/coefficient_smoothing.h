// Smoothing of the decoded coefficients over the mesh: a post-filter, outside the prediction loop.
//
// Each coefficient field c_k (one value per vertex) is smooth over the surface where the motion is;
// quantization adds noise that is not, and the rate-distortion quantizer leaves many values at their
// prediction from the rows coded before them. After decoding, every neighbour of a vertex is known
// (also those coded after it), so the decoder moves each value toward the weighted mean of its
// mesh neighbours:
//   c'_vk = c_vk + a_{k, class} (sum_u w_vu c_uk / sum_u w_vu - c_vk)
// with the class by whether the value's residual was small (its context magnitude,
// residual_coding.h, is 0: the value is mostly its prediction) and whether the value itself is
// large (|q| > kLargeValue steps: the field is busy there), smoothing_class. The encoder fits each a by least
// squares against the values it wanted and sends it in sixteenths, 0 to 15 (four bits,
// geometry_format.h). Neighbour weights w_vu = 1 / max(|s_u - s_v|, step): inverse edge lengths
// on the segment's frame-averaged shape s, computed from the unsmoothed coefficients (a uniform
// mean smooths across irregular triangles by their vertex spacing instead of their size;
// measured on horse, inverse lengths remove a quarter more of the error).
//
// Measured at KG 0.2 %: it removes a quarter of horse's coefficient error (files 6 % smaller
// once the rate control has grown the steps), 9 % of chicken's (its files 0.9 % smaller); the
// encoder keeps it per segment only where it pays for its header (docs/design.md).
//
// Every operation is a float operation in a fixed order (no reassociation, no contraction:
// -ffp-contract=off): the encoder's model of the decoder (dequantized_segment) gives the same bits.
#pragma once

#include <coddyac/connectivity.h>
#include <coddyac/segment.h>

#include <cstdint>
#include <span>
#include <vector>

namespace coddyac::geometry {

inline constexpr int kSmoothingClasses = 4;
// Measured, least-squares strengths at KG 0.2 %: the value-size split removes 26.3 % instead of
// 25.6 % of horse's coefficient error, 9.3 % instead of 7.1 % of chicken's, 14.5 % instead of
// 12.0 % of cow's (|q| > 1 or > 4 did about as well; four value sizes, 8 classes, another 0.5 to
// 1.5 % for twice the header).
inline constexpr int32_t kLargeValue = 2;
// 0: small residual, small value; 1: residual not small; + 2 for a large value.
inline int smoothing_class(uint8_t residual_magnitude, int32_t value) {
  return int(residual_magnitude != 0) + 2 * int(uint32_t(value + kLargeValue) > uint32_t(2 * kLargeValue));
}
// Strengths are a = s / 16, s in 0 .. 15: least-squares strengths on horse lie in 0 to 0.85
// (sharpening, a < 0, is not offered), and a sixteenth's rounding loses under 3 % of a
// strength's gain.
inline constexpr float kSmoothingUnit = 1.0f / 16.0f;
inline constexpr uint8_t kMaxSmoothingStrength = 15;

// Each row's distinct neighbour rows over the connectivity's proper triangles (rows: input
// vertices; decoded copies of one row share its neighbours), ascending, the lowest
// kMaxRowNeighbours of them: rows[offsets[v] .. offsets[v + 1]). The cap bounds the smoothing's
// work by kMaxRowNeighbours multiply-adds per coefficient whatever a connectivity says (real
// meshes have 5 to 7 neighbours per vertex, rarely over 12).
inline constexpr uint32_t kMaxRowNeighbours = 16;
struct RowNeighbours {
  std::vector<uint32_t> offsets;  // row_count + 1
  std::vector<uint32_t> rows;
};
// `connectivity` must satisfy build_vertex_prediction's checks (indices in range).
RowNeighbours build_row_neighbours(const DecodedConnectivity& connectivity);

// The weight of each neighbour entry (parallel to RowNeighbours::rows): inverse edge length on the
// frame-averaged shape of the segment whose unsmoothed coefficients (V x K) and basis (K x 3F)
// these are, lengths floored at `step` (> 0).
std::vector<float> neighbour_weights(const RowNeighbours& neighbours, std::span<const float> coefficients,
                                     std::span<const float> basis, uint32_t basis_count, uint32_t frame_count,
                                     float step);

// For every value, the weighted mean of its neighbours' values minus the value (0 for a row
// without neighbours): `out` gets V x K floats.
void neighbour_differences(const RowNeighbours& neighbours, std::span<const float> weights, uint32_t basis_count,
                           std::span<const float> coefficients, std::span<float> out);

// Whether any strength is non-zero (otherwise the smoothing is the identity and is skipped).
bool smoothing_active(std::span<const uint8_t> strengths);

// Applies the smoothing in place to the V x K `coefficients`, `differences` their
// neighbour_differences (V x K): the encoder's evaluation of strengths it is fitting. `strengths`
// is K x kSmoothingClasses (k-major, each at most kMaxSmoothingStrength). The values' classes
// (smoothing_class) come from `residuals`, V x K bytes, 0 where the residual was small (the
// encoder's 0/1 classes, the decoder's context magnitudes), and `values`, the quantized values.
void apply_smoothing(std::span<const float> differences, std::span<const uint8_t> residuals,
                     std::span<const int32_t> values, std::span<const uint8_t> strengths, uint32_t basis_count,
                     std::span<float> coefficients);

// The smoothing of one block of columns [first, first + columns) of a decoded segment, straight
// from the block's quantized values (V x columns, each standing for float(q) * step, as the
// unsmoothed coefficients are) and residual magnitudes: writes the smoothed values into the
// V x K `coefficients`. The same floats, in the same order, as neighbour_differences and
// apply_smoothing on the dequantized values, without a V x K array of differences: the decoder
// needs no memory beyond the weights.
void smooth_block(const RowNeighbours& neighbours, std::span<const float> weights, std::span<const int32_t> values,
                  std::span<const uint8_t> residuals, float step, std::span<const uint8_t> strengths,
                  uint32_t basis_count, uint32_t first, uint32_t columns, std::span<float> coefficients);

// The whole smoothing of a segment, from its unsmoothed coefficients (`step` their coefficient
// step, `residuals` and `values` V x K as in apply_smoothing): the weights, then smooth_block over
// all columns, the decoder's own code (the encoder's model of the decoder). Nothing when no
// strength is set. Throws std::bad_alloc when out of memory.
void smooth_segment(const RowNeighbours& neighbours, DecodedSegment& segment, float step,
                    std::span<const uint8_t> residuals, std::span<const int32_t> values,
                    std::span<const uint8_t> strengths);

}  // namespace coddyac::geometry
