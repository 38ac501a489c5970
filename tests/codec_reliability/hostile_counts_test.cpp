// Files that claim huge counts (billions of vertices, frames, bases, clips, bytes) behind valid
// checksums: each is refused, and refusing it allocates next to nothing, which shows that the
// count was checked against the bytes present and the limits before anything was allocated.
#include "allocation_counter.h"
#include "small_asset.h"

#include "connectivity/connectivity_format.h"
#include "geometry/geometry_decoder.h"

#include "geometry/geometry_format.h"

#include <gtest/gtest.h>

#include <cstring>
#include <optional>
#include <tuple>

namespace coddyac {
namespace {

// Loading the ~1 KB valid asset allocates a few KB; a refusal must stay far below anything
// proportional to the claimed counts (the smallest claim below is 2^16 x 1024 floats = 256 MB).
constexpr uint64_t kSmallAllocation = 256 * 1024;

const std::vector<uint8_t>& small_file() {
  static const std::vector<uint8_t> file = [] {
    auto built = test::build_small_asset();
    if (!built) ADD_FAILURE() << built.error().describe();
    return built ? built->file : std::vector<uint8_t>{};
  }();
  return file;
}

struct Patch {
  format::ChunkType chunk;
  uint32_t index;
  size_t offset;  // within the chunk
  uint64_t value;
  int width;  // 4 or 8 bytes
};

// The valid file with `patches` written and every checksum recomputed.
std::vector<uint8_t> patched(std::initializer_list<Patch> patches) {
  std::vector<uint8_t> file = small_file();
  for (const Patch& p : patches) {
    auto chunk = test::find_chunk(small_file(), p.chunk, p.index);  // located in the pristine file
    EXPECT_TRUE(chunk.has_value()) << format::chunk_type_name(p.chunk);
    if (!chunk || p.offset + size_t(p.width) > chunk->size) {
      ADD_FAILURE() << "patch outside " << format::chunk_type_name(p.chunk);
      continue;
    }
    uint8_t* at = file.data() + chunk->offset + p.offset;
    if (p.width == 8) {
      fuzz::store_u64(at, p.value);
    } else {
      fuzz::store_u32(at, uint32_t(p.value));
    }
  }
  fuzz::fix_container_checksums(file);
  return file;
}

void expect_refused_cheaply(const std::vector<uint8_t>& file, const char* what) {
  std::optional<Error> error;
  const test::AllocationStats stats = test::measure_allocations([&] { error = test::load_everything(file); });
  ASSERT_TRUE(error.has_value()) << what << ": accepted";
  EXPECT_NE(error->code, ErrorCode::internal) << what << ": " << error->describe();
  EXPECT_LT(stats.total_bytes, kSmallAllocation) << what << " (" << error->describe() << "): allocated "
                                                 << stats.total_bytes << " bytes, largest " << stats.largest_bytes;
}

using format::kChunkClips, format::kChunkGeometry, format::kChunkImage, format::kChunkMaterials, format::kChunkMesh,
    format::kChunkRenderAttributes, format::kChunkSourceMap, format::kChunkTopology;

TEST(HostileCounts, ValidAssetLoadsWithFewAllocations) {
  // Property: the baseline: the valid file loads, and loading it allocates little (so the bound
  // used by the other tests separates "checked first" from "allocated what the file claimed").
  ASSERT_FALSE(small_file().empty());
  std::optional<Error> error;
  const test::AllocationStats stats = test::measure_allocations([&] { error = test::load_everything(small_file()); });
  ASSERT_FALSE(error.has_value()) << error->describe();
  std::printf("[ info ] loading %zu bytes allocated %llu bytes in %llu blocks\n", small_file().size(),
              static_cast<unsigned long long>(stats.total_bytes), static_cast<unsigned long long>(stats.count));
  EXPECT_LT(stats.total_bytes, kSmallAllocation / 4);
}

TEST(HostileCounts, MeshCountsBeyondTheLimits) {
  // Property: MESH counts above AssetLimits are refused at open.
  expect_refused_cheaply(patched({{kChunkMesh, 0, 0, 0xFFFFFFFFu, 4}}), "4 billion source vertices");
  expect_refused_cheaply(patched({{kChunkMesh, 0, 0, 0xFFFFFFFFu, 4}, {kChunkMesh, 0, 4, 0xFFFFFFFFu, 4},
                                  {kChunkMesh, 0, 8, 0xFFFFFFFFu, 4}}),
                         "4 billion vertices in every space");
  expect_refused_cheaply(patched({{kChunkMesh, 0, 12, 0xFFFFFFFFu, 4}}), "4 billion triangles");
}

TEST(HostileCounts, MeshCountsAtTheLimitsWithoutTheBytes) {
  // Property: counts within the limits but far beyond what the chunks hold are refused without
  // allocating for them (the chunk decoders check them against their bytes).
  const uint64_t vertices = 1u << 24, triangles = 1u << 25;
  expect_refused_cheaply(patched({{kChunkMesh, 0, 0, vertices, 4}, {kChunkMesh, 0, 4, vertices, 4},
                                  {kChunkMesh, 0, 8, vertices, 4}}),
                         "2^24 vertices");
  expect_refused_cheaply(patched({{kChunkMesh, 0, 4, vertices, 4}, {kChunkMesh, 0, 0, vertices, 4},
                                  {kChunkRenderAttributes, 0, 0, vertices, 4}, {kChunkSourceMap, 0, 0, vertices, 4}}),
                         "2^24 render vertices in MESH, SMAP and RATR");
  expect_refused_cheaply(patched({{kChunkMesh, 0, 12, triangles, 4}}), "2^25 triangles");
  expect_refused_cheaply(patched({{kChunkMesh, 0, 16, 1u << 30, 4}, {kChunkMesh, 0, 20, 1u << 30, 4}}),
                         "2^30 clips and segments in MESH");
  expect_refused_cheaply(patched({{kChunkMesh, 0, 24, 1u << 30, 4}}), "2^30 materials in MESH");
  expect_refused_cheaply(patched({{kChunkMesh, 0, 28, 1u << 30, 4}}), "2^30 images in MESH");
}

TEST(HostileCounts, TablesClaimingMoreThanTheirChunk) {
  // Property: CLIP, MATL and IMAG counts and lengths beyond their chunk are refused cheaply.
  expect_refused_cheaply(patched({{kChunkMesh, 0, 16, 0x7FFFFFFF, 4}, {kChunkMesh, 0, 20, 0x7FFFFFFF, 4},
                                  {kChunkClips, 0, 0, 0x7FFFFFFF, 4}, {kChunkClips, 0, 4, 0x7FFFFFFF, 4}}),
                         "2^31 clips and segments in MESH and CLIP");
  expect_refused_cheaply(patched({{kChunkClips, 0, 8, 0xFFFFFFF0u, 4}}), "a clip name of 4 GB");
  expect_refused_cheaply(patched({{kChunkMesh, 0, 24, 0x7FFFFFFF, 4}, {kChunkMaterials, 0, 0, 0x7FFFFFFF, 4}}),
                         "2^31 materials in MESH and MATL");
  expect_refused_cheaply(patched({{kChunkMaterials, 0, 4, 0xFFFFFFF0u, 4}}), "a material name of 4 GB");
  expect_refused_cheaply(patched({{kChunkImage, 0, 0, 0xFFFFFFF0u, 4}}), "an image name of 4 GB");
  // IMAG: name "skin.png" (4 + 8 bytes), MIME "image/png" (4 + 9 bytes), then the u64 size.
  expect_refused_cheaply(patched({{kChunkImage, 0, 25, 1ull << 62, 8}}), "an image of 2^62 bytes");
}

TEST(HostileCounts, SegmentTablesAndStreamsClaimingHugeSizes) {
  // Property: a segment claiming the limit of frames or bases (CLIP), or a geometry or
  // connectivity stream whose header claims huge counts, is refused without allocating for it.
  auto clip = test::find_chunk(small_file(), kChunkClips);
  ASSERT_TRUE(clip.has_value());
  const size_t segment0 = clip->size - 32;  // two 16-byte segment records end the chunk
  expect_refused_cheaply(patched({{kChunkClips, 0, segment0 + 12, 1024, 4}}), "1024 bases in CLIP");
  expect_refused_cheaply(patched({{kChunkClips, 0, segment0 + 8, 1u << 16, 4}}), "2^16 frames in CLIP");
  expect_refused_cheaply(patched({{kChunkClips, 0, segment0 + 8, 0xFFFFFFFFu, 4}}), "4 billion frames in CLIP");
  expect_refused_cheaply(patched({{kChunkClips, 0, segment0 + 12, 1024, 4}, {kChunkGeometry, 0, 16, 1024, 4}}),
                         "1024 bases in CLIP and GEOM");
  expect_refused_cheaply(patched({{kChunkGeometry, 0, 12, 1u << 16, 4}}), "2^16 frames in GEOM");
  expect_refused_cheaply(patched({{kChunkGeometry, 0, 8, 1u << 24, 4}}), "2^24 vertices in GEOM");
  expect_refused_cheaply(patched({{kChunkTopology, 0, 8, 1u << 25, 4}}), "2^25 triangles in TOPO");
  expect_refused_cheaply(patched({{kChunkTopology, 0, 12, 0xFFFFFFFFu, 4}}), "4 billion degenerate triangles in TOPO");
}

TEST(HostileCounts, SourceMapCountCheckedBeforeAllocating) {
  // Property: MESH and SMAP agreeing on 2^24 source vertices (within AssetLimits) while the SMAP
  // stream holds a few bytes: refused before a map of 2^24 entries (64 MB) is allocated.
  // Regression for asset_tables.cpp decode_first_appearance_map, which allocated `count` entries
  // before decoding any of them.
  const uint64_t vertices = 1u << 24;
  expect_refused_cheaply(patched({{kChunkMesh, 0, 0, vertices, 4}, {kChunkSourceMap, 0, 0, vertices, 4}}),
                         "2^24 source vertices in MESH and SMAP");
}

TEST(HostileCounts, TopologyCountsComparedWithMeshBeforeDecoding) {
  // Property: a TOPO stream whose header claims 2^24 vertices where MESH says 16 is refused
  // without allocating for the claim. Regression: Asset::decode_topology (asset.cpp) compared the
  // counts only after decode_connectivity had allocated its per-vertex arrays (about 220 MB);
  // isolated vertices cost no payload bits, so the payload size cannot bound that count.
  expect_refused_cheaply(patched({{kChunkTopology, 0, 4, 1u << 24, 4}}), "2^24 vertices in TOPO");
}

std::vector<uint8_t> connectivity_header(uint32_t vertices, uint32_t triangles, uint32_t degenerate, size_t payload) {
  std::vector<uint8_t> bytes(16 + payload, 0x55);
  // The current version, so that the counts (not the version byte) are what gets refused.
  std::memcpy(bytes.data(), connectivity::kMagic, 3);
  bytes[3] = connectivity::kVersion;
  fuzz::store_u32(bytes.data() + 4, vertices);
  fuzz::store_u32(bytes.data() + 8, triangles);
  fuzz::store_u32(bytes.data() + 12, degenerate);
  return bytes;
}

TEST(HostileCounts, ConnectivityStreamClaimingHugeCounts) {
  // Property: decode_connectivity refuses a 48-byte stream claiming up to the limits of vertices
  // and triangles, and allocates next to nothing doing so.
  const ConnectivityLimits limits;
  for (auto [vertices, triangles, degenerate] :
       {std::tuple{limits.max_vertices, limits.max_triangles, 0u}, std::tuple{0xFFFFFFFFu, 0xFFFFFFFFu, 0xFFFFFFFFu},
        std::tuple{3u, 1u, limits.max_triangles}, std::tuple{limits.max_vertices, 1000000u, 0u}}) {
    const std::vector<uint8_t> bytes = connectivity_header(vertices, triangles, degenerate, 32);
    std::optional<Error> error;
    const test::AllocationStats stats = test::measure_allocations([&] {
      auto decoded = decode_connectivity(bytes, limits);
      if (!decoded) error = decoded.error();
    });
    ASSERT_TRUE(error.has_value()) << vertices << " " << triangles << " " << degenerate;
    EXPECT_NE(error->code, ErrorCode::unsupported) << error->describe();
    EXPECT_LT(stats.total_bytes, kSmallAllocation) << vertices << " vertices, " << triangles << " triangles, "
                                                   << degenerate << " degenerate: allocated " << stats.total_bytes;
  }
}

TEST(HostileCounts, IsolatedVerticesClaimedByAShortStream) {
  // Property: a stream of a few bytes cannot make the decoder allocate out of proportion to its
  // size (connectivity.h: counts are checked against the bytes present before allocating). The
  // encoder's own stream for 5 isolated vertices, its vertex count raised to 2^26 (the default
  // ConnectivityLimits::max_vertices): isolated vertices cost no payload bits, so nothing bounds
  // this count by the bytes, and decoding it allocates 2^26 x 4 bytes per per-vertex array.
  auto encoded = cooker::encode_connectivity({}, 5);
  ASSERT_TRUE(encoded.ok());
  std::vector<uint8_t> bytes = *encoded;
  fuzz::store_u32(bytes.data() + 4, ConnectivityLimits{}.max_vertices);
  bool ok = false;
  const test::AllocationStats stats = test::measure_allocations([&] { ok = decode_connectivity(bytes).ok(); });
  EXPECT_LT(stats.total_bytes, kSmallAllocation) << "a " << bytes.size() << "-byte stream " << (ok ? "decoded" : "refused")
                                                 << " after allocating " << stats.total_bytes << " bytes";
}

TEST(HostileCounts, GeometryStreamClaimingHugeCounts) {
  // Property: decode_geometry refuses a stream whose header claims the limits of frames and bases
  // over a small connectivity (with all the per-basis steps present but no payload behind them),
  // and allocates next to nothing doing so.
  const fuzz::FuzzMesh mesh = fuzz::geometry_fuzz_mesh();
  auto connectivity_bytes = cooker::encode_connectivity(mesh.triangles, mesh.vertex_count);
  ASSERT_TRUE(connectivity_bytes.ok());
  auto connectivity = decode_connectivity(*connectivity_bytes);
  ASSERT_TRUE(connectivity.ok());
  const GeometryLimits limits;
  for (auto [frames, bases] : {std::pair{limits.max_frames, 16u}, std::pair{limits.max_frames, limits.max_bases},
                               std::pair{0xFFFFFFFFu, 0xFFFFFFFFu}, std::pair{1u, 3u}}) {
    // A well-formed header of the current version with one stream (weights and shifts 0, fit
    // scales 1, steps 0.01), all of it present up to the largest K written here, and 16 payload
    // bytes: what refuses it is the counts against the bytes, not the version or a short header.
    const uint32_t written = std::min(bases, 1024u);
    std::vector<uint8_t> bytes(geometry::header_bytes(written, 1) + 16, 0);
    const uint8_t magic[8] = {'C', 'D', 'Y', 'G', geometry::kVersion, 1, 0, 0};
    std::memcpy(bytes.data(), magic, 8);
    fuzz::store_u32(bytes.data() + 8, mesh.vertex_count);
    fuzz::store_u32(bytes.data() + 12, frames);
    fuzz::store_u32(bytes.data() + 16, bases);
    const float step = 0.01f;
    for (size_t at = 20; at + 4 <= geometry::kFixedHeaderBytes + 4 * size_t(written); at += 4) std::memcpy(bytes.data() + at, &step, 4);
    for (uint32_t k = 0; k < written; ++k) geometry::write_u16(&bytes[geometry::fit_scales_offset(written) + 2 * size_t(k)], 16);
    bool ok = true;
    const test::AllocationStats stats =
        test::measure_allocations([&] { ok = decode_geometry(bytes, *connectivity, limits).ok(); });
    if (frames != 1) {
      EXPECT_FALSE(ok) << frames << " frames, " << bases << " bases";
    }
    EXPECT_LT(stats.total_bytes, kSmallAllocation) << frames << " frames, " << bases << " bases: allocated " << stats.total_bytes;
  }
}

}  // namespace
}  // namespace coddyac
