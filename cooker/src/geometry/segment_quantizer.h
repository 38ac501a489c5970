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
#include <span>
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
  std::vector<uint8_t> periodic;                        // K + 1: 1 where predicted one period earlier
  std::vector<uint8_t> shifts;                          // K + 1: residual shifts, mean first
  uint32_t period = 0;                                  // frames, 0 none (TrajectoryPca::period)
  std::vector<double> coefficient_energy;               // K: |C_k|^2 the steps were set for
};

// Coefficients, quantized (depends on K, D and the prediction plan).
struct QuantizedCoefficients {
  uint32_t basis_count = 0;
  float step = 1.0f;
  std::vector<int32_t> values;   // V x K, row-major, rows in input vertex order
  std::vector<uint8_t> weights;  // K: parallelogram weight per coefficient (vertex_prediction.h)
  std::vector<uint8_t> shifts;   // K: residual shift per coefficient (residual_coding.h)
  std::vector<uint16_t> fit_scales;  // K: the row fit's scale per coefficient (row_fit.h)
  uint8_t fit_streams = 0;  // bit s: stream s refines its predictions by the row fit (geometry_format.h)
  geometry::StreamLayout layout;  // the independent coder streams' coefficient blocks (geometry_format.h)
  // V x K: 1 where the value's residual's context magnitude is not 0, else 0 (with the value, its
  // smoothing_class, coefficient_smoothing.h); empty when the values were rounded without coding
  // (lambda 0).
  std::vector<uint8_t> classes;
  // K x kSmoothingClasses strengths the decoder smooths with (choose_smoothing); empty: none.
  std::vector<uint8_t> smoothing;
  // The coefficient residuals' bits under the coder's models as the quantizer chose them (0 with
  // lambda 0): what choose_smoothing weighs its header against.
  double estimated_bits = 0.0;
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
// The mean and basis values of quantize_basis with lambda 0 (rounded to nearest), without the
// temporal predictors and shifts that only a writer needs: for error estimates
// (refit_to_quantized_basis), at a fraction of the cost.
Result<QuantizedBasis> round_basis(const TrajectoryPca& pca, uint32_t basis_count, double basis_step);
// `streams` 0: choose_stream_count.
// Closed loop in coding order: every prediction uses the values already chosen, exactly what the
// decoder will have, so the error of each value is below one step (half a step with lambda 0).
// `targets` (V x K, in pca.projections' units): the values to quantize instead of the PCA's
// projections (refit_to_quantized_basis).
Result<QuantizedCoefficients> quantize_coefficients(const TrajectoryPca& pca, uint32_t basis_count,
                                                    double coefficient_step,
                                                    const geometry::VertexPredictionPlan& plan,
                                                    double lambda = kCoefficientLambda, uint32_t streams = 0,
                                                    const Eigen::MatrixXd* targets = nullptr,
                                                    uint8_t fit_streams = geometry::kFitInEveryStream);

// `version` geometry::kVersion, or 7 (tests of the decoder's older versions: no period, so the
// basis must have none).
std::vector<uint8_t> write_segment(const TrajectoryPca& pca, const QuantizedBasis& basis,
                                   const QuantizedCoefficients& coefficients,
                                   const geometry::VertexPredictionPlan& plan, uint8_t version = geometry::kVersion);

// The byte size of each stream of a segment write_segment wrote (geometry_format.h), S entries.
std::vector<size_t> stream_sizes(std::span<const uint8_t> segment);

// The streams where the row fit pays: those at least kMinFitSaving smaller with the fit
// (`with_fit`, stream_sizes of a segment written with the fit in every stream) than without it
// (`without_fit`, in none). Streams share nothing (models, contexts, the fit), so for the same
// values and stream layout a segment written with this choice has, stream by stream, the bytes
// of the run that named it. Sizes of different stream counts: all streams or none, by the totals.
uint8_t streams_where_the_fit_pays(const std::vector<size_t>& with_fit, const std::vector<size_t>& without_fit);
// The fit makes a stream's decoding 1.2 to 1.7 times as slow (AVX2; 1.5 to 2.5 without): below
// this share of the stream's bytes the time is worth more than the bytes. Measured on the
// shared sequences: where the fit pays it saves 8 to 18 % of a stream (the low coefficients of
// horse, cow and chicken, the high ones of cow and chicken); horse's high coefficients it made
// 0 to 1.3 % smaller, and its files come out as small without it there.
inline constexpr double kMinFitSaving = 0.02;

// The segment exactly as decode_geometry returns it for these values (smoothed over `plan`'s
// neighbours by coefficients.smoothing).
DecodedSegment dequantized_segment(const TrajectoryPca& pca, const QuantizedBasis& basis,
                                   const QuantizedCoefficients& coefficients, const geometry::VertexPredictionPlan& plan);

// Chooses the decoder's smoothing strengths (coefficient_smoothing.h) for these values: per
// coefficient and class, the least-squares strength toward `targets` (as in quantize_coefficients;
// nullptr: the PCA's projections), rounded to the format's sixteenths. Sets
// coefficients.smoothing, unless there are no classes or the smoothing does not pay for its 2K
// header bytes (smoothing_pays, with `other_error` the segment's error besides the
// coefficients'), and returns the coefficient error terms of the values as the decoder will
// have them (as coefficient_error_terms).
std::vector<double> choose_smoothing(const TrajectoryPca& pca, const QuantizedBasis& basis,
                                     QuantizedCoefficients& coefficients, const geometry::VertexPredictionPlan& plan,
                                     const Eigen::MatrixXd* targets = nullptr, double other_error = 0.0);

// Whether removing `removed` of a segment's squared error `error` is worth `header_bytes` more,
// for coefficients coded in `coefficient_bits`. At the rates Coddyac works at, a file's size goes
// as its KG error to the power -0.5 (measured on horse: +-10 % of the target moves the size by
// -+5 %), so as the squared error to the power -0.25: removing a share r of the error is worth
// about r / 4 of the bits once the rate control has grown the steps to the target. A quarter of
// that is required: small meshes with small gains came out larger with the smoothing than without
// (with r / 4 Fox, MorphStressTest and AnimatedMorphSphere by 0.1 to 0.7 %; with r / 8, four
// strengths per coefficient, MorphStressTest by 0.2 %); with r / 16 none does, and the shared
// sequences, where it removes 9 to 26 % of the coefficient error, keep it with a wide margin.
inline bool smoothing_pays(double removed, double error, double coefficient_bits, size_t header_bytes) {
  return error > 0.0 && (removed / error) * coefficient_bits > 16.0 * 8.0 * double(header_bytes);
}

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
std::vector<double> coefficient_error_terms(const TrajectoryPca& pca, const QuantizedCoefficients& coefficients,
                                            const Eigen::MatrixXd* targets = nullptr);

// The coefficients that fit the data best with the quantized mean and basis (least squares, V x K
// in pca.projections' units), and the error terms that are left: the parts of the mean and basis
// errors that no coefficient can undo, those orthogonal to the quantized basis. A basis error is
// mostly noise, and the refitted coefficients absorb the share of it inside the span of the K
// vectors (about K / 3F), as they absorb the mean error's share. Measured: 0.3 to 0.8 % smaller
// files at the same error.
// The fit uses the PCA's view of the data, x_i = mean + p_i D + tail_i, and drops the tail's
// product with the basis error (second order); the encoder's exact check covers it.
// `targets` nullptr: the error terms only (O(K^2 F), no O(V K^2) refit).
ErrorTerms refit_to_quantized_basis(const TrajectoryPca& pca, const QuantizedBasis& basis, Eigen::MatrixXd* targets);

// The other half of the alternating fit: once the coefficients are quantized, the mean and basis
// that fit the data best for the coefficients the decoder will have (least squares over the rows
// [c_i 1], c_i smoothed and dequantized), quantized again with `basis_step` (as quantize_basis).
// The rate-distortion quantizer pulls values toward their predictions and the smoothing toward
// their neighbours, so the decoded coefficients are shrunken and mixed along directions a basis
// can stretch back: on horse at KG 0.2 % this removes 14 % of the squared error (cow 6 %), net
// of the basis's new rounding. The errors (|Y - Z W|^2 from Z^T Z and Z^T Y, plus the energy
// beyond the first K components) are exact but for two small terms: the data beyond the first K
// components is taken as orthogonal to the coefficients (measured: 2e-4 of the error), and the
// decoder's smoothing weights, which depend on the basis, as those of `basis` (1e-5). Costs a
// rank-(K + 1) update over V rows (Z^T Z) and a V x (K + 1) x K product (Z^T P). nullopt when the
// values leave the coder's range.
struct RefittedBasis {
  QuantizedBasis basis;
  double error = 0.0;         // the squared error with `basis` refitted
  double error_before = 0.0;  // the same measure with the `basis` given
};
std::optional<RefittedBasis> refit_basis_to_coefficients(const TrajectoryPca& pca, const QuantizedBasis& basis,
                                                         const QuantizedCoefficients& coefficients,
                                                         const geometry::VertexPredictionPlan& plan, double basis_step);

// A segment's values as the encoder writes them, by alternating fits: the mean and basis quantized
// (basis steps set by the PCA's energies), the coefficients refitted to them and quantized in
// closed loop; then `basis_refits` times the mean and basis refitted to the decoder's coefficients
// (refit_basis_to_coefficients, kept where that lowers the error), each refit after the first
// preceded by the coefficients refitted and quantized again for the current basis. The result of
// the last round that lowered the error, with its squared error (refit_basis_to_coefficients';
// with no refit the estimate from the error terms: truncation + the refit's terms + the
// coefficients' rounding). Measured at KG 0.2 %, whole files: one refit took horse from 63,378 to
// 61,611 bytes, cow from 122,538 to 120,579, chicken from 90,457 to 89,436; the second (another
// quantization of the coefficients; rate_control.cpp does it for the winner only) to 60,375,
// 119,462 and 88,708. A third changes nothing.
inline constexpr int kBasisRefits = 2;
struct QuantizedSegment {
  QuantizedBasis basis;
  QuantizedCoefficients coefficients;
  double error = 0.0;
};
Result<QuantizedSegment> quantize_segment(const TrajectoryPca& pca, uint32_t basis_count, double coefficient_step,
                                          double basis_step, const geometry::VertexPredictionPlan& plan,
                                          uint8_t fit_streams = geometry::kFitInEveryStream,
                                          int basis_refits = kBasisRefits);
// Total coefficient error term for rounding to nearest at this step (what lambda 0 would give),
// without storing anything; nullopt when the step is too small for the coder's range.
std::optional<double> rounded_coefficient_error(const TrajectoryPca& pca, uint32_t basis_count,
                                                double coefficient_step);

}  // namespace coddyac::cooker::geometry_detail
