// Exact round trips of the Edgebreaker codec on generated torture meshes: every test checks that
// decoding gives back the same multiset of oriented triangles under the vertex map, that the
// decoded numbering and map are well formed, and (for the traversal-order contract) that each
// triangle shares an edge with an earlier one of its component.
#include "connectivity/connectivity_test_support.h"

#include <coddyac/connectivity.h>
#include <coddyac/cooker/connectivity_encoder.h>

#include <gtest/gtest.h>

#include <cstdio>

namespace coddyac::test {
namespace {

struct RoundTrip {
  DecodedConnectivity decoded;
  cooker::ConnectivityStats stats;
  size_t bytes = 0;
};

// Encodes, decodes and checks exactness; `check_order` also checks the traversal-order contract.
RoundTrip round_trip(const Mesh& mesh, bool check_order = true) {
  RoundTrip out;
  auto encoded = cooker::encode_connectivity(mesh.triangles, mesh.vertex_count, &out.stats);
  EXPECT_TRUE(encoded.ok()) << (encoded.ok() ? "" : encoded.error().describe());
  if (!encoded.ok()) return out;
  out.bytes = encoded->size();
  auto decoded = decode_connectivity(*encoded);
  EXPECT_TRUE(decoded.ok()) << (decoded.ok() ? "" : decoded.error().describe());
  if (!decoded.ok()) return out;
  out.decoded = std::move(decoded.value());
  EXPECT_TRUE(same_triangles_under_map(mesh.triangles, out.decoded));
  EXPECT_TRUE(well_formed(out.decoded, mesh.vertex_count));
  if (check_order) {
    EXPECT_TRUE(every_triangle_touches_an_earlier_one(out.decoded));
  }
  return out;
}

TEST(ConnectivityRoundTrip, EmptyMeshAndIsolatedVerticesOnly) {
  Mesh empty;
  RoundTrip r = round_trip(empty);
  EXPECT_EQ(r.decoded.triangle_count(), 0u);
  Mesh isolated;
  isolated.vertex_count = 17;
  r = round_trip(isolated);
  EXPECT_EQ(r.decoded.decoded_vertex_count(), 17u);
}

TEST(ConnectivityRoundTrip, SingleTriangle) {
  Mesh m;
  m.vertex_count = 3;
  m.add(2, 0, 1);
  RoundTrip r = round_trip(m);
  EXPECT_EQ(r.decoded.triangle_count(), 1u);
  EXPECT_EQ(r.stats.holes, 1u);
}

TEST(ConnectivityRoundTrip, ClosedGenusZeroSurfaces) {
  round_trip(make_tetrahedron());
  for (uint32_t around : {3u, 4u, 7u, 32u}) {
    for (uint32_t rings : {2u, 3u, 9u, 20u}) {
      RoundTrip r = round_trip(make_sphere(around, rings));
      EXPECT_EQ(r.stats.holes, 0u);
      EXPECT_EQ(r.stats.cut_vertices, 0u);
      // Zipping alone recovers every edge of a genus-0 surface.
      EXPECT_EQ(r.stats.explicit_gluings, 0u);
      EXPECT_EQ(r.stats.zip_vetoes, 0u);
    }
  }
}

TEST(ConnectivityRoundTrip, TorusHasOneHandle) {
  for (uint32_t u : {3u, 5u, 16u}) {
    for (uint32_t v : {3u, 4u, 11u}) round_trip(make_torus(u, v));
  }
}

TEST(ConnectivityRoundTrip, GenusUpToFiftyBySurgery) {
  std::mt19937 rng(42);
  for (uint32_t genus : {1u, 2u, 5u, 13u, 50u}) {
    Mesh m = make_sphere(60, 40);
    add_random_handles(m, genus, rng);
    RoundTrip r = round_trip(m);
    EXPECT_EQ(r.stats.cut_vertices, 0u) << "genus " << genus;
    EXPECT_EQ(r.stats.holes, 0u) << "genus " << genus;
    std::printf("genus %u: %u triangles, %u explicit gluings, %u vetoes, %u runs, %.3f bits/tri (traversal %.3f)\n", genus,
                m.triangle_count(), r.stats.explicit_gluings, r.stats.zip_vetoes, r.stats.components,
                r.stats.bits_per_triangle, r.stats.traversal_bytes * 8.0 / m.triangle_count());
  }
}

TEST(ConnectivityRoundTrip, OpenGridsAndHoles) {
  round_trip(make_grid(1, 1));
  round_trip(make_grid(7, 3));
  round_trip(make_grid(40, 40));
  std::mt19937 rng(3);
  for (int i = 0; i < 20; ++i) {
    Mesh m = make_sphere(20, 15);
    punch_holes(m, 1 + rng() % 30, rng);
    round_trip(m);
  }
}

}  // namespace
}  // namespace coddyac::test
