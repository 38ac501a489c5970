// Exact round trips of the Edgebreaker codec on generated torture meshes: every test checks that
// decoding gives back the same multiset of oriented triangles under the vertex map, that the
// decoded numbering and map are well formed, and (for the traversal-order contract) that each
// triangle shares an edge with an earlier one of its component.
#include "connectivity/connectivity_test_support.h"

#include <coddyac/connectivity.h>
#include <coddyac/cooker/connectivity_encoder.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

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

// Property: a vertex of huge valence round-trips. A bipyramid over a ring of 100,000 vertices,
// numbered so that the vertex map's walk reaches a pole with all its ring neighbours new and out
// of order (every other ring vertex of half the ring before it): that batch of the frontier is
// sorted in n log n (an insertion sort had made it quadratic, seconds from a 600-byte stream).
TEST(ConnectivityRoundTrip, VertexOfHugeValence) {
  const uint32_t k = 100000;
  std::vector<uint32_t> ring(k, 0);
  uint32_t next = 0;
  for (uint32_t i = k / 2; i < k; i += 2) ring[i] = next++;
  const uint32_t top = next++;
  for (uint32_t i = 0; i < k; ++i)
    if (i < k / 2 || (i - k / 2) % 2 != 0) ring[i] = next++;
  const uint32_t bottom = next++;
  Mesh mesh;
  mesh.vertex_count = next;
  for (uint32_t i = 0; i < k; ++i) {
    mesh.add(top, ring[(i + 1) % k], ring[i]);
    mesh.add(bottom, ring[i], ring[(i + 1) % k]);
  }
  const RoundTrip out = round_trip(mesh, false);
  EXPECT_EQ(out.decoded.triangles.size(), mesh.triangles.size());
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
      // Zipping alone recovers every edge of a genus-0 surface (at most one refused zip per S).
      EXPECT_EQ(r.stats.explicit_gluings, 0u);
      EXPECT_LE(r.stats.zip_vetoes, r.stats.clers_counts[4]);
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
    // A handle costs a few explicit gluings, not a fraction of the mesh.
    EXPECT_LE(r.stats.explicit_gluings, 12 * genus) << "genus " << genus;
    std::printf("genus %u: %u triangles, %u explicit gluings, %u vetoes, %u runs, %.3f bits/tri (all %.3f)\n", genus,
                m.triangle_count(), r.stats.explicit_gluings, r.stats.zip_vetoes, r.stats.components,
                r.stats.bits_per_triangle, r.stats.total_bits_per_triangle);
  }
}

// An irregular closed surface (random diagonals and flips, valences 4..8) with patch holes: exact
// round trip, traversal order, and the Edgebreaker connectivity (CLERS + holes) within the
// project's target of 1.6 bits per triangle (about 1.35 measured; a regression guard).
TEST(ConnectivityRoundTrip, IrregularSphereWithPatchHoles) {
  std::mt19937 rng(8);
  Mesh m = make_irregular_sphere(40, 1.0, rng);
  ASSERT_EQ(m.triangle_count(), 12u * 40 * 40);
  cut_patch_holes(m, 12, 3, rng);
  RoundTrip r = round_trip(m);
  EXPECT_GE(r.stats.holes, 10u);
  EXPECT_EQ(r.stats.explicit_gluings, 0u);
  EXPECT_LT(r.stats.bits_per_triangle, 1.6);
  EXPECT_GT(r.stats.bits_per_triangle, 0.5);  // the generator is not trivially regular
  std::printf("irregular sphere: %u triangles, %u holes, %.3f bits/tri, vertex map %.3f bits/vertex\n",
              m.triangle_count(), r.stats.holes, r.stats.bits_per_triangle, r.stats.vertex_map_bits_per_vertex);
  // Its vertex order shuffled: same connectivity cost, only the vertex map grows.
  Mesh shuffled = m;
  shuffle_mesh(shuffled, rng);
  RoundTrip s = round_trip(shuffled);
  EXPECT_LT(s.stats.bits_per_triangle, 1.6);
  EXPECT_GT(s.stats.vertex_map_bits_per_vertex, r.stats.vertex_map_bits_per_vertex);
}

// The vertex map follows the input order whichever way it runs: a grid whose rows are numbered
// left to right or right to left at random costs little. (Version 4, which offered only + 1 of
// the triangle's corners, needed 2.8 bits per vertex here; version 5, the input indices near
// those of earlier neighbours, 1.5: the vertices met first through a column neighbour, 49 away,
// were not predicted; version 6, the walk in input order through the frontier, 0.53.)
TEST(ConnectivityRoundTrip, VertexMapFollowsNeighboursNumberedEitherWay) {
  constexpr uint32_t kSide = 48;
  Mesh m = make_grid(kSide, kSide);
  std::mt19937 rng(12);
  std::vector<uint32_t> renumber(m.vertex_count);
  for (uint32_t y = 0; y <= kSide; ++y) {
    const bool reversed = rng() & 1u;
    for (uint32_t x = 0; x <= kSide; ++x) renumber[y * (kSide + 1) + x] = y * (kSide + 1) + (reversed ? kSide - x : x);
  }
  for (uint32_t& v : m.triangles) v = renumber[v];
  RoundTrip r = round_trip(m);
  std::printf("grid with rows numbered either way: vertex map %.3f bits/vertex\n", r.stats.vertex_map_bits_per_vertex);
  EXPECT_LT(r.stats.vertex_map_bits_per_vertex, 1.0);
}

// Streams of version 5 (vertex map entries in output order, .cmp files of versions 4 to 7) still
// decode. The stream below was written by that version's encoder for a 5 x 4 grid numbered
// (7x + 3y) mod 20, which folds it onto itself (non-manifold edges and vertices: cut copies), with
// a hole, a fin on an interior edge, a degenerate triangle and an isolated vertex (21); the
// expected output is what that version's decoder gave. Version 6 keeps the traversal and so the
// output numbering: the current encoder's stream decodes to the same.
TEST(ConnectivityRoundTrip, Version5StreamsStillDecode) {
  const std::vector<uint32_t> kInput = {
      0, 7, 10, 0, 10, 3, 7, 14, 17, 7, 17, 10, 14, 1, 4, 14, 4, 17, 1, 8, 11, 1, 11, 4, 3, 10, 13, 3, 13, 6,
      10, 17, 0, 10, 0, 13, 4, 11, 14, 4, 14, 7, 6, 13, 16, 6, 16, 9, 13, 0, 3, 13, 3, 16, 0, 7, 10, 0, 10, 3,
      7, 14, 17, 7, 17, 10, 10, 0, 20, 0, 0, 10
  };
  const std::vector<uint8_t> kStream = {
      0x45, 0x42, 0x4b, 0x05, 0x16, 0x00, 0x00, 0x00, 0x2c, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x00,
      0x86, 0x85, 0x00, 0xc0, 0x69, 0x43, 0xf5, 0x34, 0xa8, 0xcd, 0x20, 0x9b, 0xef, 0x70, 0x72, 0xee, 0xff,
      0x03, 0xd1, 0x50, 0x1f, 0x77, 0x61, 0x5a, 0xf9, 0x0b, 0x6b, 0xc9, 0xa6, 0x79, 0xdf, 0x26, 0x83, 0xe0,
      0xab, 0xa7, 0x0d, 0x3b, 0xf1, 0x67, 0x5f, 0x5a, 0x48
  };
  const std::vector<uint32_t> kTriangles = {
      0, 1, 2, 1, 0, 3, 3, 0, 4, 4, 0, 5, 3, 2, 1, 1, 2, 6, 6, 2, 7, 7, 2, 1, 7, 1, 6, 7, 6, 8, 8, 6, 9, 9, 6,
      7, 10, 8, 9, 5, 3, 4, 5, 4, 11, 12, 4, 5, 12, 5, 11, 12, 11, 13, 14, 15, 16, 15, 14, 17, 17, 14, 18, 19,
      16, 15, 20, 21, 22, 2, 2, 1
  };
  const std::vector<uint32_t> kInputVertex = {
      7, 10, 0, 17, 14, 4, 13, 3, 6, 16, 9, 1, 11, 8, 7, 10, 0, 17, 14, 3, 0, 20, 10, 2, 5, 12, 15, 18, 19, 21
  };
  ASSERT_EQ(kStream[3], 5);
  auto old = decode_connectivity(kStream);
  ASSERT_TRUE(old.ok()) << old.error().describe();
  EXPECT_EQ(old->triangles, kTriangles);
  EXPECT_EQ(old->input_vertex, kInputVertex);
  EXPECT_EQ(old->input_vertex_count, 22u);
  auto encoded = cooker::encode_connectivity(kInput, 22);
  ASSERT_TRUE(encoded.ok());
  EXPECT_EQ((*encoded)[3], 6);
  auto current = decode_connectivity(*encoded);
  ASSERT_TRUE(current.ok()) << current.error().describe();
  EXPECT_EQ(current->triangles, kTriangles);
  EXPECT_EQ(current->input_vertex, kInputVertex);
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


// Holes touching the first triangle (input triangle 0 starts the traversal) in every way.
TEST(ConnectivityRoundTrip, HolesTouchingTheFirstTriangleInEveryWay) {
  // Grid 6x6: triangle 0 is (0,1,8), at the grid corner (two boundary edges already).
  round_trip(make_grid(6, 6));
  // Closed sphere, remove triangles around the start triangle t0 so the hole touches it by one
  // vertex, two vertices (not sharing an edge hole), all three vertices, one edge, two edges.
  const Mesh sphere = make_sphere(12, 8);
  const uint32_t* first = &sphere.triangles[0];
  auto shares = [&](uint32_t t) {
    int n = 0;
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j < 3; ++j) n += sphere.triangles[3 * t + k] == first[j] ? 1 : 0;
    }
    return n;
  };
  std::vector<uint32_t> edge_neighbours, vertex_neighbours;
  for (uint32_t t = 1; t < sphere.triangle_count(); ++t) {
    if (shares(t) == 2) edge_neighbours.push_back(t);
    if (shares(t) == 1) vertex_neighbours.push_back(t);
  }
  ASSERT_EQ(edge_neighbours.size(), 3u);
  auto without = [&](std::vector<uint32_t> removed) {
    Mesh m = sphere;
    std::sort(removed.rbegin(), removed.rend());
    for (uint32_t t : removed) m.triangles.erase(m.triangles.begin() + 3 * t, m.triangles.begin() + 3 * t + 3);
    return m;
  };
  round_trip(without({edge_neighbours[0]}));                                          // by one edge
  round_trip(without({edge_neighbours[0], edge_neighbours[1]}));                      // by two edges
  round_trip(without({edge_neighbours[0], edge_neighbours[1], edge_neighbours[2]}));  // by three (cut off)
  for (size_t i = 0; i < vertex_neighbours.size(); ++i) {
    round_trip(without({vertex_neighbours[i]}));                         // by one vertex
    round_trip(without({vertex_neighbours[i], vertex_neighbours[(i + 3) % vertex_neighbours.size()]}));
  }
  std::vector<uint32_t> all_vertex(vertex_neighbours);
  round_trip(without(all_vertex));  // by its three vertices, the first triangle keeps its edges
}

TEST(ConnectivityRoundTrip, ThousandsOfComponentsAndTriangleSoup) {
  Mesh many;
  std::mt19937 rng(5);
  for (int i = 0; i < 1500; ++i) {
    switch (i % 4) {
      case 0: append_mesh(many, make_tetrahedron()); break;
      case 1: append_mesh(many, make_grid(1 + rng() % 3, 1 + rng() % 2)); break;
      case 2: append_mesh(many, make_sphere(3 + rng() % 3, 2 + rng() % 2)); break;
      default: {
        Mesh one;
        one.vertex_count = 3;
        one.add(0, 1, 2);
        append_mesh(many, one);
      }
    }
  }
  many.vertex_count += 25;  // isolated vertices at the end
  round_trip(many);
  shuffle_mesh(many, rng);
  RoundTrip r = round_trip(many);
  EXPECT_EQ(r.stats.isolated_vertices, 25u);

  Mesh soup;
  soup.vertex_count = 3000;
  for (uint32_t t = 0; t < 1000; ++t) soup.add(3 * t, 3 * t + 1, 3 * t + 2);
  shuffle_mesh(soup, rng);
  r = round_trip(soup);
  EXPECT_EQ(r.stats.holes, 1000u);
}

TEST(ConnectivityRoundTrip, NonManifoldInputIsCutAndRestored) {
  // Bowtie: two triangles sharing only a vertex.
  Mesh bowtie;
  bowtie.vertex_count = 5;
  bowtie.add(0, 1, 2);
  bowtie.add(0, 3, 4);
  RoundTrip r = round_trip(bowtie, false);
  // Two tetrahedra glued at one vertex (closed bowtie): the vertex is cut in two.
  Mesh double_tet = make_tetrahedron();
  Mesh second = make_tetrahedron();
  for (uint32_t& i : second.triangles) i = i == 0 ? 0 : i + 3;
  double_tet.vertex_count = 7;
  double_tet.triangles.insert(double_tet.triangles.end(), second.triangles.begin(), second.triangles.end());
  r = round_trip(double_tet, false);
  EXPECT_EQ(r.stats.cut_vertices, 1u);
  EXPECT_EQ(r.decoded.decoded_vertex_count(), 8u);
  // Three and four triangles on one edge (0,1).
  for (uint32_t fins : {3u, 4u, 7u}) {
    Mesh book;
    book.vertex_count = 2 + fins;
    for (uint32_t k = 0; k < fins; ++k) {
      if (k % 2) book.add(0, 1, 2 + k);
      else book.add(1, 0, 2 + k);
    }
    round_trip(book, false);
  }
  // Neighbours with opposite orientation.
  Mesh flipped = make_grid(5, 5);
  for (uint32_t t = 0; t < flipped.triangle_count(); t += 3) std::swap(flipped.triangles[3 * t], flipped.triangles[3 * t + 1]);
  round_trip(flipped, false);
  // Moebius strip: a band of quads closed with a half twist (non-orientable).
  Mesh moebius;
  const uint32_t n = 12;
  moebius.vertex_count = 2 * n;
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t a = i, b = n + i;
    const uint32_t c = i + 1 < n ? i + 1 : n;   // the twist: top joins bottom
    const uint32_t d = i + 1 < n ? n + i + 1 : 0;
    moebius.add(a, c, d);
    moebius.add(a, d, b);
  }
  round_trip(moebius, false);
  // Degenerate triangles (every repeat pattern) and duplicates.
  Mesh degenerate = make_sphere(6, 4);
  degenerate.add(0, 0, 1);
  degenerate.add(2, 3, 3);
  degenerate.add(4, 5, 4);
  degenerate.add(6, 6, 6);
  degenerate.add(7, 7, 7);
  r = round_trip(degenerate, false);
  EXPECT_EQ(r.decoded.triangle_count(), degenerate.triangle_count());
  Mesh duplicates = make_sphere(6, 4);
  for (uint32_t t = 0; t < 10; ++t) {
    duplicates.triangles.insert(duplicates.triangles.end(), duplicates.triangles.begin() + 3 * t,
                                duplicates.triangles.begin() + 3 * t + 3);
  }
  duplicates.triangles.insert(duplicates.triangles.end(), duplicates.triangles.begin(), duplicates.triangles.begin() + 3);
  round_trip(duplicates, false);
  // A vertex used only by a degenerate triangle, and a whole mesh of degenerate triangles.
  Mesh only_degenerate;
  only_degenerate.vertex_count = 4;
  only_degenerate.add(3, 3, 1);
  only_degenerate.add(0, 0, 0);
  round_trip(only_degenerate, false);
}

// Random meshes: holes, handles, non-manifold joins, orientation flips, duplicates, degenerate
// triangles, shuffled orders; each must round-trip exactly.
TEST(ConnectivityProperty, RandomMeshesRoundTripExactly) {
#if defined(__SANITIZE_ADDRESS__)
  const int cases = 300;
#else
  const int cases = 2000;
#endif
  std::mt19937 rng(20240611);
  for (int i = 0; i < cases; ++i) {
    Mesh m;
    const int kind = int(rng() % 4);
    if (kind == 0) m = make_sphere(3 + rng() % 10, 2 + rng() % 8);
    if (kind == 1) m = make_torus(3 + rng() % 8, 3 + rng() % 8);
    if (kind == 2) m = make_grid(1 + rng() % 8, 1 + rng() % 8);
    if (kind == 3) {
      m = make_sphere(6 + rng() % 10, 5 + rng() % 6);
      add_random_handles(m, 1 + rng() % 3, rng);
    }
    const bool manifold_only = rng() % 2 == 0;
    if (rng() % 2) punch_holes(m, rng() % 6, rng);
    if (!manifold_only) {
      // Non-manifold joins: merge random vertex pairs, flip and duplicate triangles.
      const uint32_t merges = rng() % 4;
      for (uint32_t k = 0; k < merges && m.vertex_count > 1; ++k) {
        const uint32_t from = uint32_t(rng() % m.vertex_count), to = uint32_t(rng() % m.vertex_count);
        for (uint32_t& v : m.triangles) v = v == from ? to : v;
      }
      if (m.triangle_count() > 0) {
        for (uint32_t k = rng() % 3; k > 0; --k) {
          const uint32_t t = uint32_t(rng() % m.triangle_count());
          std::swap(m.triangles[3 * t], m.triangles[3 * t + 1]);
        }
        for (uint32_t k = rng() % 3; k > 0; --k) {
          const uint32_t t = uint32_t(rng() % m.triangle_count());
          m.triangles.insert(m.triangles.end(), m.triangles.begin() + 3 * t, m.triangles.begin() + 3 * t + 3);
        }
      }
      if (rng() % 3 == 0) {
        Mesh other = make_tetrahedron();
        append_mesh(m, other);
      }
    }
    m.vertex_count += rng() % 3;  // isolated vertices
    shuffle_mesh(m, rng);
    SCOPED_TRACE("case " + std::to_string(i));
    // Merging vertices can create non-manifold geometry; holes alone keep traversal order checkable
    // except where removed triangles leave bowties, which is fine for exactness.
    round_trip(m, false);
    if (::testing::Test::HasFailure()) return;
  }
}

// Traversal order on manifold inputs (with holes and handles, shuffled): every triangle but the
// first of a component shares an edge with an earlier one.
TEST(ConnectivityProperty, TraversalOrderKeepsTrianglesAdjacent) {
  std::mt19937 rng(99);
  for (int i = 0; i < 200; ++i) {
    Mesh m = i % 2 ? make_sphere(5 + rng() % 20, 4 + rng() % 10) : make_torus(3 + rng() % 10, 3 + rng() % 10);
    // Holes that keep the surface manifold: remove the fan of a few far-apart vertices.
    const uint32_t holes = rng() % 4;
    for (uint32_t h = 0; h < holes; ++h) {
      const uint32_t v = uint32_t(rng() % m.vertex_count);
      std::vector<uint32_t> kept;
      for (uint32_t t = 0; t < m.triangle_count(); ++t) {
        const uint32_t* w = &m.triangles[3 * t];
        if (w[0] != v && w[1] != v && w[2] != v) kept.insert(kept.end(), w, w + 3);
      }
      if (!kept.empty()) m.triangles = kept;
    }
    shuffle_mesh(m, rng);
    SCOPED_TRACE("case " + std::to_string(i));
    round_trip(m, true);
    if (::testing::Test::HasFailure()) return;
  }
}

}  // namespace
}  // namespace coddyac::test
