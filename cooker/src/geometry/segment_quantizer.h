// Quantization of a PCA model to what the decoder will see, and the bitstream writer.
//
// Scaling: the stored basis has unit RMS per frame (|b_k|^2 = F), so a coefficient is in model
// units and an error e in it moves the vertex by e (RMS over frames). The coefficient step is
// D * diagonal. The mean step is Q * diagonal; the basis step of component k is
// Q * diagonal / rms_k (rms_k = RMS of its coefficients), so that a basis error moves vertices by
// about as much as a mean error of the same Q. With these weights, high-rate theory puts the
// smallest file at a given error where V * Q^2 = F * D^2 (equal distortion per bit everywhere);
// the rate control searches around that ratio.
#pragma once

#include "geometry/trajectory_pca.h"

#include <coddyac/result.h>
#include <coddyac/segment.h>

#include "geometry/geometry_format.h"
#include "geometry/vertex_prediction.h"

#include <cstdint>
#include <vector>

namespace coddyac::cooker::geometry_detail {

// Mean and basis, quantized (depends on K and Q only).
struct QuantizedBasis {
  uint32_t basis_count = 0;
  float mean_step = 1.0f;
  std::vector<float> basis_steps;                  // K
  std::vector<int32_t> mean;                       // 3F
  std::vector<int32_t> basis;                      // K x 3F
  std::vector<geometry::TemporalPredictor> predictors;  // K + 1: mean first
};

// Coefficients, quantized (depends on K and D only).
struct QuantizedCoefficients {
  uint32_t basis_count = 0;
  float step = 1.0f;
  std::vector<int32_t> values;  // V x K, row-major, rows in input vertex order
};

// Fails (invalid_argument) when a step is so small that values leave the coder's range.
Result<QuantizedBasis> quantize_basis(const TrajectoryPca& pca, uint32_t basis_count, double basis_step);
Result<QuantizedCoefficients> quantize_coefficients(const TrajectoryPca& pca, uint32_t basis_count,
                                                    double coefficient_step);

std::vector<uint8_t> write_segment(const TrajectoryPca& pca, const QuantizedBasis& basis,
                                   const QuantizedCoefficients& coefficients,
                                   const geometry::VertexPredictionPlan& plan);

// The segment exactly as decode_geometry returns it for these values.
DecodedSegment dequantized_segment(const TrajectoryPca& pca, const QuantizedBasis& basis,
                                   const QuantizedCoefficients& coefficients);

// Squared reconstruction error estimated from the quantization errors, without reconstructing:
// tail energy + V |dm|^2 + F sum_k |dC_k|^2 + sum_k |C_k|^2 |dB_k|^2 (cross terms of independent
// quantization noises dropped). Exact up to those terms; the encoder confirms by decoding.
struct ErrorTerms {
  double mean = 0.0;
  std::vector<double> basis;         // per component
  std::vector<double> coefficients;  // per component
};
ErrorTerms basis_error_terms(const TrajectoryPca& pca, const QuantizedBasis& basis);
std::vector<double> coefficient_error_terms(const TrajectoryPca& pca, const QuantizedCoefficients& coefficients);

}  // namespace coddyac::cooker::geometry_detail
