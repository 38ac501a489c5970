// The geometry codec over the real Edgebreaker connectivity (encode_connectivity then
// decode_connectivity), the order an asset predicts along: meshes with holes, several components,
// non-manifold vertices (cut copies) and isolated vertices.
#include <coddyac/connectivity.h>
#include <coddyac/cooker/connectivity_encoder.h>
#include <coddyac/cooker/geometry_encoder.h>

#include "geometry/geometry_decoder.h"
#include "geometry_test_meshes.h"

#include <gtest/gtest.h>

#include <cmath>

namespace coddyac {
namespace {

struct Case {
  test::GridMesh mesh;
  std::vector<float> positions;
  uint32_t frames = 0;
};

// A grid with a hole, a second component glued to the first at one vertex (non-manifold), and
// isolated vertices.
Case make_case() {
  Case c;
  c.frames = 24;
  c.mesh = test::make_grid(20, 15, 3);
  std::vector<uint32_t> kept;
  for (size_t t = 0; t < c.mesh.triangles.size(); t += 3) {
    if (t / 3 >= 150 && t / 3 < 156) continue;  // a hole in the sheet
    kept.insert(kept.end(), c.mesh.triangles.begin() + long(t), c.mesh.triangles.begin() + long(t) + 3);
  }
  // Fan of three triangles sharing only grid vertex 0: a non-manifold vertex.
  const uint32_t grid = c.mesh.width * c.mesh.height;
  kept.insert(kept.end(), {0, grid + 0, grid + 1, 0, grid + 1, grid + 2});
  c.mesh.triangles = kept;
  c.positions = test::animate_grid(c.mesh, c.frames);
  return c;
}

TEST(GeometryEdgebreaker, RoundTripMeetsTheTargetInInputVertexOrder) {
  // Property: whatever order and cuts the Edgebreaker decoder produces, decoded rows are input
  // vertices (every one, isolated and cut ones included) and the KG error measured here, from
  // the definition, is within the target.
  Case c = make_case();
  auto connectivity_bytes = cooker::encode_connectivity(c.mesh.triangles, c.mesh.vertex_count);
  ASSERT_TRUE(connectivity_bytes) << connectivity_bytes.error().describe();
  auto connectivity = decode_connectivity(*connectivity_bytes);
  ASSERT_TRUE(connectivity) << connectivity.error().describe();
  ASSERT_GT(connectivity->decoded_vertex_count(), c.mesh.vertex_count);  // the cut made copies
  const cooker::SegmentFrames frames{c.mesh.vertex_count, c.frames, c.positions};
  for (double target : {0.2, 1.0}) {
    auto encoded = cooker::encode_geometry_for_error(frames, *connectivity, target);
    ASSERT_TRUE(encoded) << encoded.error().describe();
    auto decoded = decode_geometry(encoded->bytes, *connectivity);
    ASSERT_TRUE(decoded) << decoded.error().describe();
    std::vector<float> all(c.positions.size());
    for (uint32_t f = 0; f < c.frames; ++f)
      decoded->reconstruct_frame(f, std::span<float>(&all[size_t(f) * c.mesh.vertex_count * 3],
                                                     size_t(c.mesh.vertex_count) * 3));
    double num = 0, den = 0;
    for (uint32_t f = 0; f < c.frames; ++f) {
      double centroid[3] = {0, 0, 0};
      for (uint32_t i = 0; i < c.mesh.vertex_count; ++i)
        for (int a = 0; a < 3; ++a) centroid[a] += c.positions[(size_t(f) * c.mesh.vertex_count + i) * 3 + a];
      for (double& x : centroid) x /= c.mesh.vertex_count;
      for (uint32_t i = 0; i < c.mesh.vertex_count; ++i)
        for (int a = 0; a < 3; ++a) {
          size_t j = (size_t(f) * c.mesh.vertex_count + i) * 3 + size_t(a);
          num += (double(all[j]) - c.positions[j]) * (double(all[j]) - c.positions[j]);
          den += (c.positions[j] - centroid[a]) * (c.positions[j] - centroid[a]);
        }
    }
    const double kg = 100.0 * std::sqrt(num / den);
    EXPECT_LE(kg, target * (1 + 1e-6)) << "target " << target;
    EXPECT_NEAR(kg, encoded->kg_error_percent, 1e-3 * target);
    EXPECT_GT(kg, target * 0.5) << "the rate control should spend the budget";
  }
}

TEST(GeometryEdgebreaker, TraversalPredictionBeatsNoPrediction) {
  // Property: along the Edgebreaker traversal the coefficients are predicted from neighbours, so
  // the same data with its vertices' connectivity scrambled (each triangle its own component,
  // nothing to predict from) costs clearly more at the same steps.
  Case c = make_case();
  auto bytes = cooker::encode_connectivity(c.mesh.triangles, c.mesh.vertex_count);
  ASSERT_TRUE(bytes);
  auto connectivity = decode_connectivity(*bytes);
  ASSERT_TRUE(connectivity);
  const cooker::SegmentFrames frames{c.mesh.vertex_count, c.frames, c.positions};
  const cooker::GeometryParams params{12, 1.0 / 2000, 1.0 / 4000};
  auto predicted = cooker::encode_geometry(frames, *connectivity, params);
  ASSERT_TRUE(predicted) << predicted.error().describe();
  DecodedConnectivity isolated;
  isolated.input_vertex_count = c.mesh.vertex_count;
  for (uint32_t v = 0; v < c.mesh.vertex_count; ++v) isolated.input_vertex.push_back(v);
  auto unpredicted = cooker::encode_geometry(frames, isolated, params);
  ASSERT_TRUE(unpredicted) << unpredicted.error().describe();
  EXPECT_LT(double(predicted->bytes.size()), 0.8 * double(unpredicted->bytes.size()));
  EXPECT_NEAR(predicted->kg_error_percent, unpredicted->kg_error_percent, 0.2 * unpredicted->kg_error_percent);
}

}  // namespace
}  // namespace coddyac
