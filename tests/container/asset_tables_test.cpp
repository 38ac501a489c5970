// The asset tables (MESH, CLIP, SMAP, RATR, MATL, IMAG): exact round trips of what the cooker
// writes, and refusal of hostile counts without allocating for them.
#include <coddyac/asset.h>
#include <coddyac/cooker/container_writer.h>

#include "asset/asset_tables.h"
#include "asset/container.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

// Records the largest single allocation, so a test can show that a hostile count was refused
// before anything of its size was allocated. Under AddressSanitizer the sanitizer's allocator
// stays in place (it aborts on huge allocations itself, which fails the test just as well).
#if defined(__SANITIZE_ADDRESS__)
#define CODDYAC_TRACK_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define CODDYAC_TRACK_ALLOCATIONS 0
#endif
#endif
#ifndef CODDYAC_TRACK_ALLOCATIONS
#define CODDYAC_TRACK_ALLOCATIONS 1
#endif

namespace {
std::atomic<size_t> g_largest_allocation{0};
}  // namespace

#if CODDYAC_TRACK_ALLOCATIONS
void* operator new(size_t size) {
  size_t seen = g_largest_allocation.load(std::memory_order_relaxed);
  while (size > seen && !g_largest_allocation.compare_exchange_weak(seen, size)) {
  }
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
// GCC sees malloc inside the replaced operator new and warns about free here; the pairing is right.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop
#endif

namespace coddyac {
namespace {

// A strip of quads over a 4 x 3 grid of welded vertices, as a decoder would return it (identity
// vertex map), for the tables that follow the decoded triangle order.
DecodedConnectivity grid_connectivity() {
  DecodedConnectivity c;
  const uint32_t w = 4, h = 3;
  for (uint32_t y = 0; y + 1 < h; ++y) {
    for (uint32_t x = 0; x + 1 < w; ++x) {
      uint32_t a = y * w + x, b = a + 1, d = a + w, e = d + 1;
      c.triangles.insert(c.triangles.end(), {a, b, e, a, e, d});
    }
  }
  c.input_vertex_count = w * h;
  for (uint32_t v = 0; v < w * h; ++v) c.input_vertex.push_back(v);
  return c;
}

// Property: first-appearance maps round-trip exactly, including long back references.
TEST(AssetTables, FirstAppearanceMapRoundTrip) {
  std::mt19937 random(7);
  std::vector<uint32_t> map;
  uint32_t next = 0;
  for (int i = 0; i < 5000; ++i) {
    if (next == 0 || random() % 3 == 0) {
      map.push_back(next++);
    } else {
      map.push_back(random() % next);
    }
  }
  std::vector<uint8_t> stream;
  format::encode_first_appearance_map(map, stream);
  auto decoded = format::decode_first_appearance_map(stream, uint32_t(map.size()), next, "test");
  ASSERT_TRUE(decoded.ok()) << decoded.error().describe();
  EXPECT_EQ(*decoded, map);
  // Claiming a different number of distinct ids is an error.
  EXPECT_FALSE(format::decode_first_appearance_map(stream, uint32_t(map.size()), next + 1, "test").ok());
}

// Property: render attributes (render->vertex map, texcoords, per-corner render vertex along
// seams) round-trip exactly.
TEST(AssetTables, RenderAttributesRoundTrip) {
  DecodedConnectivity c = grid_connectivity();
  format::RenderAttributes attributes;
  // Vertices 1, 5 and 9 (a column) lie on a UV seam: two render vertices each.
  std::vector<uint32_t> seam_copy(12, ~0u);
  for (uint32_t v = 0; v < 12; ++v) {
    attributes.render_to_vertex.push_back(v);
    if (v % 4 == 1) {
      seam_copy[v] = uint32_t(attributes.render_to_vertex.size());
      attributes.render_to_vertex.push_back(v);
    }
  }
  uint32_t render_count = uint32_t(attributes.render_to_vertex.size());
  for (uint32_t r = 0; r < render_count; ++r) {
    attributes.texcoords.push_back(float(r) * 0.25f);
    attributes.texcoords.push_back(1.0f - float(r) * 0.125f);
  }
  // Render vertex of each corner: left of the seam uses the first copy, right uses the second.
  std::vector<uint32_t> first_render(12);
  for (uint32_t r = render_count; r-- > 0;) first_render[attributes.render_to_vertex[r]] = r;
  for (size_t t = 0; t < c.triangles.size() / 3; ++t) {
    uint32_t column = (c.triangles[t * 3] % 4);
    for (int k = 0; k < 3; ++k) {
      uint32_t v = c.triangles[t * 3 + k];
      bool right_of_seam = column >= 1 && seam_copy[v] != ~0u;
      attributes.corner_render.push_back(right_of_seam ? seam_copy[v] : first_render[v]);
    }
  }
  format::MeshCounts counts;
  counts.vertex_count = 12;
  counts.render_vertex_count = render_count;
  counts.flags = format::kMeshFlagTexcoords;
  std::vector<uint8_t> bytes = format::write_render_attributes(attributes, c);
  auto decoded = format::read_render_attributes(bytes, counts, c);
  ASSERT_TRUE(decoded.ok()) << decoded.error().describe();
  EXPECT_EQ(decoded->render_to_vertex, attributes.render_to_vertex);
  EXPECT_EQ(decoded->texcoords, attributes.texcoords);
  EXPECT_EQ(decoded->corner_render, attributes.corner_render);
  // Every truncation of the chunk is an error.
  for (size_t length = 0; length < bytes.size(); ++length) {
    EXPECT_FALSE(format::read_render_attributes(std::span(bytes).first(length), counts, c).ok()) << length;
  }
}

// Property: materials and per-triangle material ids round-trip exactly.
TEST(AssetTables, MaterialsRoundTrip) {
  format::MaterialTable table;
  table.materials = {Material{"skin", {1, 0.5f, 0.25f, 1}, -1}, Material{"cloth", {0.2f, 0.3f, 0.4f, 0.5f}, 0},
                     Material{"metal", {1, 1, 1, 1}, -1}};
  for (uint32_t t = 0; t < 300; ++t) table.triangle_material.push_back((t / 17 + t % 5 / 4) % 3);
  format::MeshCounts counts;
  counts.material_count = 3;
  counts.image_count = 1;
  counts.triangle_count = 300;
  auto decoded = format::read_materials(format::write_materials(table), counts);
  ASSERT_TRUE(decoded.ok()) << decoded.error().describe();
  EXPECT_EQ(decoded->triangle_material, table.triangle_material);
  ASSERT_EQ(decoded->materials.size(), 3u);
  EXPECT_EQ(decoded->materials[1].name, "cloth");
  EXPECT_EQ(decoded->materials[1].base_color_factor, table.materials[1].base_color_factor);
  EXPECT_EQ(decoded->materials[1].base_color_image, 0);
  // An image index beyond the images present is refused.
  counts.image_count = 0;
  EXPECT_FALSE(format::read_materials(format::write_materials(table), counts).ok());
}

// Property: clip tables round-trip, and tables whose segments do not tile their clip are refused.
TEST(AssetTables, ClipTableChecksSegmentsTileClips) {
  format::ClipTable table;
  table.clips = {ClipInfo{"walk", 30, 25, 0, 2, {-1, -2, -3}, {1, 2, 3}}, ClipInfo{"run", 24, 10, 2, 1, {}, {1, 1, 1}}};
  table.segments = {SegmentInfo{0, 0, 16, 8, 0}, SegmentInfo{0, 16, 9, 6, 0}, SegmentInfo{1, 0, 10, 4, 0}};
  format::MeshCounts counts;
  counts.clip_count = 2;
  counts.segment_count = 3;
  auto decoded = format::read_clip_table(format::write_clip_table(table), counts, AssetLimits{});
  ASSERT_TRUE(decoded.ok()) << decoded.error().describe();
  EXPECT_EQ(decoded->clips[0].name, "walk");
  EXPECT_EQ(decoded->clips[0].bounds_min[2], -3.0f);
  EXPECT_EQ(decoded->segments[1].first_frame, 16u);
  EXPECT_EQ(decoded->segments[2].basis_count, 4u);

  format::ClipTable gap = table;
  gap.segments[1].first_frame = 17;
  EXPECT_FALSE(format::read_clip_table(format::write_clip_table(gap), counts, AssetLimits{}).ok());
  AssetLimits few_bases;
  few_bases.max_bases = 7;
  auto limited = format::read_clip_table(format::write_clip_table(table), counts, few_bases);
  ASSERT_FALSE(limited.ok());
  EXPECT_EQ(limited.error().code, ErrorCode::limit_exceeded);
}

std::vector<uint8_t> container_with_mesh(const format::MeshCounts& counts) {
  cooker::ContainerWriter writer;
  writer.add_chunk(format::kChunkMesh, 0, format::write_mesh_counts(counts), true);
  return writer.finish();
}

// Property: a header claiming billions of vertices or triangles is refused as over the limits,
// and nothing near that size is allocated on the way.
TEST(AssetTables, BillionsOfVerticesRefusedWithoutAllocating) {
  format::MeshCounts counts;
  counts.source_vertex_count = counts.render_vertex_count = counts.vertex_count = 3'000'000'000u;
  counts.triangle_count = 100;
  counts.clip_count = counts.segment_count = counts.material_count = 1;
  std::vector<uint8_t> file = container_with_mesh(counts);
  g_largest_allocation = 0;
  auto asset = Asset::open_memory(file);
  ASSERT_FALSE(asset.ok());
  EXPECT_EQ(asset.error().code, ErrorCode::limit_exceeded);
  EXPECT_LT(g_largest_allocation.load(), size_t(1) << 20);

  counts.source_vertex_count = counts.render_vertex_count = counts.vertex_count = 100;
  counts.triangle_count = 4'000'000'000u;
  g_largest_allocation = 0;
  asset = Asset::open_memory(container_with_mesh(counts));
  ASSERT_FALSE(asset.ok());
  EXPECT_EQ(asset.error().code, ErrorCode::limit_exceeded);
  EXPECT_LT(g_largest_allocation.load(), size_t(1) << 20);

  // Counts within the limits, but billions of segments and clips: refused (their chunks are not
  // there) without allocating per segment.
  counts.triangle_count = 100;
  counts.clip_count = counts.segment_count = 2'000'000'000u;
  g_largest_allocation = 0;
  asset = Asset::open_memory(container_with_mesh(counts));
  ASSERT_FALSE(asset.ok());
  EXPECT_LT(g_largest_allocation.load(), size_t(1) << 20);
}

// Property: the MESH limit error names the count that is over it.
TEST(AssetTables, MeshLimitNamesTheCountOverIt) {
  format::MeshCounts counts;
  counts.source_vertex_count = counts.render_vertex_count = counts.vertex_count = 100;
  counts.triangle_count = 100;
  counts.clip_count = counts.segment_count = counts.material_count = 1;
  counts.render_vertex_count = 1u << 25;
  auto asset = Asset::open_memory(container_with_mesh(counts));
  ASSERT_FALSE(asset.ok());
  EXPECT_EQ(asset.error().code, ErrorCode::limit_exceeded);
  EXPECT_NE(asset.error().message.find(std::to_string(1u << 25) + " render vertices"), std::string::npos)
      << asset.error().message;
}

// Property: a chunk with bytes beyond its tables, a singleton chunk with a non-zero index, a name
// over the format's limit and an image of another MIME type are refused, each with its reason.
TEST(AssetTables, TablesMustEndWhereTheirChunkEnds) {
  format::MeshCounts counts;
  counts.source_vertex_count = counts.render_vertex_count = counts.vertex_count = 10;
  counts.clip_count = counts.segment_count = counts.material_count = 1;
  std::vector<uint8_t> mesh = format::write_mesh_counts(counts);
  mesh.push_back(0);
  auto longer = format::read_mesh_counts(mesh, AssetLimits{});
  ASSERT_FALSE(longer.ok());
  EXPECT_EQ(longer.error().code, ErrorCode::corrupt);

  cooker::ContainerWriter writer;
  writer.add_chunk(format::kChunkMesh, 3, format::write_mesh_counts(counts), true);
  auto indexed = Asset::open_memory(writer.finish());
  ASSERT_FALSE(indexed.ok());
  EXPECT_NE(indexed.error().message.find("index is not 0"), std::string::npos) << indexed.error().message;

  Image image{std::string(format::kMaxNameLength + 1, 'n'), "image/png", {1, 2, 3}};
  auto long_name = format::read_image(format::write_image(image));
  ASSERT_FALSE(long_name.ok());
  EXPECT_EQ(long_name.error().code, ErrorCode::corrupt);
  EXPECT_NE(long_name.error().message.find("longer than"), std::string::npos) << long_name.error().message;
  image.name = "ok";
  ASSERT_TRUE(format::read_image(format::write_image(image)).ok());
  image.mime_type = "application/x-other";
  auto other_type = format::read_image(format::write_image(image));
  ASSERT_FALSE(other_type.ok());
  EXPECT_EQ(other_type.error().code, ErrorCode::unsupported);
  image.mime_type = "image/jpeg";
  std::vector<uint8_t> trailing = format::write_image(image);
  trailing.push_back(0);
  EXPECT_FALSE(format::read_image(trailing).ok());
}

// Property: a critical chunk of an unknown type makes the file unsupported; a non-critical one is
// skipped (the file is then judged on its other chunks, here: missing TOPO).
TEST(AssetTables, UnknownChunksSkippedUnlessCritical) {
  format::MeshCounts counts;
  counts.source_vertex_count = counts.render_vertex_count = counts.vertex_count = 10;
  counts.clip_count = counts.segment_count = counts.material_count = 1;
  for (bool critical : {false, true}) {
    cooker::ContainerWriter writer;
    writer.add_chunk(format::kChunkMesh, 0, format::write_mesh_counts(counts), true);
    writer.add_chunk({'N', 'E', 'W', '!'}, 0, {1, 2, 3}, critical);
    auto asset = Asset::open_memory(writer.finish());
    ASSERT_FALSE(asset.ok());
    if (critical) {
      EXPECT_EQ(asset.error().code, ErrorCode::unsupported) << asset.error().describe();
    } else {
      EXPECT_EQ(asset.error().code, ErrorCode::corrupt) << asset.error().describe();
      EXPECT_NE(asset.error().message.find("TOPO"), std::string::npos) << asset.error().message;
    }
  }
}

}  // namespace
}  // namespace coddyac
