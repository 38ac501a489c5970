// encode_geometry_for_error: meets the target, spends fewer bytes on looser targets, and gives
// byte-identical output whatever the thread count.
#include <coddyac/cooker/geometry_encoder.h>

#include "geometry/geometry_decoder.h"
#include "geometry_test_meshes.h"

#include <gtest/gtest.h>

namespace coddyac {
namespace {

struct Data {
  test::GridMesh mesh;
  DecodedConnectivity connectivity;
  std::vector<float> positions;
  uint32_t frames;
  cooker::SegmentFrames view() const { return {mesh.vertex_count, frames, positions}; }
};

Data make_data(uint32_t w, uint32_t h, uint32_t frames) {
  Data d;
  d.mesh = test::make_grid(w, h, 2);
  d.connectivity = test::make_connectivity(d.mesh.triangles, d.mesh.vertex_count, {17});
  d.frames = frames;
  d.positions = test::animate_grid(d.mesh, frames, 2e-4f);
  return d;
}

TEST(GeometryRateControl, MeetsTheTargetErrorMeasuredByDecoding) {
  Data d = make_data(24, 20, 40);
  size_t previous_bytes = ~size_t(0);
  for (double target : {0.1, 0.3, 1.0, 3.0}) {
    SCOPED_TRACE(target);
    auto r = cooker::encode_geometry_for_error(d.view(), d.connectivity, target);
    ASSERT_TRUE(r) << r.error().describe();
    EXPECT_LE(r->kg_error_percent, target);
    EXPECT_GT(r->kg_error_percent, 0.5 * target);  // not wastefully precise
    // The reported error is the decoder's: recompute it from the bytes.
    auto decoded = decode_geometry(r->bytes, d.connectivity);
    ASSERT_TRUE(decoded);
    std::vector<float> p(d.positions.size());
    for (uint32_t f = 0; f < d.frames; ++f)
      decoded->reconstruct_frame(f, std::span<float>(&p[size_t(f) * d.mesh.vertex_count * 3], d.mesh.vertex_count * 3));
    EXPECT_NEAR(cooker::kg_error_percent(d.positions, p, d.mesh.vertex_count, d.frames), r->kg_error_percent,
                1e-9 * target);
    EXPECT_LT(r->bytes.size(), previous_bytes);
    previous_bytes = r->bytes.size();
  }
}

// Property: tight targets are met, and approached rather than overshot, down to 0.001 %. The PCA's
// covariance and projections are summed in double: in float, their rounding left components the
// rate control could not resolve, and it fell back to every component at the finest steps.
TEST(GeometryRateControl, TightTargetsAreMetWithoutOvershooting) {
  Data d = make_data(24, 20, 40);
  d.positions = test::animate_grid(d.mesh, d.frames, 2e-6f);
  for (double target : {0.01, 0.003, 0.001}) {
    SCOPED_TRACE(target);
    auto r = cooker::encode_geometry_for_error(d.view(), d.connectivity, target);
    ASSERT_TRUE(r) << r.error().describe();
    EXPECT_LE(r->kg_error_percent, target);
    EXPECT_GT(r->kg_error_percent, 0.5 * target);
  }
}

// Property: a mesh far from the origin for its size (here 100 diagonals: at the finest steps its
// mean leaves the coder's range) still meets the target, animated or static.
TEST(GeometryRateControl, MeshFarFromTheOriginMeetsTheTarget) {
  for (bool animated : {true, false}) {
    SCOPED_TRACE(animated ? "animated" : "static");
    Data d = make_data(12, 12, 16);
    if (!animated)
      for (uint32_t f = 1; f < d.frames; ++f)
        std::copy_n(d.positions.begin(), size_t(d.mesh.vertex_count) * 3, d.positions.begin() + size_t(f) * d.mesh.vertex_count * 3);
    float low[3] = {1e30f, 1e30f, 1e30f}, high[3] = {-1e30f, -1e30f, -1e30f};
    for (size_t i = 0; i < d.positions.size(); ++i) {
      low[i % 3] = std::min(low[i % 3], d.positions[i]);
      high[i % 3] = std::max(high[i % 3], d.positions[i]);
    }
    const float diagonal = std::sqrt((high[0] - low[0]) * (high[0] - low[0]) + (high[1] - low[1]) * (high[1] - low[1]) +
                                     (high[2] - low[2]) * (high[2] - low[2]));
    for (size_t i = 0; i < d.positions.size(); i += 3) d.positions[i] += 100.0f * diagonal;
    for (double target : {0.2, 5.0}) {
      SCOPED_TRACE(target);
      auto r = cooker::encode_geometry_for_error(d.view(), d.connectivity, target);
      ASSERT_TRUE(r) << r.error().describe();
      EXPECT_LE(r->kg_error_percent, target);
    }
  }
}

// Property: with vertex weights (welded seams), the target holds for the KG error over the
// source vertices, each weighted vertex repeated as often as its weight says, and is approached
// (not met by a wide margin); the weights are checked.
TEST(GeometryRateControl, WeightedVerticesMeetTheTargetOverTheSourceVertices) {
  Data d = make_data(24, 20, 40);
  const uint32_t V = d.mesh.vertex_count;
  std::vector<float> weights(V, 1.0f);
  for (uint32_t v = 0; v < V; v += 5) weights[v] = float(2 + v % 3);  // every fifth vertex on a seam
  cooker::SegmentFrames frames = d.view();
  frames.weights = weights;
  const double target = 0.3;
  auto r = cooker::encode_geometry_for_error(frames, d.connectivity, target);
  ASSERT_TRUE(r) << r.error().describe();
  EXPECT_LE(r->kg_error_percent, target);
  EXPECT_GT(r->kg_error_percent, 0.9 * target);
  // The source vertices: each vertex repeated weight times.
  auto decoded = decode_geometry(r->bytes, d.connectivity);
  ASSERT_TRUE(decoded);
  std::vector<float> original, reconstructed, frame(size_t(V) * 3);
  uint32_t source_vertices = 0;
  for (float w : weights) source_vertices += uint32_t(w);
  for (uint32_t f = 0; f < d.frames; ++f) {
    decoded->reconstruct_frame(f, frame);
    for (uint32_t v = 0; v < V; ++v)
      for (uint32_t copy = 0; copy < uint32_t(weights[v]); ++copy)
        for (int a = 0; a < 3; ++a) {
          original.push_back(d.positions[(size_t(f) * V + v) * 3 + a]);
          reconstructed.push_back(frame[size_t(v) * 3 + a]);
        }
  }
  EXPECT_NEAR(cooker::kg_error_percent(original, reconstructed, source_vertices, d.frames), r->kg_error_percent,
              1e-6 * target);
  // Wrong weights are refused.
  std::vector<float> short_weights(V - 1, 1.0f), zero_weight(V, 1.0f);
  zero_weight[3] = 0.0f;
  frames.weights = short_weights;
  EXPECT_FALSE(cooker::encode_geometry_for_error(frames, d.connectivity, target));
  frames.weights = zero_weight;
  EXPECT_FALSE(cooker::encode_geometry_for_error(frames, d.connectivity, target));
}

TEST(GeometryRateControl, ByteIdenticalWhateverTheThreadCount) {
  // 3F = 150 < V, so the covariance path with its blocked, parallel products is used.
  Data d = make_data(50, 50, 50);
  std::vector<uint8_t> reference;
  for (uint32_t threads : {1u, 2u, 3u, 8u}) {
    cooker::GeometryEncodeOptions options;
    options.threads = threads;
    auto r = cooker::encode_geometry_for_error(d.view(), d.connectivity, 0.2, options);
    ASSERT_TRUE(r) << r.error().describe();
    if (reference.empty())
      reference = r->bytes;
    else
      EXPECT_EQ(r->bytes, reference) << threads << " threads";
  }
}

TEST(GeometryRateControl, SmallAndStaticInputs) {
  // One frame, one vertex, a static sheet: the target is still met (or the error is zero).
  for (uint32_t frames : {1u, 3u}) {
    for (uint32_t w : {1u, 2u, 6u}) {
      test::GridMesh mesh = test::make_grid(w, w);
      DecodedConnectivity c = test::make_connectivity(mesh.triangles, mesh.vertex_count);
      std::vector<float> p = test::animate_grid(mesh, 1, 0.0f);
      std::vector<float> all;
      for (uint32_t f = 0; f < frames; ++f) all.insert(all.end(), p.begin(), p.end());  // static
      auto r = cooker::encode_geometry_for_error({mesh.vertex_count, frames, all}, c, 0.5);
      ASSERT_TRUE(r) << r.error().describe();
      EXPECT_LE(r->kg_error_percent, 0.5) << w << "x" << w << ", " << frames << " frames";
      EXPECT_TRUE(decode_geometry(r->bytes, c));
    }
  }
}

TEST(GeometryRateControl, RejectsBadTargets) {
  Data d = make_data(4, 4, 4);
  EXPECT_FALSE(cooker::encode_geometry_for_error(d.view(), d.connectivity, 0.0));
  EXPECT_FALSE(cooker::encode_geometry_for_error(d.view(), d.connectivity, -1.0));
}

}  // namespace
}  // namespace coddyac
