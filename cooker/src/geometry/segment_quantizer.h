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
#include <optional>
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
  std::vector<uint8_t> shifts;                          // K + 1: residual shifts, mean first
  std::vector<double> coefficient_energy;               // K: |C_k|^2 the steps were set for
};

// Coefficients, quantized (depends on K, D and the prediction plan).
struct QuantizedCoefficients {
  uint32_t basis_count = 0;
  float step = 1.0f;
  std::vector<int32_t> values;   // V x K, row-major, rows in input vertex order
  std::vector<uint8_t> weights;  // K: parallelogram weight per coefficient (vertex_prediction.h)
  std::vector<uint8_t> shifts;   // K: residual shift per coefficient (residual_coding.h)
  uint32_t streams = 1;          // independent coder streams (geometry_format.h StreamLayout)
};

// How many independent streams a segment is coded in: one for small segments (each stream costs
// ~9 bytes and splits the row contexts), up to geometry::kMaxStreams for large ones, where the
// decoder runs them interleaved or on several threads.
uint32_t choose_stream_count(uint32_t vertex_count, uint32_t frame_count, uint32_t basis_count);


// Rate-distortion trade-off of the coefficient quantizer, in bits per squared step: each value is
// the one of its two nearest levels minimising bits + lambda (x - q)^2, x in steps, the bits
// from the coder's models as they will be at that point. High-rate theory puts the slope of an
// entropy coded uniform quantizer at 6 / ln 2 ~ 8.7 bits per squared step; measured on the
// shared sequences (with the rate control re-fitting the step) 8 to 16 do best, 4 and below
// lose. 0 rounds to nearest.
inline constexpr double kCoefficientLambda = 10.0;

// Fails (invalid_argument) when a step is so small that values leave the coder's range.
// The mean and basis values get the same rate-distortion choice as the coefficients (along time).
// A basis error moves vertices in proportion to the coefficients that multiply it: with
// `coefficient_energy` (|C_k|^2 of the quantized coefficients, coefficient_energies) the steps
// follow what the decoder will really multiply (the rate-distortion quantizer zeroes many small
// coefficients), else the PCA's energies.
Result<QuantizedBasis> quantize_basis(const TrajectoryPca& pca, uint32_t basis_count, double basis_step,
                                      double lambda = kCoefficientLambda,
                                      const std::vector<double>* coefficient_energy = nullptr);
// `streams` 0: choose_stream_count.
// Closed loop in coding order: every prediction uses the values already chosen, exactly what the
// decoder will have, so the error of each value is below one step (half a step with lambda 0).
Result<QuantizedCoefficients> quantize_coefficients(const TrajectoryPca& pca, uint32_t basis_count,
                                                    double coefficient_step,
                                                    const geometry::VertexPredictionPlan& plan,
                                                    double lambda = kCoefficientLambda, uint32_t streams = 0);

std::vector<uint8_t> write_segment(const TrajectoryPca& pca, const QuantizedBasis& basis,
                                   const QuantizedCoefficients& coefficients,
                                   const geometry::VertexPredictionPlan& plan);

// The segment exactly as decode_geometry returns it for these values.
DecodedSegment dequantized_segment(const TrajectoryPca& pca, const QuantizedBasis& basis,
                                   const QuantizedCoefficients& coefficients);

// Sum over rows of the dequantized coefficient squared, per k.
std::vector<double> coefficient_energies(const QuantizedCoefficients& coefficients, uint32_t vertex_count);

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
// Total coefficient error term for rounding to nearest at this step (what lambda 0 would give),
// without storing anything; nullopt when the step is too small for the coder's range.
std::optional<double> rounded_coefficient_error(const TrajectoryPca& pca, uint32_t basis_count,
                                                double coefficient_step);

}  // namespace coddyac::cooker::geometry_detail
