// Exact round trip of the rest meshes of the real sequences in ../shared/assets (skipped when the
// assets are absent): same oriented triangles under the vertex map, traversal order kept.
#include "common/test_assets.h"
#include "connectivity/connectivity_test_support.h"

#include <coddyac/connectivity.h>
#include <coddyac/cooker/connectivity_encoder.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <unistd.h>
#include <filesystem>
#include <string>

namespace coddyac::test {
namespace {

// Unpacks only the rest mesh <name>.obj (the archive's first member) into a temporary folder.
Mesh load_rest_mesh(const std::string& folder, const std::string& name) {
  const std::filesystem::path archive = assets_dir() / folder / (name + ".tar.xz");
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("coddyac_connectivity_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string command = "tar xJf '" + archive.string() + "' -C '" + dir.string() + "' --occurrence=1 '" +
                              name + ".obj' 2>/dev/null";
  Mesh mesh;
  if (std::system(command.c_str()) == 0) mesh = read_obj_faces(dir / (name + ".obj"));
  std::filesystem::remove_all(dir);
  return mesh;
}

class AssetRoundTrip : public ::testing::TestWithParam<std::pair<const char*, const char*>> {};

TEST_P(AssetRoundTrip, RestMeshRoundTripsExactly) {
  const auto [folder, name] = GetParam();
  const std::string relative = std::string(folder) + "/" + name + ".tar.xz";
  if (!has_asset(relative)) GTEST_SKIP() << missing_asset_message(relative);
  const Mesh mesh = load_rest_mesh(folder, name);
  ASSERT_GT(mesh.triangle_count(), 0u) << "could not read " << relative;
  cooker::ConnectivityStats stats;
  auto encoded = cooker::encode_connectivity(mesh.triangles, mesh.vertex_count, &stats);
  ASSERT_TRUE(encoded.ok()) << encoded.error().describe();
  auto decoded = decode_connectivity(*encoded);
  ASSERT_TRUE(decoded.ok()) << decoded.error().describe();
  EXPECT_TRUE(same_triangles_under_map(mesh.triangles, *decoded));
  EXPECT_TRUE(well_formed(*decoded, mesh.vertex_count));
  EXPECT_TRUE(every_triangle_touches_an_earlier_one(*decoded));
  // The Edgebreaker connectivity (CLERS, holes, handles) within the project's 1.6 bits/triangle
  // target (measured: chicken 1.59, horse 1.08, cow 1.15); the vertex order is counted apart.
  EXPECT_LE(stats.bits_per_triangle, 1.6);
  std::printf("%s: %u vertices, %u triangles, %u runs, %u holes, %u cut vertices, %u gluings: %.3f bits/triangle, "
              "vertex map %.3f bits/vertex, all %.3f bits/triangle\n",
              name, mesh.vertex_count, mesh.triangle_count(), stats.components, stats.holes, stats.cut_vertices,
              stats.explicit_gluings, stats.bits_per_triangle, stats.vertex_map_bits_per_vertex,
              stats.total_bits_per_triangle);
}

INSTANTIATE_TEST_SUITE_P(Sequences, AssetRoundTrip,
                         ::testing::Values(std::pair{"seq-chickenCrossing", "chickenCrossing"},
                                           std::pair{"seq-horse-gallop", "horse-gallop"},
                                           std::pair{"seq-pcow", "pcow"}));

}  // namespace
}  // namespace coddyac::test
