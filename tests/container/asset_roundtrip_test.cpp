// A whole asset through the real codecs: built with build_asset, opened (memory and mmap), its
// topology, render attributes, materials and segments decoded back as the cooker meant them.
#include <coddyac/asset.h>
#include <coddyac/cooker/connectivity_encoder.h>
#include <coddyac/cooker/container_writer.h>
#include <coddyac/cooker/geometry_encoder.h>

#include "asset/container.h"
#include "asset/crc32c.h"
#include "geometry/vertex_prediction.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <sys/stat.h>

namespace coddyac {
namespace {

constexpr uint32_t kColumns = 7, kRows = 5, kSeamColumn = 3;

struct Fixture {
  std::vector<uint32_t> triangles;  // over welded vertices, source order
  cooker::AssetContents contents;
  std::vector<float> frames;        // all frames, welded vertices
  uint32_t frame_count = 20;
  std::vector<double> max_error;    // per segment, as the geometry encoder measured it
};

// A grid whose column kSeamColumn is a UV seam (two render vertices per welded vertex there),
// rows < 2 in material 0 and the rest in material 1.
uint32_t material_of(const uint32_t* t) { return std::min({t[0], t[1], t[2]}) / kColumns < 2 ? 0u : 1u; }
bool right_of_seam(const uint32_t* t) {
  return std::max({t[0] % kColumns, t[1] % kColumns, t[2] % kColumns}) > kSeamColumn;
}

Fixture make_fixture() {
  Fixture fx;
  const uint32_t V = kColumns * kRows;
  for (uint32_t y = 0; y + 1 < kRows; ++y) {
    for (uint32_t x = 0; x + 1 < kColumns; ++x) {
      uint32_t a = y * kColumns + x, b = a + 1, c = a + kColumns + 1, d = a + kColumns;
      fx.triangles.insert(fx.triangles.end(), {a, b, c, a, c, d});
    }
  }
  cooker::AssetContents& c = fx.contents;
  // Render vertices: each welded vertex once, then the seam copies (first-appearance numbering).
  std::vector<uint32_t> seam_copy(V, ~0u);
  for (uint32_t v = 0; v < V; ++v) {
    c.render_to_vertex.push_back(v);
    c.texcoords.insert(c.texcoords.end(), {float(v % kColumns) / kColumns, float(v / kColumns) / kRows});
  }
  for (uint32_t v = kSeamColumn; v < V; v += kColumns) {
    seam_copy[v] = uint32_t(c.render_to_vertex.size());
    c.render_to_vertex.push_back(v);
    c.texcoords.insert(c.texcoords.end(), {1.0f, float(v / kColumns) / kRows});
  }
  // Source vertices: every render vertex, and vertex 0 twice (a duplicate in the source).
  for (uint32_t r = 0; r < c.render_to_vertex.size(); ++r) c.source_to_render.push_back(r);
  c.source_to_render.push_back(0);

  auto connectivity = cooker::encode_connectivity(fx.triangles, V);
  EXPECT_TRUE(connectivity.ok());
  c.connectivity_bytes = *connectivity;
  auto decoded = decode_connectivity(c.connectivity_bytes);
  EXPECT_TRUE(decoded.ok());
  c.connectivity = *decoded;
  for (uint32_t t = 0; t < c.connectivity.triangle_count(); ++t) {
    uint32_t welded[3];
    for (int k = 0; k < 3; ++k) welded[k] = c.connectivity.input_vertex[c.connectivity.triangles[t * 3 + k]];
    for (int k = 0; k < 3; ++k) {
      bool copy = right_of_seam(welded) && seam_copy[welded[k]] != ~0u;
      c.corner_render.push_back(copy ? seam_copy[welded[k]] : welded[k]);
    }
    c.triangle_material.push_back(material_of(welded));
  }
  c.materials = {Material{"top", {1, 0, 0, 1}, 0}, Material{"bottom", {0, 0, 1, 1}, -1}};
  c.images = {Image{"checker.png", "image/png", {0x89, 'P', 'N', 'G', 1, 2, 3}}};

  // Two segments of a rippling grid.
  for (uint32_t f = 0; f < fx.frame_count; ++f) {
    for (uint32_t v = 0; v < V; ++v) {
      float x = float(v % kColumns), y = float(v / kColumns);
      fx.frames.insert(fx.frames.end(), {x, y, 0.5f * std::sin(0.7f * x + 0.3f * f) * std::cos(0.5f * y - 0.2f * f)});
    }
  }
  c.clips = {ClipInfo{"ripple", 25.0f, fx.frame_count, 0, 2, {0, 0, -0.5f}, {6, 4, 0.5f}}};
  uint32_t split = 12;
  for (uint32_t s = 0; s < 2; ++s) {
    uint32_t first = s == 0 ? 0 : split, count = s == 0 ? split : fx.frame_count - split;
    cooker::SegmentFrames frames{V, count, std::span<const float>(fx.frames).subspan(size_t(first) * V * 3, size_t(count) * V * 3)};
    cooker::GeometryParams params;
    params.basis_count = 8;
    auto geometry = cooker::encode_geometry(frames, c.connectivity, params);
    EXPECT_TRUE(geometry.ok()) << geometry.error().describe();
    c.segments.push_back(SegmentInfo{0, first, count, geometry->params.basis_count, 0});
    c.segment_bytes.push_back(geometry->bytes);
    fx.max_error.push_back(geometry->max_error);
  }
  return fx;
}

std::vector<std::array<uint32_t, 3>> canonical_sorted(std::span<const uint32_t> triangles) {
  std::vector<std::array<uint32_t, 3>> out;
  for (size_t t = 0; t < triangles.size(); t += 3) {
    std::array<uint32_t, 3> best{triangles[t], triangles[t + 1], triangles[t + 2]};
    for (int r = 1; r < 3; ++r) best = std::min(best, {triangles[t + r], triangles[t + (r + 1) % 3], triangles[t + (r + 2) % 3]});
    out.push_back(best);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Property: everything the cooker put in comes back: counts, clips, segments, render triangles
// (same oriented triangles over the same render vertices), contiguous material ranges, texcoords,
// maps, images; segments decode to frames close to the input.
TEST(AssetRoundTrip, EverythingComesBack) {
  Fixture fx = make_fixture();
  auto bytes = cooker::build_asset(fx.contents);
  ASSERT_TRUE(bytes.ok()) << bytes.error().describe();
  auto asset = Asset::open_memory(*bytes);
  ASSERT_TRUE(asset.ok()) << asset.error().describe();
  const cooker::AssetContents& c = fx.contents;
  EXPECT_EQ(asset->vertex_count(), kColumns * kRows);
  EXPECT_EQ(asset->render_vertex_count(), c.render_to_vertex.size());
  EXPECT_EQ(asset->source_vertex_count(), c.source_to_render.size());
  EXPECT_EQ(asset->triangle_count(), fx.triangles.size() / 3);
  ASSERT_EQ(asset->clips().size(), 1u);
  EXPECT_EQ(asset->clips()[0].name, "ripple");
  ASSERT_EQ(asset->segments().size(), 2u);
  EXPECT_EQ(asset->segments()[1].compressed_bytes, c.segment_bytes[1].size());
  auto where = asset->locate_frame(0, 15);
  ASSERT_TRUE(where.ok());
  EXPECT_EQ(where->segment, 1u);
  EXPECT_EQ(where->frame_in_segment, 3u);
  EXPECT_FALSE(asset->locate_frame(0, fx.frame_count).ok());
  EXPECT_EQ(asset->find_clip("ripple"), 0);
  EXPECT_EQ(asset->find_clip("walk"), -1);

  auto topology = asset->decode_topology();
  ASSERT_TRUE(topology.ok()) << topology.error().describe();
  EXPECT_EQ(topology->render_to_vertex, c.render_to_vertex);
  EXPECT_EQ(topology->source_to_render, c.source_to_render);
  EXPECT_EQ(topology->texcoords, c.texcoords);
  EXPECT_EQ(canonical_sorted(topology->triangles), canonical_sorted(fx.triangles));
  // Expected render triangles, from the source triangles with the seam rule.
  std::vector<uint32_t> expected_render;
  for (size_t t = 0; t < fx.triangles.size(); t += 3) {
    for (int k = 0; k < 3; ++k) {
      uint32_t v = fx.triangles[t + k];
      bool copy = right_of_seam(&fx.triangles[t]) && v % kColumns == kSeamColumn;
      expected_render.push_back(copy ? kColumns * kRows + v / kColumns : v);
    }
  }
  EXPECT_EQ(canonical_sorted(topology->render_triangles), canonical_sorted(expected_render));
  // Material ranges are contiguous, cover every triangle, and hold that material's triangles.
  ASSERT_EQ(topology->material_ranges.size(), 2u);
  uint32_t next = 0;
  for (const MaterialRange& range : topology->material_ranges) {
    EXPECT_EQ(range.first_triangle, next);
    next += range.triangle_count;
    for (uint32_t t = range.first_triangle; t < range.first_triangle + range.triangle_count; ++t) {
      uint32_t welded[3];
      for (int k = 0; k < 3; ++k) welded[k] = topology->render_to_vertex[topology->render_triangles[t * 3 + k]];
      EXPECT_EQ(material_of(welded), range.material);
    }
  }
  EXPECT_EQ(next, asset->triangle_count());
  ASSERT_EQ(topology->materials.size(), 2u);
  EXPECT_EQ(topology->materials[0].base_color_image, 0);
  ASSERT_EQ(topology->images.size(), 1u);
  EXPECT_EQ(topology->images[0].encoded, c.images[0].encoded);
  EXPECT_EQ(topology->images[0].mime_type, "image/png");

  const uint32_t V = kColumns * kRows;
  std::vector<float> positions(size_t(V) * 3), source_positions(size_t(asset->source_vertex_count()) * 3);
  for (uint32_t s = 0; s < 2; ++s) {
    auto segment = asset->decode_segment(s, *topology);
    ASSERT_TRUE(segment.ok()) << segment.error().describe();
    const SegmentInfo& info = asset->segments()[s];
    for (uint32_t f = 0; f < info.frame_count; ++f) {
      ASSERT_TRUE(reconstruct_vertex_positions(*segment, f, positions).ok());
      ASSERT_TRUE(reconstruct_source_positions(*topology, *segment, f, source_positions).ok());
      const float* original = fx.frames.data() + size_t(info.first_frame + f) * V * 3;
      // What the asset decodes is what the encoder measured: no vertex further than its max error.
      for (uint32_t v = 0; v < V; ++v) {
        double e = 0;
        for (int k = 0; k < 3; ++k) e += std::pow(double(positions[v * 3 + k]) - original[v * 3 + k], 2);
        EXPECT_LE(std::sqrt(e), fx.max_error[s] * (1 + 1e-6) + 1e-6) << s << " " << f << " " << v;
      }
      // Source vertex order: the last source vertex duplicates vertex 0.
      for (int k = 0; k < 3; ++k) EXPECT_EQ(source_positions[source_positions.size() - 3 + size_t(k)], positions[size_t(k)]);
    }
  }
  EXPECT_FALSE(asset->decode_segment(2, *topology).ok());
  Topology other = *topology;
  other.vertex_count += 1;
  EXPECT_FALSE(asset->decode_segment(0, other).ok());
}

// Property: open_file (memory-mapped) sees the same asset as open_memory, and the file written
// atomically leaves no temporary behind.
TEST(AssetRoundTrip, MappedFileMatchesMemory) {
  Fixture fx = make_fixture();
  auto bytes = cooker::build_asset(fx.contents);
  ASSERT_TRUE(bytes.ok());
  std::filesystem::path dir = std::filesystem::temp_directory_path() / ("coddyac_asset_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  std::filesystem::path path = dir / "grid.cmp";
  ASSERT_TRUE(cooker::write_file_atomically(path.string(), *bytes).ok());
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()), 1);
  auto mapped = Asset::open_file(path.string());
  ASSERT_TRUE(mapped.ok()) << mapped.error().describe();
  EXPECT_EQ(mapped->file_size(), bytes->size());
  auto topology = mapped->decode_topology();
  ASSERT_TRUE(topology.ok());
  auto segment = mapped->decode_segment(1, *topology);
  ASSERT_TRUE(segment.ok());
  auto from_memory = Asset::open_memory(*bytes);
  ASSERT_TRUE(from_memory.ok());
  auto memory_segment = from_memory->decode_segment(1, *topology);
  ASSERT_TRUE(memory_segment.ok());
  EXPECT_EQ(segment->coefficients, memory_segment->coefficients);
  EXPECT_EQ(segment->basis, memory_segment->basis);
  EXPECT_FALSE(Asset::open_file((dir / "missing.cmp").string()).ok());
  // A FIFO is refused at once (opening it for reading must not wait for a writer).
  const std::filesystem::path fifo = dir / "fifo.cmp";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  auto from_fifo = Asset::open_file(fifo.string());
  ASSERT_FALSE(from_fifo.ok());
  EXPECT_NE(from_fifo.error().message.find("not a regular file"), std::string::npos) << from_fifo.error().message;
  std::filesystem::remove_all(dir);
}

// Property: the prediction plan decode_topology builds once gives the same segments as one built
// per call (a topology without it); a plan that does not follow the connectivity is refused.
// Property: the accessors describe the file (its version, every chunk with its checksum, the
// limits it was opened with), and each limit is enforced: a segment over max_frames_per_segment,
// max_bases or max_decoded_segment_bytes is refused when decoded, and a mesh over max_vertices or
// max_triangles when opened; at the fixture's own sizes everything decodes.
TEST(AssetRoundTrip, AccessorsAndEveryLimit) {
  Fixture fx = make_fixture();
  auto bytes = cooker::build_asset(fx.contents);
  ASSERT_TRUE(bytes.ok()) << bytes.error().describe();
  auto asset = Asset::open_memory(*bytes);
  ASSERT_TRUE(asset.ok());
  EXPECT_EQ(asset->format_version(), format::kVersion);
  ASSERT_FALSE(asset->chunks().empty());
  for (const ChunkInfo& chunk : asset->chunks()) {
    ASSERT_LE(chunk.offset + chunk.size, bytes->size()) << chunk.type;
    EXPECT_EQ(chunk.offset % format::kChunkAlignment, 0u) << chunk.type;
    EXPECT_EQ(format::crc32c(std::span(*bytes).subspan(chunk.offset, chunk.size)), chunk.checksum) << chunk.type;
  }
  uint32_t largest_frames = 0, largest_bases = 0;
  for (const SegmentInfo& s : asset->segments()) {
    largest_frames = std::max(largest_frames, s.frame_count);
    largest_bases = std::max(largest_bases, s.basis_count);
  }
  auto decode_all = [&](const AssetLimits& limits) -> Result<void> {
    auto opened = Asset::open_memory(*bytes, limits);
    if (!opened) return opened.error();
    EXPECT_EQ(opened->limits().max_frames_per_segment, limits.max_frames_per_segment);
    auto topology = opened->decode_topology();
    if (!topology) return topology.error();
    for (uint32_t s = 0; s < opened->segments().size(); ++s) {
      auto segment = opened->decode_segment(s, *topology);
      if (!segment) return segment.error();
    }
    return {};
  };
  AssetLimits exact;  // max_triangles left alone: the connectivity's count includes its hole fans
  exact.max_vertices = asset->source_vertex_count();
  exact.max_frames_per_segment = largest_frames;
  exact.max_bases = largest_bases;
  ASSERT_TRUE(decode_all(exact).ok()) << decode_all(exact).error().describe();
  AssetLimits limits = exact;
  limits.max_frames_per_segment = largest_frames - 1;
  EXPECT_EQ(decode_all(limits).error().code, ErrorCode::limit_exceeded);
  limits = exact;
  limits.max_bases = largest_bases - 1;
  EXPECT_EQ(decode_all(limits).error().code, ErrorCode::limit_exceeded);
  limits = exact;
  limits.max_decoded_segment_bytes = 1000;
  EXPECT_EQ(decode_all(limits).error().code, ErrorCode::limit_exceeded);
  limits = exact;
  limits.max_vertices = asset->source_vertex_count() - 1;
  EXPECT_EQ(decode_all(limits).error().code, ErrorCode::limit_exceeded);
  limits = exact;
  limits.max_triangles = asset->triangle_count() - 1;
  EXPECT_EQ(decode_all(limits).error().code, ErrorCode::limit_exceeded);
}

TEST(AssetRoundTrip, SharedPredictionPlanDecodesTheSameSegments) {
  Fixture fx = make_fixture();
  auto bytes = cooker::build_asset(fx.contents);
  ASSERT_TRUE(bytes.ok());
  auto asset = Asset::open_memory(*bytes);
  ASSERT_TRUE(asset.ok());
  auto topology = asset->decode_topology();
  ASSERT_TRUE(topology.ok());
  ASSERT_NE(topology->prediction_plan, nullptr);
  Topology without_plan = *topology;
  without_plan.prediction_plan.reset();
  for (uint32_t s = 0; s < asset->segments().size(); ++s) {
    auto shared = asset->decode_segment(s, *topology);
    auto rebuilt = asset->decode_segment(s, without_plan);
    ASSERT_TRUE(shared.ok() && rebuilt.ok());
    EXPECT_EQ(shared->coefficients, rebuilt->coefficients);
    EXPECT_EQ(shared->basis, rebuilt->basis);
    EXPECT_EQ(shared->mean, rebuilt->mean);
  }
  // A plan from another mesh (here: of no rows) is caught before decoding.
  Topology stale = *topology;
  stale.prediction_plan = std::make_shared<const geometry::VertexPredictionPlan>();
  auto refused = asset->decode_segment(0, stale);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, ErrorCode::invalid_argument);
}

// Property: every single-byte change and every truncation of a real asset is refused at open.
TEST(AssetRoundTrip, EveryByteChangeAndTruncationRefused) {
  Fixture fx = make_fixture();
  auto bytes = cooker::build_asset(fx.contents);
  ASSERT_TRUE(bytes.ok());
  const std::vector<uint8_t>& good = *bytes;
  for (size_t i = 0; i < good.size(); ++i) {
    std::vector<uint8_t> bad = good;
    bad[i] ^= uint8_t(1u << (i % 8));
    EXPECT_FALSE(Asset::open_memory(std::move(bad)).ok()) << "byte " << i;
  }
  for (size_t length = 0; length < good.size(); ++length) {
    EXPECT_FALSE(Asset::open_memory(std::vector<uint8_t>(good.begin(), good.begin() + std::ptrdiff_t(length))).ok()) << length;
  }
}

// Rewrites every checksum of a container so that damage inside a chunk gets past the checksums
// and reaches the chunk decoders.
void reseal(std::vector<uint8_t>& file) {
  uint32_t chunk_count = 0;
  std::memcpy(&chunk_count, file.data() + 20, 4);
  for (uint32_t i = 0; i < chunk_count; ++i) {
    uint8_t* entry = file.data() + format::kHeaderSize + i * format::kTocEntrySize;
    uint64_t offset = 0, size = 0;
    std::memcpy(&offset, entry + 8, 8);
    std::memcpy(&size, entry + 16, 8);
    uint32_t crc = format::crc32c(std::span(file).subspan(size_t(offset), size_t(size)));
    std::memcpy(entry + 24, &crc, 4);
  }
  uint32_t toc_crc = format::crc32c(std::span(file).subspan(format::kHeaderSize, size_t(chunk_count) * format::kTocEntrySize));
  std::memcpy(file.data() + 40, &toc_crc, 4);
  uint32_t header_crc = format::crc32c(std::span(file).first(60));
  std::memcpy(file.data() + 60, &header_crc, 4);
}

// Property: damage inside any chunk that passes the checksums (resealed) is either decoded into
// a consistent asset or reported as an error; never a crash or an out-of-bounds read (this test
// runs under AddressSanitizer in the sanitizer build).
TEST(AssetRoundTrip, DamageBehindValidChecksumsIsSafe) {
  Fixture fx = make_fixture();
  auto bytes = cooker::build_asset(fx.contents);
  ASSERT_TRUE(bytes.ok());
  ASSERT_TRUE(Asset::open_memory(*bytes).ok());
  std::vector<uint8_t> resealed = *bytes;
  reseal(resealed);
  ASSERT_EQ(resealed, *bytes);  // resealing a good file changes nothing
  auto view = format::parse_container(*bytes);
  ASSERT_TRUE(view.ok());
  size_t refused = 0, accepted = 0;
  for (const format::ChunkEntry& chunk : view->chunks) {
    for (uint64_t i = 0; i < chunk.size; ++i) {
      for (uint8_t flip : {uint8_t(0x01), uint8_t(0x40)}) {
        std::vector<uint8_t> bad = *bytes;
        bad[size_t(chunk.offset + i)] ^= flip;
        reseal(bad);
        auto asset = Asset::open_memory(std::move(bad));
        if (!asset.ok()) {
          ++refused;
          continue;
        }
        auto topology = asset->decode_topology();
        if (!topology.ok()) {
          ++refused;
          continue;
        }
        // A topology that decodes is consistent with the counts.
        EXPECT_EQ(topology->render_triangles.size(), size_t(asset->triangle_count()) * 3);
        for (uint32_t r : topology->render_triangles) EXPECT_LT(r, asset->render_vertex_count());
        for (uint32_t v : topology->render_to_vertex) EXPECT_LT(v, asset->vertex_count());
        for (uint32_t s = 0; s < asset->segments().size(); ++s) {
          auto segment = asset->decode_segment(s, *topology);
          if (segment.ok()) {
            EXPECT_EQ(segment->vertex_count, asset->vertex_count());
          }
        }
        ++accepted;
      }
    }
  }
  EXPECT_GT(refused, 0u);
  std::printf("damaged chunks: %zu refused, %zu decoded (e.g. changed floats)\n", refused, accepted);
}

// Property: build_asset refuses parts that do not fit together instead of writing a bad file.
TEST(AssetRoundTrip, InconsistentPartsRefused) {
  Fixture fx = make_fixture();
  cooker::AssetContents bad = fx.contents;
  bad.corner_render[4] = uint32_t(bad.render_to_vertex.size());  // not a render vertex
  EXPECT_FALSE(cooker::build_asset(bad).ok());
  bad = fx.contents;
  bad.triangle_material[0] = 7;
  EXPECT_FALSE(cooker::build_asset(bad).ok());
  bad = fx.contents;
  bad.segments[1].first_frame = 11;  // segments overlap
  EXPECT_FALSE(cooker::build_asset(bad).ok());
  bad = fx.contents;
  std::swap(bad.render_to_vertex[0], bad.render_to_vertex[1]);  // not first-appearance order
  EXPECT_FALSE(cooker::build_asset(bad).ok());
}

}  // namespace
}  // namespace coddyac
