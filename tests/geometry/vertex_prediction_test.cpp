// The coefficient prediction plan derived from a decoded connectivity.
#include "geometry/vertex_prediction.h"
#include "geometry_test_meshes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <random>
#include <vector>

namespace coddyac {
namespace {

using geometry::PredictorKind;

TEST(VertexPrediction, EveryRowOnceAndReferencesOnlyEarlierRows) {
  test::GridMesh mesh = test::make_grid(12, 9, 4);
  DecodedConnectivity c = test::make_connectivity(mesh.triangles, mesh.vertex_count, {10, 40, 41});
  ASSERT_GT(c.decoded_vertex_count(), mesh.vertex_count);  // the cuts made copies
  auto plan = geometry::build_vertex_prediction(c);
  ASSERT_TRUE(plan);
  ASSERT_EQ(plan->entries.size(), mesh.vertex_count);
  std::vector<int> position(mesh.vertex_count, -1);
  for (size_t e = 0; e < plan->entries.size(); ++e) {
    ASSERT_EQ(position[plan->entries[e].row], -1) << "row coded twice";
    position[plan->entries[e].row] = int(e);
  }
  int counts[5] = {};
  for (size_t e = 0; e < plan->entries.size(); ++e) {
    const auto& entry = plan->entries[e];
    ++counts[int(entry.kind)];
    int refs = entry.kind == PredictorKind::zero ? 0
               : entry.kind == PredictorKind::copy ? 1
               : entry.kind == PredictorKind::parallelogram ? 3
                                                              : 2;
    for (int r = 0; r < refs; ++r) EXPECT_LT(position[entry.ref[r]], int(e)) << "reference not yet decoded";
  }
  // A grid in row order: everything past the first triangle is a parallelogram, except the
  // first row's vertices (chained), and the isolated vertices (no neighbour).
  EXPECT_EQ(counts[int(PredictorKind::zero)], 1 + 4);
  EXPECT_GE(counts[int(PredictorKind::parallelogram)], int(mesh.vertex_count) - 12 - 4 - 2);
  // Isolated vertices come last.
  for (uint32_t i = 0; i < 4; ++i) EXPECT_EQ(plan->entries[mesh.vertex_count - 4 + i].row, 12u * 9 + i);
}

TEST(VertexPrediction, AcrossANonManifoldEdgeTheFirstTwoTrianglesCount) {
  // Four triangles on edge 0-1 (a decoded stream can hold this; the cooker's meshes are cut to
  // manifold ones). A vertex across that edge is the third corner of the first two triangles on
  // it, in triangle order, that is not the vertex itself: 3 and 4 and 5 are predicted across
  // from 2, and 2, coded first, only by the edge's midpoint.
  DecodedConnectivity c;
  c.triangles = {0, 1, 2, 1, 0, 3, 0, 1, 4, 1, 0, 5};
  c.input_vertex = {0, 1, 2, 3, 4, 5};
  c.input_vertex_count = 6;
  auto plan = geometry::build_vertex_prediction(c);
  ASSERT_TRUE(plan);
  ASSERT_EQ(plan->entries.size(), 6u);
  const uint32_t expected_rows[6] = {0, 1, 2, 3, 4, 5};
  for (uint32_t e = 0; e < 6; ++e) ASSERT_EQ(plan->entries[e].row, expected_rows[e]);
  EXPECT_EQ(plan->entries[2].kind, PredictorKind::midpoint);
  for (uint32_t e = 3; e < 6; ++e) {
    const auto& entry = plan->entries[e];
    ASSERT_EQ(entry.kind, PredictorKind::parallelogram) << "row " << e;
    EXPECT_EQ(entry.parallelograms, 1u);
    EXPECT_EQ(entry.ref[2], 2u) << "row " << e;
    EXPECT_EQ(std::min(entry.ref[0], entry.ref[1]), 0u);
    EXPECT_EQ(std::max(entry.ref[0], entry.ref[1]), 1u);
  }
}

// The coding order by its definition, the slow way: each step codes the unknown row with the most
// proper triangles whose two other rows are known, among the rows that share a triangle with a
// known one, ties to the earliest first appearance in the traversal; with none, the earliest
// unknown row in the traversal starts a new component; rows in no triangle come last, in order.
std::vector<uint32_t> reference_order(const DecodedConnectivity& c) {
  const uint32_t rows = c.input_vertex_count;
  std::vector<std::array<uint32_t, 3>> proper;
  for (size_t t = 0; t + 2 < c.triangles.size(); t += 3) {
    const std::array<uint32_t, 3> r = {c.input_vertex[c.triangles[t]], c.input_vertex[c.triangles[t + 1]],
                                       c.input_vertex[c.triangles[t + 2]]};
    if (r[0] != r[1] && r[1] != r[2] && r[0] != r[2]) proper.push_back(r);
  }
  std::vector<uint32_t> first_seen(rows, ~0u), by_first;
  auto see = [&](uint32_t row) {
    if (first_seen[row] != ~0u) return;
    first_seen[row] = uint32_t(by_first.size());
    by_first.push_back(row);
  };
  for (uint32_t v : c.triangles) see(c.input_vertex[v]);
  for (uint32_t row : c.input_vertex) see(row);
  std::vector<uint8_t> known(rows, 0);
  std::vector<uint32_t> order;
  for (;;) {
    std::vector<int64_t> score(rows, -1);  // -1: shares no triangle with a known row
    for (const auto& t : proper)
      for (int i = 0; i < 3; ++i) {
        const uint32_t x = t[size_t(i)], y = t[size_t(i + 1) % 3], z = t[size_t(i + 2) % 3];
        if (known[x] || (!known[y] && !known[z])) continue;
        score[x] = std::max<int64_t>(score[x], 0) + (known[y] && known[z] ? 1 : 0);
      }
    uint32_t best = ~0u;
    for (uint32_t row : by_first)
      if (!known[row] && score[row] >= 0 && (best == ~0u || score[row] > score[best])) best = row;
    if (best == ~0u)
      for (uint32_t row : by_first)
        if (!known[row]) {
          best = row;
          break;
        }
    if (best == ~0u) break;
    known[best] = 1;
    order.push_back(best);
  }
  for (uint32_t row = 0; row < rows; ++row)
    if (!known[row]) order.push_back(row);
  return order;
}

TEST(VertexPrediction, CodingOrderIsTheGreedyOrderOfItsDefinition) {
  std::mt19937 rng(5);
  std::vector<DecodedConnectivity> cases;
  test::GridMesh grid = test::make_grid(13, 10, 3);
  cases.push_back(test::make_connectivity(grid.triangles, grid.vertex_count, {7, 30, 31, 90}));
  // Random triangles over few vertices: several components, duplicated and degenerate
  // triangles, and rows in so many triangles that their scores pass the queue's buckets.
  for (uint32_t n : {12u, 40u, 150u}) {
    std::uniform_int_distribution<uint32_t> vertex(0, n - 1);
    std::vector<uint32_t> triangles;
    for (uint32_t t = 0; t < 4 * n; ++t)
      for (int i = 0; i < 3; ++i) triangles.push_back(vertex(rng));
    for (uint32_t t = 0; t < 150; ++t) triangles.insert(triangles.end(), {0, 1, 2 + t % 3});  // scores past 64
    cases.push_back(test::make_connectivity(triangles, n + 2, {3, 5}));
  }
  for (size_t i = 0; i < cases.size(); ++i) {
    auto plan = geometry::build_vertex_prediction(cases[i]);
    ASSERT_TRUE(plan);
    const std::vector<uint32_t> expected = reference_order(cases[i]);
    ASSERT_EQ(plan->entries.size(), expected.size());
    for (size_t e = 0; e < expected.size(); ++e) ASSERT_EQ(plan->entries[e].row, expected[e]) << "case " << i << " entry " << e;
  }
}

TEST(VertexPrediction, DependsOnlyOnTheConnectivity) {
  test::GridMesh mesh = test::make_grid(7, 7, 1);
  DecodedConnectivity c = test::make_connectivity(mesh.triangles, mesh.vertex_count, {3});
  auto a = geometry::build_vertex_prediction(c);
  auto b = geometry::build_vertex_prediction(c);
  ASSERT_TRUE(a && b);
  ASSERT_EQ(a->entries.size(), b->entries.size());
  for (size_t e = 0; e < a->entries.size(); ++e) {
    EXPECT_EQ(a->entries[e].row, b->entries[e].row);
    EXPECT_EQ(a->entries[e].kind, b->entries[e].kind);
    for (int r = 0; r < 3; ++r) EXPECT_EQ(a->entries[e].ref[r], b->entries[e].ref[r]);
  }
}

TEST(VertexPrediction, RegressorsAreTheParallelogramsFirstDistinctRows) {
  // The row fit's regressors: the distinct rows the entry's parallelograms name, in that order,
  // at most RowFit::kMaxRegressors (rows coded earlier, like every reference).
  test::GridMesh mesh = test::make_grid(14, 11, 0);
  DecodedConnectivity c = test::make_connectivity(mesh.triangles, mesh.vertex_count, {20, 40});
  auto plan = geometry::build_vertex_prediction(c);
  ASSERT_TRUE(plan);
  size_t parallelogram_rows = 0, five = 0;
  for (const geometry::VertexPrediction& e : plan->entries) {
    if (e.kind != PredictorKind::parallelogram) {
      EXPECT_EQ(e.regressor_count, 0u);
      continue;
    }
    ++parallelogram_rows;
    std::vector<uint32_t> expected;
    auto name = [&](uint32_t r) {
      if (expected.size() < uint32_t(geometry::RowFit::kMaxRegressors) &&
          std::find(expected.begin(), expected.end(), r) == expected.end())
        expected.push_back(r);
    };
    for (uint32_t r : e.ref) name(r);
    for (uint32_t p = 1; p < e.parallelograms; ++p)
      for (uint32_t i = 0; i < 3; ++i) name(plan->more_refs[e.more + 3 * (p - 1) + i]);
    ASSERT_EQ(e.regressor_count, expected.size());
    for (uint32_t j = 0; j < e.regressor_count; ++j) EXPECT_EQ(plan->regressor_rows[e.regressors + j], expected[j]);
    five += e.regressor_count == 5;
  }
  EXPECT_GT(parallelogram_rows, plan->row_count / 2);
  EXPECT_GT(five, 0u);
}

TEST(VertexPrediction, PredictorsAreExactIntegerArithmetic) {
  int32_t values[4] = {10, -7, 3, 0};
  geometry::VertexPrediction p;
  p.ref[0] = 0;
  p.ref[1] = 1;
  p.ref[2] = 2;
  p.kind = PredictorKind::parallelogram;
  EXPECT_EQ(geometry::predict_value(p, values, 1), 10 - 7 - 3);
  p.kind = PredictorKind::linear;
  EXPECT_EQ(geometry::predict_value(p, values, 1), 27);
  p.kind = PredictorKind::midpoint;
  EXPECT_EQ(geometry::predict_value(p, values, 1), 1);  // floor(3 / 2)
  p.kind = PredictorKind::copy;
  EXPECT_EQ(geometry::predict_value(p, values, 1), 10);
}

}  // namespace
}  // namespace coddyac
