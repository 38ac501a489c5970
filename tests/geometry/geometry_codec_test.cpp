// Round trip properties of the geometry codec (encode_geometry -> decode_geometry).
#include <coddyac/cooker/geometry_encoder.h>

#include "geometry/column_products.h"
#include "geometry/encoder_common.h"
#include "geometry/geometry_decoder.h"
#include "geometry/geometry_format.h"
#include "geometry/row_fit.h"
#include "geometry/segment_quantizer.h"
#include "geometry/segment_reconstruct.h"
#include "geometry/trajectory_pca.h"
#include "geometry/vertex_prediction.h"
#include "geometry_test_meshes.h"

#include <Eigen/Core>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <tuple>

namespace coddyac {
namespace {

using cooker::GeometryParams;
using cooker::SegmentFrames;

struct Fixture {
  test::GridMesh mesh;
  DecodedConnectivity connectivity;
  std::vector<float> positions;
  uint32_t frames = 0;
  SegmentFrames view() const { return {mesh.vertex_count, frames, positions}; }
};

Fixture make_fixture(uint32_t width, uint32_t height, uint32_t frames, uint32_t isolated = 0,
                     std::vector<uint32_t> cuts = {}) {
  Fixture f;
  f.mesh = test::make_grid(width, height, isolated);
  f.connectivity = test::make_connectivity(f.mesh.triangles, f.mesh.vertex_count, cuts);
  f.frames = frames;
  f.positions = test::animate_grid(f.mesh, frames);
  return f;
}

std::vector<float> reconstruct_all(const DecodedSegment& s) {
  std::vector<float> out(size_t(s.frame_count) * s.vertex_count * 3);
  for (uint32_t f = 0; f < s.frame_count; ++f)
    s.reconstruct_frame(f, std::span<float>(&out[size_t(f) * s.vertex_count * 3], size_t(s.vertex_count) * 3));
  return out;
}

float read_f32(const std::vector<uint8_t>& bytes, size_t at) {
  uint32_t bits = geometry::read_u32(&bytes[at]);
  float v;
  std::memcpy(&v, &bits, 4);
  return v;
}

// Independent KG error: straight from the definition, centroid of each original frame.
double reference_kg(const std::vector<float>& original, const std::vector<float>& decoded, uint32_t V, uint32_t F) {
  double num = 0, den = 0;
  for (uint32_t f = 0; f < F; ++f) {
    double c[3] = {0, 0, 0};
    for (uint32_t i = 0; i < V; ++i)
      for (int a = 0; a < 3; ++a) c[a] += original[(size_t(f) * V + i) * 3 + a] / double(V);
    for (uint32_t i = 0; i < V; ++i)
      for (int a = 0; a < 3; ++a) {
        size_t j = (size_t(f) * V + i) * 3 + a;
        num += (double(original[j]) - decoded[j]) * (double(original[j]) - decoded[j]);
        den += (original[j] - c[a]) * (original[j] - c[a]);
      }
  }
  return 100.0 * std::sqrt(num / den);
}

TEST(GeometryCodec, DecodedPositionsWithinTheBoundTheStepsImply) {
  // With K = full rank nothing is truncated, so every coordinate's error is bounded by the
  // quantization steps: |dm| + sum_k (|dc_k| |b'_k| + |c_k| |db_k|), each |d| <= step / 2 except
  // |dc_k| <= step (the rate-distortion quantizer picks either of the two nearest levels).
  Fixture fx = make_fixture(9, 7, 12);
  auto encoded = cooker::encode_geometry(fx.view(), fx.connectivity, {64, 1.0 / 512, 1.0 / 1024});
  ASSERT_TRUE(encoded) << encoded.error().describe();
  auto decoded = decode_geometry(encoded->bytes, fx.connectivity);
  ASSERT_TRUE(decoded) << decoded.error().describe();
  const DecodedSegment& s = *decoded;
  const uint32_t K = s.basis_count, V = s.vertex_count, F = s.frame_count;
  EXPECT_EQ(K, std::min<uint32_t>(V - 1, 3 * F));
  const float coefficient_step = read_f32(encoded->bytes, 20), mean_step = read_f32(encoded->bytes, 24);
  std::vector<float> steps(K);
  for (uint32_t k = 0; k < K; ++k) steps[k] = read_f32(encoded->bytes, geometry::kFixedHeaderBytes + 4 * k);
  const std::vector<float> p = reconstruct_all(s);
  for (uint32_t f = 0; f < F; ++f)
    for (uint32_t i = 0; i < V; ++i)
      for (int a = 0; a < 3; ++a) {
        double bound = mean_step / 2.0;
        for (uint32_t k = 0; k < K; ++k) {
          double c = s.coefficients[size_t(i) * K + k], b = s.basis[size_t(k) * 3 * F + 3 * f + a];
          bound += coefficient_step * std::fabs(b) + (std::fabs(c) + coefficient_step) * steps[k] / 2.0;
        }
        size_t j = (size_t(f) * V + i) * 3 + size_t(a);
        ASSERT_LE(std::fabs(double(p[j]) - fx.positions[j]), bound * 1.001 + 1e-5) << "frame " << f << " vertex " << i;
      }
}

TEST(GeometryCodec, ReportedKgErrorEqualsIndependentRecomputation) {
  Fixture fx = make_fixture(20, 15, 30, 3);
  auto encoded = cooker::encode_geometry(fx.view(), fx.connectivity, {8, 1.0 / 256, 1.0 / 512});
  ASSERT_TRUE(encoded) << encoded.error().describe();
  auto decoded = decode_geometry(encoded->bytes, fx.connectivity);
  ASSERT_TRUE(decoded);
  std::vector<float> p = reconstruct_all(*decoded);
  double reference = reference_kg(fx.positions, p, fx.mesh.vertex_count, fx.frames);
  EXPECT_GT(reference, 0.0);
  EXPECT_NEAR(encoded->kg_error_percent, reference, 1e-9 * reference);
  EXPECT_NEAR(cooker::kg_error_percent(fx.positions, p, fx.mesh.vertex_count, fx.frames), reference,
              1e-9 * reference);
  double max_error = 0;
  for (size_t i = 0; i < p.size() / 3; ++i) {
    double d = 0;
    for (int a = 0; a < 3; ++a) d += (double(p[3 * i + a]) - fx.positions[3 * i + a]) * (double(p[3 * i + a]) - fx.positions[3 * i + a]);
    max_error = std::max(max_error, std::sqrt(d));
  }
  EXPECT_NEAR(encoded->max_error, max_error, 1e-9);
  EXPECT_EQ(encoded->params.basis_count, 8u);
}

TEST(GeometryCodec, FullRankWithTinyStepsReproducesTheInput) {
  Fixture fx = make_fixture(6, 5, 8, 2, {7});
  auto encoded = cooker::encode_geometry(fx.view(), fx.connectivity, {1000, 1e-7, 1e-7});
  ASSERT_TRUE(encoded) << encoded.error().describe();
  EXPECT_LT(encoded->max_error, 2e-5);  // the sheet spans ~2 units: float precision territory
  EXPECT_LT(encoded->kg_error_percent, 1e-3);
}

// Largest |exact - decoded| coefficient error over the first and the second half of the coding
// order, in steps.
struct CoefficientErrors {
  double first_half = 0, second_half = 0;
};
// Worst error in steps of the decoded coefficients against the values the encoder quantized
// (`exact_projections`, V x K in the PCA's units: its projections, or the refit's targets).
CoefficientErrors coefficient_errors(const Fixture& fx, const Eigen::MatrixXd& exact_projections,
                                     const std::vector<float>& coefficients, uint32_t K, double step) {
  auto plan = geometry::build_vertex_prediction(fx.connectivity);
  EXPECT_TRUE(plan);
  CoefficientErrors errors;
  for (size_t e = 0; e < plan->entries.size(); ++e) {
    uint32_t row = plan->entries[e].row;
    for (uint32_t k = 0; k < K; ++k) {
      double exact = exact_projections(row, k) / std::sqrt(double(fx.frames));
      double error = (std::fabs(exact - coefficients[size_t(row) * K + k]) - 1e-7 * std::fabs(exact)) / step;
      double& worst = e < plan->entries.size() / 2 ? errors.first_half : errors.second_half;
      worst = std::max(worst, error);
    }
  }
  return errors;
}

TEST(GeometryCodec, ClosedLoopCoefficientErrorStaysWithinOneStep) {
  // Prediction along the traversal uses the decoded values, so the error of every coefficient is
  // its own quantization error (one of its two nearest levels), wherever it is in the traversal:
  // no drift from the start of the traversal to its end. The values as the quantizer leaves them
  // for a basis (quantize_segment then refits the basis to them, and quantizes them again for the
  // refitted basis), written without the decoder's smoothing, a post-filter outside the loop.
  Fixture fx = make_fixture(30, 30, 16, 4, {100, 400});
  const double D = 1.0 / 300;
  const double Q = 1.0 / 2000;
  const uint32_t K = 10;
  using namespace cooker::geometry_detail;
  auto pca = compute_trajectory_pca(fx.view(), K, 1);
  auto plan = geometry::build_vertex_prediction(fx.connectivity);
  ASSERT_TRUE(plan);
  auto basis = quantize_basis(pca, K, Q);
  ASSERT_TRUE(basis);
  Eigen::MatrixXd targets;
  refit_to_quantized_basis(pca, *basis, &targets);
  auto coefficients = quantize_coefficients(pca, K, D, *plan, kCoefficientLambda, 0, &targets);
  ASSERT_TRUE(coefficients);
  ASSERT_TRUE(coefficients->smoothing.empty());
  const std::vector<uint8_t> bytes = write_segment(pca, *basis, *coefficients, *plan);
  auto decoded = decode_geometry(bytes, fx.connectivity);
  ASSERT_TRUE(decoded) << decoded.error().describe();
  ASSERT_EQ(decoded->basis_count, K);
  const float step = read_f32(bytes, 20);
  EXPECT_NEAR(step, D * pca.diagonal, 1e-6 * step);
  CoefficientErrors errors = coefficient_errors(fx, targets, decoded->coefficients, K, step);
  EXPECT_LE(errors.first_half, 1.0 + 1e-5);
  EXPECT_LE(errors.second_half, 1.0 + 1e-5);
  EXPECT_GT(errors.second_half, 0.5);  // the rate-distortion choice did move some values
}

TEST(GeometryCodec, WithoutRateDistortionTheErrorIsTheRoundingError) {
  // lambda 0: every value is the nearest level, so its error is at most half a step.
  Fixture fx = make_fixture(30, 30, 16, 4, {100, 400});
  using namespace cooker::geometry_detail;
  auto pca = compute_trajectory_pca(fx.view(), 10, 1);
  auto plan = geometry::build_vertex_prediction(fx.connectivity);
  ASSERT_TRUE(plan);
  auto basis = quantize_basis(pca, 10, 1.0 / 2000);
  auto coefficients = quantize_coefficients(pca, 10, 1.0 / 300, *plan, 0.0);
  ASSERT_TRUE(basis && coefficients);
  auto decoded = decode_geometry(write_segment(pca, *basis, *coefficients, *plan), fx.connectivity);
  ASSERT_TRUE(decoded) << decoded.error().describe();
  CoefficientErrors errors = coefficient_errors(fx, pca.projections, decoded->coefficients, 10, coefficients->step);
  EXPECT_LE(errors.first_half, 0.5 + 1e-5);
  EXPECT_LE(errors.second_half, 0.5 + 1e-5);
  EXPECT_GT(errors.second_half, 0.3);
}

TEST(GeometryCodec, EncoderModelOfTheDecoderIsExact) {
  // The rate control trusts dequantized_segment; it must equal what decode_geometry returns.
  Fixture fx = make_fixture(12, 10, 20, 1, {30});
  using namespace cooker::geometry_detail;
  auto pca = compute_trajectory_pca(fx.view(), 6, 1);
  auto basis = quantize_basis(pca, 6, 1.0 / 700);
  auto plan = geometry::build_vertex_prediction(fx.connectivity);
  ASSERT_TRUE(plan);
  auto coefficients = quantize_coefficients(pca, 6, 1.0 / 300, *plan);
  ASSERT_TRUE(basis && coefficients);
  auto bytes = write_segment(pca, *basis, *coefficients, *plan);
  auto decoded = decode_geometry(bytes, fx.connectivity);
  ASSERT_TRUE(decoded) << decoded.error().describe();
  DecodedSegment model = dequantized_segment(pca, *basis, *coefficients, *plan);
  EXPECT_EQ(decoded->mean, model.mean);
  EXPECT_EQ(decoded->basis, model.basis);
  EXPECT_EQ(decoded->coefficients, model.coefficients);
}

TEST(GeometryCodec, EveryStreamCountAndThreadCountDecodesTheSameValues) {
  // The coefficients and temporal vectors split over S independent streams (coefficient blocks) decode to
  // exactly the values the encoder chose, for every S, on one thread or several; the streams
  // change the row contexts, not the values (lambda 0: the values do not depend on the models).
  Fixture fx = make_fixture(30, 24, 40, 2, {100});
  using namespace cooker::geometry_detail;
  auto pca = compute_trajectory_pca(fx.view(), 9, 1);
  auto basis = quantize_basis(pca, 9, 1.0 / 3000);
  auto plan = geometry::build_vertex_prediction(fx.connectivity);
  ASSERT_TRUE(plan && basis);
  std::vector<float> first_coefficients;
  for (uint32_t S = 1; S <= geometry::kMaxStreams; ++S) {
    auto coefficients = quantize_coefficients(pca, 9, 1.0 / 1500, *plan, 0.0, S);
    ASSERT_TRUE(coefficients);
    ASSERT_EQ(coefficients->layout.streams, S);
    // The blocks cover every coefficient once, in order, none empty.
    EXPECT_EQ(coefficients->layout.first[0], 0u);
    EXPECT_EQ(coefficients->layout.first[S], 9u);
    for (uint32_t s = 0; s < S; ++s) EXPECT_LT(coefficients->layout.first[s], coefficients->layout.first[s + 1]);
    auto bytes = write_segment(pca, *basis, *coefficients, *plan);
    ASSERT_EQ(bytes[5], S);
    DecodedSegment model = dequantized_segment(pca, *basis, *coefficients, *plan);
    if (S == 1) first_coefficients = model.coefficients;
    EXPECT_EQ(model.coefficients, first_coefficients) << S << " streams";
    for (uint32_t threads : {1u, 2u, 3u, 8u}) {
      GeometryLimits limits;
      limits.threads = threads;
      auto decoded = decode_geometry(bytes, *plan, limits);
      ASSERT_TRUE(decoded) << S << " streams, " << threads << " threads: " << decoded.error().describe();
      EXPECT_EQ(decoded->mean, model.mean) << S << " streams, " << threads << " threads";
      EXPECT_EQ(decoded->basis, model.basis) << S << " streams, " << threads << " threads";
      EXPECT_EQ(decoded->coefficients, model.coefficients) << S << " streams, " << threads << " threads";
    }
  }
}

TEST(GeometryCodec, LargeSegmentsUseTwoStreamsAndDecodeOnTwoThreads) {
  // The encoder splits segments above choose_stream_count's threshold; a two-thread decode of
  // a real encode (rate-distortion quantization on) equals the one-thread decode bit for bit.
  Fixture fx = make_fixture(60, 50, 40);
  auto encoded = cooker::encode_geometry(fx.view(), fx.connectivity, {16, 1.0 / 3000, 1.0 / 6000});
  ASSERT_TRUE(encoded) << encoded.error().describe();
  EXPECT_EQ(encoded->bytes[5], 2u);
  auto one = decode_geometry(encoded->bytes, fx.connectivity);
  GeometryLimits two_threads;
  two_threads.threads = 2;
  auto two = decode_geometry(encoded->bytes, fx.connectivity, two_threads);
  ASSERT_TRUE(one && two);
  EXPECT_EQ(one->coefficients, two->coefficients);
  EXPECT_EQ(one->basis, two->basis);
  EXPECT_EQ(one->mean, two->mean);
  // A stream size that overruns the payload is refused; one that moves the boundary is corrupt.
  const uint32_t K = encoded->params.basis_count;
  const size_t size_at = geometry::stream_sizes_offset(K, 2);
  std::vector<uint8_t> bad = encoded->bytes;
  geometry::write_u32(&bad[size_at], uint32_t(bad.size()));
  auto r = decode_geometry(bad, fx.connectivity, two_threads);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::truncated);
  bad = encoded->bytes;
  geometry::write_u32(&bad[size_at], geometry::read_u32(&bad[size_at]) - 1);
  EXPECT_FALSE(decode_geometry(bad, fx.connectivity, two_threads));
}

TEST(GeometryCodec, ErrorEstimateMatchesMeasuredError) {
  Fixture fx = make_fixture(25, 20, 40, 2);
  using namespace cooker::geometry_detail;
  auto pca = compute_trajectory_pca(fx.view(), 12, 1);
  auto basis = quantize_basis(pca, 12, 1.0 / 2000);
  auto plan = geometry::build_vertex_prediction(fx.connectivity);
  ASSERT_TRUE(plan);
  auto coefficients = quantize_coefficients(pca, 12, 1.0 / 800, *plan);
  ASSERT_TRUE(basis && coefficients);
  ErrorTerms terms = basis_error_terms(pca, *basis);
  std::vector<double> coefficient_terms = coefficient_error_terms(pca, *coefficients);
  double estimate = pca.tail_energy(12) + terms.mean;
  for (int k = 0; k < 12; ++k) estimate += terms.basis[k] + coefficient_terms[k];
  MeasuredError measured = measure_error(fx.view(), dequantized_segment(pca, *basis, *coefficients, *plan), 1);
  EXPECT_NEAR(estimate, measured.squared, 0.05 * measured.squared);
}

TEST(GeometryCodec, RefittedCoefficientsFitTheQuantizedBasisBest) {
  // With the coefficients unquantized, the refit to the quantized mean and basis leaves no more
  // error than the PCA's own coefficients (least squares), and its error terms predict that error.
  Fixture fx = make_fixture(20, 16, 30, 0);
  using namespace cooker::geometry_detail;
  const uint32_t K = 10;
  auto pca = compute_trajectory_pca(fx.view(), K, 1);
  auto basis = quantize_basis(pca, K, 1.0 / 300);  // coarse: a large basis error to absorb
  ASSERT_TRUE(basis);
  Eigen::MatrixXd targets;
  const ErrorTerms terms = refit_to_quantized_basis(pca, *basis, &targets);
  ASSERT_EQ(targets.rows(), Eigen::Index(pca.vertex_count));
  ASSERT_EQ(targets.cols(), Eigen::Index(K));
  QuantizedCoefficients unused;
  auto plan = geometry::build_vertex_prediction(fx.connectivity);
  ASSERT_TRUE(plan);
  auto squared_error = [&](const Eigen::MatrixXd& projections) {
    DecodedSegment segment = dequantized_segment(pca, *basis, unused, *plan);
    segment.coefficients.resize(size_t(pca.vertex_count) * K);
    for (uint32_t i = 0; i < pca.vertex_count; ++i)
      for (uint32_t k = 0; k < K; ++k)
        segment.coefficients[size_t(i) * K + k] = float(projections(i, k) / std::sqrt(double(pca.frame_count)));
    return measure_error(fx.view(), segment, 1).squared;
  };
  const double refitted = squared_error(targets);
  const double original = squared_error(pca.projections.leftCols(K));
  EXPECT_LT(refitted, 0.9 * original);  // a coarse basis: the refit must win clearly
  double estimate = pca.tail_energy(K) + terms.mean;
  for (double t : terms.basis) estimate += t;
  EXPECT_NEAR(estimate, refitted, 0.05 * refitted);
}

TEST(GeometryCodec, BasisRefittedToTheDecodedCoefficientsLowersTheErrorItPredicts) {
  // The rate-distortion quantizer pulls coefficients toward their predictions and the smoothing
  // toward their neighbours: a mean and basis refitted to what the decoder has leave less error,
  // after their own rounding too, and the function's two errors are those measured by decoding.
  // A coarse coefficient step, so that the coefficients' error dominates (measured: -17 %).
  Fixture fx = make_fixture(30, 24, 40);
  using namespace cooker::geometry_detail;
  const uint32_t K = 12;
  auto pca = compute_trajectory_pca(fx.view(), K, 1);
  auto plan = geometry::build_vertex_prediction(fx.connectivity);
  ASSERT_TRUE(plan);
  const double basis_step = 1.0 / 4000;
  auto basis = quantize_basis(pca, K, basis_step);
  ASSERT_TRUE(basis);
  Eigen::MatrixXd targets;
  refit_to_quantized_basis(pca, *basis, &targets);
  auto coefficients = quantize_coefficients(pca, K, 1.0 / 100, *plan, kCoefficientLambda, 0, &targets);
  ASSERT_TRUE(coefficients);
  choose_smoothing(pca, *basis, *coefficients, *plan, &targets);
  auto refit = refit_basis_to_coefficients(pca, *basis, *coefficients, *plan, basis_step);
  ASSERT_TRUE(refit);
  const double before = measure_error(fx.view(), dequantized_segment(pca, *basis, *coefficients, *plan), 1).squared;
  const double after =
      measure_error(fx.view(), dequantized_segment(pca, refit->basis, *coefficients, *plan), 1).squared;
  EXPECT_NEAR(refit->error_before, before, 0.01 * before);
  EXPECT_NEAR(refit->error, after, 0.01 * after);
  EXPECT_LT(after, 0.9 * before);
}

TEST(GeometryCodec, QuantizedSegmentEstimateMatchesMeasuredError) {
  Fixture fx = make_fixture(25, 20, 40, 2);
  using namespace cooker::geometry_detail;
  auto pca = compute_trajectory_pca(fx.view(), 12, 1);
  auto plan = geometry::build_vertex_prediction(fx.connectivity);
  ASSERT_TRUE(plan);
  auto segment = quantize_segment(pca, 12, 1.0 / 800, 1.0 / 2000, *plan);
  ASSERT_TRUE(segment) << segment.error().describe();
  MeasuredError measured = measure_error(fx.view(), dequantized_segment(pca, segment->basis, segment->coefficients, *plan), 1);
  EXPECT_NEAR(segment->error, measured.squared, 0.05 * measured.squared);
  // What write_segment writes decodes to exactly that model.
  auto decoded = decode_geometry(write_segment(pca, segment->basis, segment->coefficients, *plan), fx.connectivity);
  ASSERT_TRUE(decoded) << decoded.error().describe();
  EXPECT_EQ(decoded->coefficients, dequantized_segment(pca, segment->basis, segment->coefficients, *plan).coefficients);
}

// A grid whose rest shape is irregular (every vertex moved within its cell) under smooth motion
// and little noise: the parallelograms miss by the same offsets in every coefficient, which is
// what the row fit learns.
// `noise` > 0 adds Gaussian noise of that deviation to every coordinate: without it the motion
// has rank 8 (and so at most 8 PCA components).
Fixture make_irregular_fixture(uint32_t width, uint32_t height, uint32_t frames, float noise = 0.0f) {
  Fixture f = make_fixture(width, height, frames);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> jitter(-0.35f, 0.35f);
  std::normal_distribution<float> gauss(0.0f, noise > 0.0f ? noise : 1.0f);
  const uint32_t V = f.mesh.vertex_count;
  for (uint32_t v = 0; v < V; ++v) {
    const float u = (float(v % width) + jitter(rng)) / float(width - 1);
    const float w = (float(v / width) + jitter(rng)) / float(height - 1);
    for (uint32_t t = 0; t < frames; ++t) {
      const float a = 0.07f * float(t);
      float* q = &f.positions[(size_t(t) * V + v) * 3];
      q[0] = u + 0.1f * std::sin(2.0f * w + a);
      q[1] = w + 0.1f * std::cos(3.0f * u - a);
      q[2] = 0.3f * std::sin(3.0f * u + a) * std::cos(2.0f * w - 2.0f * a);
      if (noise > 0.0f)
        for (int c = 0; c < 3; ++c) q[c] += gauss(rng);
    }
  }
  return f;
}

TEST(GeometryCodec, RowFitOnAndOffBothDecodeExactly) {
  // The header flags tell the decoder whether the encoder refined its parallelogram predictions
  // (one stream here: bit 0); both ways the decoder reproduces the encoder's model.
  Fixture fx = make_irregular_fixture(30, 24, 24);
  using namespace cooker::geometry_detail;
  auto pca = compute_trajectory_pca(fx.view(), 12, 1);
  auto plan = geometry::build_vertex_prediction(fx.connectivity);
  ASSERT_TRUE(plan);
  size_t sizes[2] = {};
  for (bool row_fit : {false, true}) {
    auto segment = quantize_segment(pca, 12, 1.0 / 20000, 1.0 / 20000, *plan, row_fit ? geometry::kFitInEveryStream : 0);
    ASSERT_TRUE(segment) << segment.error().describe();
    auto bytes = write_segment(pca, segment->basis, segment->coefficients, *plan);
    ASSERT_EQ(bytes[5], 1);
    EXPECT_EQ(bytes[6], row_fit ? 1 : 0);
    auto decoded = decode_geometry(bytes, fx.connectivity);
    ASSERT_TRUE(decoded) << decoded.error().describe();
    EXPECT_EQ(decoded->coefficients, dequantized_segment(pca, segment->basis, segment->coefficients, *plan).coefficients);
    sizes[row_fit] = bytes.size();
  }
  // On an irregular mesh the refined predictions leave smaller residuals.
  EXPECT_LT(double(sizes[1]), 0.95 * double(sizes[0]));
}

TEST(GeometryCodec, TheScalarAndTheAvx2RowFitWriteAndReadTheSameFiles) {
  // The row fit runs in AVX2 code where the processor has it and in scalar code elsewhere: a file
  // cooked on either kind of machine must be byte for byte the same and decode to the same values
  // on both.
  if (geometry::row_fit_path() != geometry::RowFitPath::avx2) GTEST_SKIP() << "no AVX2 on this processor";
  struct RestorePath {
    ~RestorePath() { geometry::row_fit_path() = geometry::RowFitPath::avx2; }
  } restore;  // also when an assertion returns early: later tests run the processor's path
  Fixture fx = make_irregular_fixture(30, 24, 24);
  cooker::GeometryEncodeOptions always;
  always.row_fit = cooker::RowFit::always;
  std::vector<uint8_t> bytes[2];
  std::vector<float> coefficients[2][2];  // [cooked with][decoded with]
  for (geometry::RowFitPath path : {geometry::RowFitPath::scalar, geometry::RowFitPath::avx2}) {
    geometry::row_fit_path() = path;
    auto encoded = cooker::encode_geometry(fx.view(), fx.connectivity, {12, 1.0 / 20000, 1.0 / 20000}, always);
    ASSERT_TRUE(encoded) << encoded.error().describe();
    bytes[int(path)] = encoded->bytes;
  }
  for (int cooked = 0; cooked < 2; ++cooked)
    for (geometry::RowFitPath path : {geometry::RowFitPath::scalar, geometry::RowFitPath::avx2}) {
      geometry::row_fit_path() = path;
      auto decoded = decode_geometry(bytes[cooked], fx.connectivity);
      ASSERT_TRUE(decoded) << decoded.error().describe();
      coefficients[cooked][int(path)] = decoded->coefficients;
    }
  EXPECT_EQ(bytes[0][6], 1);  // one stream, with the fit
  EXPECT_EQ(bytes[0], bytes[1]);
  EXPECT_EQ(coefficients[0][0], coefficients[0][1]);
  EXPECT_EQ(coefficients[1][0], coefficients[1][1]);
  EXPECT_EQ(coefficients[0][0], coefficients[1][1]);
}

TEST(GeometryCodec, TheEncoderKeepsTheRowFitOnlyWhereItPays) {
  // Allowed the row fit, the encoder never writes more than without it: on the regular noisy grid
  // (ideal parallelograms, where the fit costs 1-5 %) it leaves the fit out, on the irregular one
  // at KG 0.05 % (where it saves ~7 %, more than kMinFitSaving) it keeps it.
  for (bool irregular : {false, true}) {
    Fixture fx = irregular ? make_irregular_fixture(30, 24, 16) : make_fixture(30, 24, 16);
    const double target = irregular ? 0.05 : 0.2;
    cooker::GeometryEncodeOptions with_fit, without_fit;
    without_fit.row_fit = cooker::RowFit::never;
    auto a = cooker::encode_geometry_for_error(fx.view(), fx.connectivity, target, with_fit);
    auto b = cooker::encode_geometry_for_error(fx.view(), fx.connectivity, target, without_fit);
    ASSERT_TRUE(a && b);
    EXPECT_LE(a->bytes.size(), b->bytes.size()) << (irregular ? "irregular" : "regular");
    EXPECT_LE(a->kg_error_percent, target);
    EXPECT_EQ(a->bytes[6], irregular ? 1 : 0) << (irregular ? "irregular" : "regular");  // one stream
    EXPECT_EQ(b->bytes[6], 0);
  }
  // RowFit::always keeps it even where it costs.
  Fixture fx = make_fixture(30, 24, 16);
  cooker::GeometryEncodeOptions always;
  always.row_fit = cooker::RowFit::always;
  auto forced = cooker::encode_geometry(fx.view(), fx.connectivity, {8, 1.0 / 3000, 1.0 / 3000}, always);
  ASSERT_TRUE(forced);
  EXPECT_EQ(forced->bytes[6], 1);
}

// A segment large enough for two coder streams, its PCA and plan, and the bytes written with the
// row fit in the streams `fit_streams` names.
struct TwoStreamSegment {
  Fixture fx = make_irregular_fixture(60, 48, 24, 1e-3f);  // 16 components: two streams
  cooker::geometry_detail::TrajectoryPca pca = cooker::geometry_detail::compute_trajectory_pca(fx.view(), 16, 1);
  geometry::VertexPredictionPlan plan = *geometry::build_vertex_prediction(fx.connectivity);
  struct Written {
    std::vector<uint8_t> bytes;
    std::vector<float> coefficients;  // as the encoder meant them
  };
  // `version` as write_segment takes it (7: without a period).
  Written write(uint8_t fit_streams, uint8_t version = geometry::kVersion) const {
    using namespace cooker::geometry_detail;
    TrajectoryPca without_period = pca;
    if (version < geometry::kFirstPeriodVersion) without_period.period = 0;
    // Without refitting the basis: a basis refitted to every stream's values would tie each
    // stream's bytes (the basis vectors it codes, and after a second refit its coefficients) to
    // the other streams' flags.
    auto segment = quantize_segment(without_period, 16, 1.0 / 20000, 1.0 / 20000, plan, fit_streams, 0);
    EXPECT_TRUE(segment) << segment.error().describe();
    if (!segment) return {};
    // Versions before the smoothing's carry none.
    if (version < geometry::kFirstSmoothingVersion) segment->coefficients.smoothing.clear();
    return {write_segment(without_period, segment->basis, segment->coefficients, plan, version),
            dequantized_segment(without_period, segment->basis, segment->coefficients, plan).coefficients};
  }
};

TEST(GeometryCodec, EachStreamHasItsOwnRowFitFlag) {
  // Streams share nothing, so the fit can be chosen stream by stream: a segment with the fit in
  // stream 0 only has stream 0's bytes of the run with the fit everywhere and stream 1's of the
  // run without it (and the other way round). Each decodes exactly.
  using cooker::geometry_detail::stream_sizes;
  const TwoStreamSegment two;
  std::vector<size_t> sizes[4];
  for (uint8_t fit_streams = 0; fit_streams < 4; ++fit_streams) {
    const TwoStreamSegment::Written written = two.write(fit_streams);
    ASSERT_FALSE(written.bytes.empty());
    ASSERT_EQ(written.bytes[5], 2) << "the fixture is meant to take two streams";
    EXPECT_EQ(written.bytes[6], fit_streams);
    auto decoded = decode_geometry(written.bytes, two.fx.connectivity);
    ASSERT_TRUE(decoded) << decoded.error().describe();
    EXPECT_EQ(decoded->coefficients, written.coefficients) << "fit streams " << int(fit_streams);
    sizes[fit_streams] = stream_sizes(written.bytes);
  }
  EXPECT_EQ(sizes[1][0], sizes[3][0]);
  EXPECT_EQ(sizes[1][1], sizes[0][1]);
  EXPECT_EQ(sizes[2][0], sizes[0][0]);
  EXPECT_EQ(sizes[2][1], sizes[3][1]);
  // The choice: a stream keeps the fit only where it saves kMinFitSaving of its bytes.
  const uint8_t chosen = cooker::geometry_detail::streams_where_the_fit_pays(sizes[3], sizes[0]);
  for (int s = 0; s < 2; ++s)
    EXPECT_EQ(geometry::fit_in_stream(chosen, s),
              double(sizes[3][s]) < (1.0 - cooker::geometry_detail::kMinFitSaving) * double(sizes[0][s]));
  EXPECT_TRUE(geometry::fit_in_stream(chosen, 0)) << "the irregular mesh's low coefficients want the fit";
}

TEST(GeometryCodec, FilesDoNotDependOnTheProcessorsCaches) {
  // Eigen blocks its matrix products by the cache sizes it finds; the cooker fixes them, so a file
  // cooked where Eigen would have found other caches is byte for byte the same.
  const Fixture fx = make_irregular_fixture(60, 48, 24);  // 2880 vertices: products big enough to block
  struct Caches {
    std::ptrdiff_t l1, l2, l3;
  };
  std::vector<uint8_t> first;
  for (const Caches& c : {Caches{8 << 10, 64 << 10, 1 << 20}, Caches{48 << 10, 2 << 20, 32 << 20},
                          Caches{32 << 10, 1 << 20, 36 << 20}}) {
    Eigen::setCpuCacheSizes(c.l1, c.l2, c.l3);  // as another machine's
    auto encoded = cooker::encode_geometry_for_error(fx.view(), fx.connectivity, 0.1);
    ASSERT_TRUE(encoded) << encoded.error().describe();
    if (first.empty()) first = encoded->bytes;
    EXPECT_EQ(encoded->bytes, first) << "caches " << c.l1 << " " << c.l2 << " " << c.l3;
  }
}

TEST(GeometryCodec, FilesDoNotDependOnTheProcessorsVectorWidth) {
  // The PCA's covariance (or Gram) matrix runs in AVX-512, AVX2 or portable loops, whichever the
  // processor has: the same file from each, with 3F < V (covariance) and 3F > V (Gram).
  using cooker::geometry_detail::column_products_path;
  using cooker::geometry_detail::ColumnProductsPath;
  const ColumnProductsPath own = column_products_path().load();
  struct RestorePath {
    ColumnProductsPath path;
    ~RestorePath() { column_products_path() = path; }
  } restore{own};
  std::vector<ColumnProductsPath> paths{ColumnProductsPath::portable};
  if (own != ColumnProductsPath::portable) paths.push_back(ColumnProductsPath::avx2);
  if (own == ColumnProductsPath::avx512) paths.push_back(ColumnProductsPath::avx512);
  for (const Fixture& fx : {make_irregular_fixture(40, 30, 24), make_irregular_fixture(9, 8, 40)}) {
    std::vector<uint8_t> first;
    for (ColumnProductsPath path : paths) {
      column_products_path() = path;
      auto encoded = cooker::encode_geometry_for_error(fx.view(), fx.connectivity, 0.1);
      ASSERT_TRUE(encoded) << encoded.error().describe();
      if (first.empty()) first = encoded->bytes;
      EXPECT_EQ(encoded->bytes, first) << "path " << int(path) << ", " << fx.mesh.vertex_count << " vertices";
    }
  }
}

TEST(GeometryCodec, ReadsVersion6And7Segments) {
  // Version 7 streams start with their first temporal vector (version 8 declares the period
  // first). Version 6 had one flag for every stream (bit 0); version 7 has a bit per stream. A
  // version 6 segment is a version 7 one with the fit in all streams or none, but for those two
  // bytes.
  const TwoStreamSegment two;
  for (uint8_t fit_streams : {uint8_t(0), uint8_t(1), uint8_t(3)}) {
    TwoStreamSegment::Written written = two.write(fit_streams, 7);
    ASSERT_FALSE(written.bytes.empty());
    ASSERT_EQ(written.bytes[4], 7);
    auto version_7 = decode_geometry(written.bytes, two.fx.connectivity);
    ASSERT_TRUE(version_7) << version_7.error().describe();
    EXPECT_EQ(version_7->coefficients, written.coefficients);
    // Read as version 8, its first temporal vector's bits would be taken for a period.
    written.bytes[4] = 8;
    auto misread = decode_geometry(written.bytes, two.fx.connectivity);
    EXPECT_TRUE(!misread || misread->coefficients != written.coefficients);
    if (fit_streams == 1) continue;  // version 6 cannot say so
    written.bytes[4] = 6;
    written.bytes[6] = fit_streams ? 1 : 0;
    auto decoded = decode_geometry(written.bytes, two.fx.connectivity);
    ASSERT_TRUE(decoded) << decoded.error().describe();
    EXPECT_EQ(decoded->coefficients, written.coefficients);
    written.bytes[6] = 2;  // not a version 6 flag
    EXPECT_EQ(decode_geometry(written.bytes, two.fx.connectivity).error().code, ErrorCode::corrupt);
    written.bytes[4] = 7;
    written.bytes[6] = 4;  // a third stream's flag in a two-stream segment
    EXPECT_EQ(decode_geometry(written.bytes, two.fx.connectivity).error().code, ErrorCode::corrupt);
    written.bytes[4] = 5;
    EXPECT_EQ(decode_geometry(written.bytes, two.fx.connectivity).error().code, ErrorCode::unsupported);
  }
}

// Two cycles of the fixture's first `cycle` frames, the second moved by a constant offset (a
// looping motion travelling forward, like horse's gallop).
Fixture looping_fixture(uint32_t cycle) {
  Fixture fx = make_fixture(12, 10, cycle);
  const size_t frame_floats = size_t(fx.mesh.vertex_count) * 3;
  fx.positions.resize(2 * cycle * frame_floats);
  for (size_t i = 0; i < cycle * frame_floats; ++i)
    fx.positions[cycle * frame_floats + i] = fx.positions[i] + (i % 3 == 2 ? 0.75f : 0.0f);
  fx.frames = 2 * cycle;
  return fx;
}

TEST(GeometryCodec, LoopingMotionIsPredictedOnePeriodBack) {
  using namespace cooker::geometry_detail;
  const Fixture looping = looping_fixture(20);
  TrajectoryPca pca = compute_trajectory_pca(looping.view(), 8, 1);
  EXPECT_EQ(pca.period, 20u);
  // Not periodic within its frames: no period.
  const Fixture plain = make_fixture(12, 10, 40);
  EXPECT_EQ(compute_trajectory_pca(plain.view(), 8, 1).period, 0u);

  auto plan = geometry::build_vertex_prediction(looping.connectivity);
  ASSERT_TRUE(plan);
  auto coefficients = quantize_coefficients(pca, 8, 1.0 / 2000, *plan);
  ASSERT_TRUE(coefficients);
  auto written = [&](const TrajectoryPca& p) {
    auto basis = quantize_basis(p, 8, 1.0 / 20000);
    EXPECT_TRUE(basis);
    std::vector<uint8_t> bytes = write_segment(p, *basis, *coefficients, *plan);
    // Decoded exactly as the encoder meant it.
    auto decoded = decode_geometry(bytes, looping.connectivity);
    EXPECT_TRUE(decoded) << decoded.error().describe();
    if (decoded) {
      const DecodedSegment model = dequantized_segment(p, *basis, *coefficients, *plan);
      EXPECT_EQ(decoded->mean, model.mean);
      EXPECT_EQ(decoded->basis, model.basis);
      EXPECT_EQ(decoded->coefficients, model.coefficients);
    }
    return std::make_pair(bytes, *basis);
  };
  const auto [with_period, basis] = written(pca);
  size_t periodic_vectors = 0;
  for (uint8_t p : basis.periodic) periodic_vectors += p;
  EXPECT_GE(periodic_vectors, 4u) << "the leading basis vectors repeat";
  TrajectoryPca without = pca;
  without.period = 0;
  const auto [without_period, unused] = written(without);
  EXPECT_LT(with_period.size() * 10, without_period.size() * 9) << "the second cycle's basis is nearly free";

  // A declared period must be shorter than the segment.
  QuantizedBasis bad = basis;
  bad.period = 45;  // 6 bits hold it; 40 frames do not
  std::fill(bad.periodic.begin(), bad.periodic.end(), 0);
  auto refused = decode_geometry(write_segment(pca, bad, *coefficients, *plan), looping.connectivity);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::corrupt);
}

TEST(GeometryCodec, CutCopiesAndIsolatedVerticesDecodeToTheirRows) {
  Fixture fx = make_fixture(10, 8, 10, 5, {3, 20, 50});
  auto encoded = cooker::encode_geometry(fx.view(), fx.connectivity, {30, 1e-5, 1e-5});
  ASSERT_TRUE(encoded) << encoded.error().describe();
  EXPECT_LT(encoded->max_error, 1e-3);  // every row, isolated and cut ones included, is right
  auto decoded = decode_geometry(encoded->bytes, fx.connectivity);
  ASSERT_TRUE(decoded);
  EXPECT_EQ(decoded->vertex_count, fx.mesh.vertex_count);
}

TEST(GeometryCodec, SmallAndDegenerateInputs) {
  // V = 1, 2, 3 (no room for K beyond V - 1), F = 1, static vertices, K far beyond the rank:
  // every case encodes, decodes, and never produces NaN.
  struct Case {
    uint32_t vertices, frames;
    bool static_shape;
  };
  for (Case c : {Case{1, 1, false}, Case{1, 5, false}, Case{2, 1, false}, Case{2, 7, false}, Case{3, 1, false},
                 Case{3, 4, false}, Case{3, 4, true}, Case{50, 1, false}, Case{20, 6, true}}) {
    SCOPED_TRACE(testing::Message() << c.vertices << " vertices, " << c.frames << " frames");
    std::vector<uint32_t> triangles;
    if (c.vertices >= 3)
      for (uint32_t v = 0; v + 2 < c.vertices; ++v) triangles.insert(triangles.end(), {v, v + 1, v + 2});
    DecodedConnectivity connectivity = test::make_connectivity(triangles, c.vertices);
    std::vector<float> p(size_t(c.vertices) * c.frames * 3);
    for (uint32_t f = 0; f < c.frames; ++f)
      for (uint32_t v = 0; v < c.vertices; ++v)
        for (int a = 0; a < 3; ++a)
          p[(size_t(f) * c.vertices + v) * 3 + a] =
              float(v * (a + 1)) * 0.1f + (c.static_shape ? 0.0f : 0.05f * float(f) * float(a + v % 3));
    SegmentFrames frames{c.vertices, c.frames, p};
    for (uint32_t K : {0u, 1u, 500u}) {
      auto encoded = cooker::encode_geometry(frames, connectivity, {K, 1e-5, 1e-5});
      ASSERT_TRUE(encoded) << encoded.error().describe();
      EXPECT_LE(encoded->params.basis_count, std::min(c.vertices - 1, 3 * c.frames));
      auto decoded = decode_geometry(encoded->bytes, connectivity);
      ASSERT_TRUE(decoded) << decoded.error().describe();
      for (float v : reconstruct_all(*decoded)) ASSERT_TRUE(std::isfinite(v));
      EXPECT_FALSE(std::isnan(encoded->kg_error_percent));
      if (K == 500) {
        EXPECT_LT(encoded->max_error, 1e-3);
      }
    }
  }
}

TEST(GeometryCodec, ReconstructWithFewerBasesIsTheTruncatedSum) {
  Fixture fx = make_fixture(8, 8, 10);
  auto encoded = cooker::encode_geometry(fx.view(), fx.connectivity, {6, 1.0 / 1000, 1.0 / 1000});
  ASSERT_TRUE(encoded);
  auto decoded = decode_geometry(encoded->bytes, fx.connectivity);
  ASSERT_TRUE(decoded);
  const DecodedSegment& s = *decoded;
  std::vector<float> p(size_t(s.vertex_count) * 3);
  s.reconstruct_frame(4, p, 2);
  for (uint32_t i = 0; i < s.vertex_count; ++i)
    for (int a = 0; a < 3; ++a) {
      double expected = s.mean[12 + a];
      for (uint32_t k = 0; k < 2; ++k) expected += s.coefficients[i * s.basis_count + k] * s.basis[k * 30 + 12 + a];
      EXPECT_NEAR(p[3 * i + a], expected, 1e-5);
    }
}

TEST(GeometryCodec, ReconstructFramesEqualsFrameByFrame) {
  // The batch reconstruction (vertex blocks of 32 or 64, coefficients transposed) gives the positions
  // reconstruct_frame gives, up to float summation order: for vertex counts around the block size,
  // K below and above a vector width, a basis limit, and runs of frames that start mid-segment.
  for (auto [width, height, K] : {std::tuple{9u, 7u, 5u}, std::tuple{13u, 10u, 21u}, std::tuple{8u, 8u, 40u}}) {
    Fixture fx = make_fixture(width, height, 30, 3);
    auto encoded = cooker::encode_geometry(fx.view(), fx.connectivity, {K, 1.0 / 2000, 1.0 / 4000});
    ASSERT_TRUE(encoded) << encoded.error().describe();
    auto decoded = decode_geometry(encoded->bytes, fx.connectivity);
    ASSERT_TRUE(decoded);
    const uint32_t V = decoded->vertex_count;
    for (uint32_t limit : {~0u, 3u}) {
      for (auto [first, count] : {std::pair{0u, 30u}, std::pair{7u, 11u}, std::pair{29u, 1u}}) {
        std::vector<float> batch(size_t(count) * V * 3, -1.0f), single(size_t(V) * 3);
        ASSERT_TRUE(decoded->reconstruct_frames(first, count, batch, limit));
        // Every kernel this CPU has (the default above is the widest of them).
        std::vector<std::vector<float>> by_kernel;
        for (auto kernel : {geometry::ReconstructKernel::avx2, geometry::ReconstructKernel::avx512}) {
          if (!geometry::reconstruct_kernel_available(kernel)) continue;
          by_kernel.emplace_back(batch.size(), -1.0f);
          geometry::reconstruct_frames(*decoded, first, count, by_kernel.back(), limit, kernel);
        }
        for (uint32_t f = 0; f < count; ++f) {
          decoded->reconstruct_frame(first + f, single, limit);
          for (size_t i = 0; i < single.size(); ++i) {
            const float tolerance = 1e-5f * (1.0f + std::fabs(single[i]));
            ASSERT_NEAR(batch[size_t(f) * V * 3 + i], single[i], tolerance)
                << "K " << K << " limit " << limit << " frame " << first + f << " value " << i;
            for (const std::vector<float>& other : by_kernel)
              ASSERT_NEAR(other[size_t(f) * V * 3 + i], single[i], tolerance)
                  << "kernel " << &other - by_kernel.data() << " K " << K << " frame " << first + f;
          }
        }
      }
    }
    // Out of range or too small an output: nothing written.
    std::vector<float> untouched(size_t(2) * V * 3, 7.0f);
    EXPECT_FALSE(decoded->reconstruct_frames(29, 2, untouched));
    EXPECT_FALSE(decoded->reconstruct_frames(0, 3, untouched));
    EXPECT_EQ(untouched[0], 7.0f);
    // A segment whose arrays do not match its counts is refused, not read out of bounds.
    DecodedSegment broken = *decoded;
    broken.coefficients.pop_back();
    EXPECT_FALSE(broken.reconstruct_frames(0, 1, untouched));
  }
}

TEST(GeometryCodec, RejectsInvalidEncoderInput) {
  Fixture fx = make_fixture(4, 4, 3);
  EXPECT_FALSE(cooker::encode_geometry(fx.view(), fx.connectivity, {4, 0.0, 1e-3}));
  SegmentFrames short_frames{fx.mesh.vertex_count, fx.frames,
                             std::span<const float>(fx.positions).subspan(0, fx.positions.size() - 1)};
  EXPECT_FALSE(cooker::encode_geometry(short_frames, fx.connectivity, {4, 1e-3, 1e-3}));
  std::vector<float> nan_positions = fx.positions;
  nan_positions[5] = std::nanf("");
  EXPECT_FALSE(cooker::encode_geometry({fx.mesh.vertex_count, fx.frames, nan_positions}, fx.connectivity,
                                       {4, 1e-3, 1e-3}));
  DecodedConnectivity other = fx.connectivity;
  other.input_vertex_count += 1;
  EXPECT_FALSE(cooker::encode_geometry(fx.view(), other, {4, 1e-3, 1e-3}));
}

}  // namespace
}  // namespace coddyac
