// The decoder's smoothing of the coefficients over the mesh (geometry/coefficient_smoothing.h)
// and the encoder's choice of its strengths.
#include <coddyac/cooker/geometry_encoder.h>

#include "geometry/coefficient_smoothing.h"
#include "geometry/geometry_decoder.h"
#include "geometry/geometry_format.h"
#include "geometry/segment_quantizer.h"
#include "geometry/trajectory_pca.h"
#include "geometry/vertex_prediction.h"
#include "geometry_test_meshes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

namespace coddyac {
namespace {

std::vector<uint32_t> neighbours_of(const geometry::RowNeighbours& n, uint32_t row) {
  return {n.rows.begin() + n.offsets[row], n.rows.begin() + n.offsets[row + 1]};
}

TEST(CoefficientSmoothing, NeighboursAreEachRowsDistinctMeshNeighbours) {
  // A 4 x 3 grid, two isolated vertices, two triangles cut (their first corner a fresh decoded
  // copy of its input vertex): every row's neighbours are the other corners of its triangles,
  // once each, ascending, whatever decoded copy the triangle names.
  const test::GridMesh mesh = test::make_grid(4, 3, 2);
  for (const std::vector<uint32_t>& cuts : {std::vector<uint32_t>{}, std::vector<uint32_t>{3, 7}}) {
    const DecodedConnectivity connectivity = test::make_connectivity(mesh.triangles, mesh.vertex_count, cuts);
    const geometry::RowNeighbours n = geometry::build_row_neighbours(connectivity);
    ASSERT_EQ(n.offsets.size(), size_t(mesh.vertex_count) + 1);
    std::vector<std::set<uint32_t>> expected(mesh.vertex_count);
    for (size_t t = 0; t < mesh.triangles.size(); t += 3)
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          if (i != j) expected[mesh.triangles[t + i]].insert(mesh.triangles[t + j]);
    for (uint32_t row = 0; row < mesh.vertex_count; ++row)
      EXPECT_EQ(neighbours_of(n, row), std::vector<uint32_t>(expected[row].begin(), expected[row].end())) << row;
    // The grid's corner 0 has two neighbours, an inner vertex six, an isolated one none.
    EXPECT_EQ(neighbours_of(n, 0).size(), 2u);
    EXPECT_EQ(neighbours_of(n, 5).size(), 6u);
    EXPECT_TRUE(neighbours_of(n, 12).empty());
  }
}

TEST(CoefficientSmoothing, ARowKeepsItsLowestNeighboursUpToTheCap) {
  // A fan of 40 triangles around row 40 (rim rows 0 .. 40 in a ring): the hub keeps the lowest
  // kMaxRowNeighbours rim rows, a rim row its two rim neighbours and the hub.
  std::vector<uint32_t> triangles;
  const uint32_t rim = 40;
  for (uint32_t i = 0; i < rim; ++i) triangles.insert(triangles.end(), {rim, i, (i + 1) % rim});
  const geometry::RowNeighbours n = geometry::build_row_neighbours(test::make_connectivity(triangles, rim + 1));
  std::vector<uint32_t> lowest(geometry::kMaxRowNeighbours);
  for (uint32_t i = 0; i < geometry::kMaxRowNeighbours; ++i) lowest[i] = i;
  EXPECT_EQ(neighbours_of(n, rim), lowest);
  EXPECT_EQ(neighbours_of(n, 5), (std::vector<uint32_t>{4, 6, rim}));
  EXPECT_EQ(neighbours_of(n, 0), (std::vector<uint32_t>{1, rim - 1, rim}));
}

TEST(CoefficientSmoothing, DifferencesAndSmoothingFollowTheirDefinition) {
  // Two triangles sharing the edge 1-2 (row 0 neighbours 1 and 2; row 1: 0, 2, 3), K = 2, unit
  // weights: the mean of the neighbours minus the value, then c + a_{k,class} d.
  DecodedConnectivity c = test::make_connectivity({0, 1, 2, 1, 3, 2}, 4);
  const geometry::RowNeighbours n = geometry::build_row_neighbours(c);
  const uint32_t K = 2;
  const std::vector<float> coefficients = {1.0f, -2.0f, 3.0f, 0.5f, -1.0f, 4.0f, 2.0f, 2.0f};
  const std::vector<float> weights(n.rows.size(), 1.0f);
  std::vector<float> d(coefficients.size());
  geometry::neighbour_differences(n, weights, K, coefficients, d);
  // Row 0's neighbours are 1 and 2.
  EXPECT_FLOAT_EQ(d[0], (3.0f + -1.0f) / 2.0f - 1.0f);
  EXPECT_FLOAT_EQ(d[1], (0.5f + 4.0f) / 2.0f + 2.0f);
  // Row 1's are 0, 2, 3.
  EXPECT_FLOAT_EQ(d[2], (1.0f - 1.0f + 2.0f) / 3.0f - 3.0f);
  std::vector<float> smoothed = coefficients;
  // Classes: row 0 k 0 small residual, small value (0); row 0 k 1 residual, value -3 (1 + 2);
  // row 1 k 0 residual, value 2 (1); row 1 k 1 small residual, value 3 (0 + 2).
  const std::vector<uint8_t> residuals = {0, 1, 1, 0, 0, 0, 1, 1};
  const std::vector<int32_t> values = {0, -3, 2, 3, 0, 0, 0, 0};
  EXPECT_EQ(geometry::smoothing_class(0, 0), 0);
  EXPECT_EQ(geometry::smoothing_class(7, -2), 1);
  EXPECT_EQ(geometry::smoothing_class(0, 3), 2);
  EXPECT_EQ(geometry::smoothing_class(1, -3), 3);
  // k 0: 1/2, 1/4, 1/8, 0; k 1: 0, 0, 3/16, 15/16.
  const std::vector<uint8_t> strengths = {8, 4, 2, 0, 0, 0, 3, 15};
  geometry::apply_smoothing(d, residuals, values, strengths, K, smoothed);
  EXPECT_FLOAT_EQ(smoothed[0], coefficients[0] + 0.5f * d[0]);
  EXPECT_FLOAT_EQ(smoothed[1], coefficients[1] + (15.0f / 16.0f) * d[1]);
  EXPECT_FLOAT_EQ(smoothed[2], coefficients[2] + 0.25f * d[2]);
  EXPECT_FLOAT_EQ(smoothed[3], coefficients[3] + (3.0f / 16.0f) * d[3]);
  EXPECT_FLOAT_EQ(smoothed[4], coefficients[4] + 0.5f * d[4]);
  EXPECT_EQ(smoothed[5], coefficients[5]);  // k 1, class 0: strength 0
  EXPECT_FALSE(geometry::smoothing_active(std::vector<uint8_t>(8, 0)));
  EXPECT_TRUE(geometry::smoothing_active(strengths));
}

TEST(CoefficientSmoothing, WeightsAreInverseEdgeLengthsOfTheAverageShape) {
  // One basis vector constant over frames per axis (x for k 0, y for k 1): the average shape of a
  // row is its coefficients (c0, c1, 0), so the weight of an edge is 1 / its length there, and the
  // floor holds for coincident rows.
  DecodedConnectivity c = test::make_connectivity({0, 1, 2}, 3);
  const geometry::RowNeighbours n = geometry::build_row_neighbours(c);
  const uint32_t K = 2, F = 3;
  std::vector<float> basis(size_t(K) * 3 * F, 0.0f);
  for (uint32_t f = 0; f < F; ++f) {
    basis[3 * f + 0] = 1.0f;
    basis[3 * F + 3 * f + 1] = 1.0f;
  }
  const std::vector<float> coefficients = {0.0f, 0.0f, 3.0f, 4.0f, 0.0f, 0.0f};  // row 2 on row 0
  const std::vector<float> w = geometry::neighbour_weights(n, coefficients, basis, K, F, 0.25f);
  ASSERT_EQ(w.size(), 6u);
  // Row 0: neighbours 1 (length 5) and 2 (coincident: the floor 0.25).
  EXPECT_FLOAT_EQ(w[0], 1.0f / 5.0f);
  EXPECT_FLOAT_EQ(w[1], 1.0f / 0.25f);
}

// A smooth sheet quantized coarsely as the encoder does it: basis, refit targets, coefficients
// (rate-distortion quantized with lambda, or rounded with lambda 0).
struct QuantizedSheet {
  test::GridMesh mesh = test::make_grid(28, 22);
  DecodedConnectivity connectivity = test::make_connectivity(mesh.triangles, mesh.vertex_count);
  uint32_t frames = 20;
  std::vector<float> positions = test::animate_grid(mesh, frames, 2e-4f);
  cooker::geometry_detail::TrajectoryPca pca;
  geometry::VertexPredictionPlan plan;
  cooker::geometry_detail::QuantizedBasis basis;
  Eigen::MatrixXd targets;
  cooker::geometry_detail::QuantizedCoefficients coefficients;

  explicit QuantizedSheet(uint32_t K, double lambda = cooker::geometry_detail::kCoefficientLambda,
                          uint32_t streams = 1) {
    using namespace cooker::geometry_detail;
    pca = compute_trajectory_pca({mesh.vertex_count, frames, positions}, K, 1);
    plan = *geometry::build_vertex_prediction(connectivity);
    basis = *quantize_basis(pca, K, 1.0 / 4000);
    refit_to_quantized_basis(pca, basis, &targets);
    coefficients = *quantize_coefficients(pca, K, 1.0 / 400, plan, lambda, streams, &targets);
  }
};

TEST(CoefficientSmoothing, ChosenStrengthsNeverRaiseAnErrorAndTheDecoderAppliesThem) {
  // Least-squares strengths, rounded: per coefficient the smoothed error is at most the unsmoothed
  // one, smaller in total on a smooth sheet quantized coarsely; the decoder's coefficients are
  // exactly the encoder's model of them (one coder stream or three: the decoder smooths each
  // stream's block from its own integers), and they differ from the unsmoothed values.
  using namespace cooker::geometry_detail;
  const uint32_t K = 10;
  for (uint32_t streams : {1u, 3u}) {
    SCOPED_TRACE(streams);
    QuantizedSheet sheet(K, kCoefficientLambda, streams);
    const TrajectoryPca& pca = sheet.pca;
    QuantizedCoefficients& coefficients = sheet.coefficients;
    ASSERT_EQ(coefficients.classes.size(), size_t(pca.vertex_count) * K);
    ASSERT_GT(coefficients.estimated_bits, 0.0);
    // As if the coefficients had cost many more bits: the header always pays (smoothing_pays is
    // tested below).
    coefficients.estimated_bits = 1e9;
    const std::vector<double> unsmoothed = coefficient_error_terms(pca, coefficients, &sheet.targets);
    const std::vector<double> smoothed = choose_smoothing(pca, sheet.basis, coefficients, sheet.plan, &sheet.targets);
    ASSERT_TRUE(geometry::smoothing_active(coefficients.smoothing));
    double before = 0.0, after = 0.0;
    for (uint32_t k = 0; k < K; ++k) {
      EXPECT_LE(smoothed[k], unsmoothed[k] * (1.0 + 1e-6)) << k;
      before += unsmoothed[k];
      after += smoothed[k];
    }
    EXPECT_LT(after, 0.95 * before);

    const std::vector<uint8_t> bytes = write_segment(pca, sheet.basis, coefficients, sheet.plan);
    EXPECT_EQ(bytes[5], streams);
    EXPECT_EQ(bytes[7], geometry::kSmoothedFlag);
    auto decoded = decode_geometry(bytes, sheet.plan);
    ASSERT_TRUE(decoded) << decoded.error().describe();
    const DecodedSegment model = dequantized_segment(pca, sheet.basis, coefficients, sheet.plan);
    EXPECT_EQ(decoded->coefficients, model.coefficients);
    QuantizedCoefficients plain = coefficients;
    plain.smoothing.clear();
    const std::vector<float> plain_values = dequantized_segment(pca, sheet.basis, plain, sheet.plan).coefficients;
    EXPECT_NE(plain_values, model.coefficients);

    // The strengths are where the format says: zeroed there, the decoder smooths nothing.
    std::vector<uint8_t> zeroed = bytes;
    const size_t at = geometry::smoothing_offset(K, bytes[5]);
    std::fill(zeroed.begin() + at, zeroed.begin() + at + geometry::smoothing_bytes(K), 0);
    auto unsmoothed_decode = decode_geometry(zeroed, sheet.plan);
    ASSERT_TRUE(unsmoothed_decode) << unsmoothed_decode.error().describe();
    EXPECT_EQ(unsmoothed_decode->coefficients, plain_values);
  }
}

TEST(CoefficientSmoothing, TheSmoothingIsKeptOnlyWhereItPaysForItsHeader) {
  // r / 16 of the coefficient bits against the header bytes: with 10 % of the error removed,
  // 10,000 bits pay for 7 bytes, not for 8; nothing removed never pays.
  using namespace cooker::geometry_detail;
  EXPECT_TRUE(smoothing_pays(0.1, 1.0, 10000.0, 7));
  EXPECT_FALSE(smoothing_pays(0.1, 1.0, 10000.0, 8));
  EXPECT_FALSE(smoothing_pays(0.0, 1.0, 1e9, 1));
  EXPECT_FALSE(smoothing_pays(0.0, 0.0, 1e9, 1));
  // The sheet's coefficients as if they had cost 8 bits: the same fit is dropped (no strengths,
  // the plain error terms, no flag).
  QuantizedSheet sheet(10);
  QuantizedCoefficients starved = sheet.coefficients;
  starved.estimated_bits = 8.0;
  EXPECT_EQ(choose_smoothing(sheet.pca, sheet.basis, starved, sheet.plan, &sheet.targets),
            coefficient_error_terms(sheet.pca, starved, &sheet.targets));
  EXPECT_TRUE(starved.smoothing.empty());
  EXPECT_EQ(write_segment(sheet.pca, sheet.basis, starved, sheet.plan)[7], 0);
}

TEST(CoefficientSmoothing, ValuesRoundedWithoutCodingAreNotSmoothed) {
  // lambda 0 leaves no residual classes: no strengths, the error terms are the plain ones.
  using namespace cooker::geometry_detail;
  QuantizedSheet sheet(6, 0.0);
  EXPECT_TRUE(sheet.coefficients.classes.empty());
  EXPECT_EQ(choose_smoothing(sheet.pca, sheet.basis, sheet.coefficients, sheet.plan),
            coefficient_error_terms(sheet.pca, sheet.coefficients));
  EXPECT_TRUE(sheet.coefficients.smoothing.empty());
}

}  // namespace
}  // namespace coddyac
