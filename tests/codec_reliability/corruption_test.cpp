// Damaged .cmp files: every single-byte change and every truncation of a small valid asset is
// reported as an error when it is opened (checksums cover every byte), and damage hidden behind
// recomputed checksums (what a hostile file can do) is decoded or refused without a crash.
#include "small_asset.h"

#include <gtest/gtest.h>

#include <cmath>

namespace coddyac {
namespace {

const test::SmallAsset& small_asset() {
  static const test::SmallAsset asset = [] {
    auto built = test::build_small_asset();
    if (!built) ADD_FAILURE() << built.error().describe();
    return built ? std::move(built.value()) : test::SmallAsset{};
  }();
  return asset;
}

// Checks what an Asset accepted has the shapes it announced; reconstructs every frame.
void expect_consistent(const std::vector<uint8_t>& file) {
  auto asset = Asset::open_memory(file);
  if (!asset) return;
  auto topology = asset->decode_topology();
  if (!topology) return;
  ASSERT_EQ(topology->vertex_count, asset->vertex_count());
  for (uint32_t index : topology->render_triangles) ASSERT_LT(index, topology->render_vertex_count());
  std::vector<float> positions(size_t(topology->source_vertex_count()) * 3);
  for (uint32_t s = 0; s < asset->segments().size(); ++s) {
    auto segment = asset->decode_segment(s, *topology);
    if (!segment) continue;
    ASSERT_EQ(segment->vertex_count, asset->vertex_count());
    ASSERT_EQ(segment->frame_count, asset->segments()[s].frame_count);
    for (uint32_t f = 0; f < segment->frame_count; ++f) {
      ASSERT_TRUE(reconstruct_source_positions(*topology, *segment, f, positions).ok());
    }
  }
}

TEST(CodecReliability, SmallAssetDecodesWithinTheEncoderError) {
  // Property: the asset every other test damages is valid: it opens, decodes, and each frame in
  // source order is within the error the geometry encoder measured (so refusals below are due to
  // the damage alone).
  const test::SmallAsset& small = small_asset();
  ASSERT_FALSE(small.file.empty());
  EXPECT_LT(small.file.size(), 4096u);
  auto asset = Asset::open_memory(small.file);
  ASSERT_TRUE(asset.ok()) << asset.error().describe();
  auto topology = asset->decode_topology();
  ASSERT_TRUE(topology.ok()) << topology.error().describe();
  ASSERT_EQ(topology->source_vertex_count(), small.animation.vertex_count);
  std::vector<float> positions(size_t(small.animation.vertex_count) * 3);
  double worst = 0;
  for (uint32_t s = 0; s < asset->segments().size(); ++s) {
    auto segment = asset->decode_segment(s, *topology);
    ASSERT_TRUE(segment.ok()) << segment.error().describe();
    for (uint32_t f = 0; f < segment->frame_count; ++f) {
      ASSERT_TRUE(reconstruct_source_positions(*topology, *segment, f, positions).ok());
      const float* original = small.animation.frame_positions(asset->segments()[s].first_frame + f);
      for (size_t i = 0; i < positions.size(); ++i) worst = std::max(worst, double(std::fabs(positions[i] - original[i])));
    }
  }
  EXPECT_LE(worst, small.max_error * 1.001 + 1e-6);
}

TEST(CodecReliability, EverySingleByteChangeIsRefusedWhenOpening) {
  // Property: changing any one byte of the file (three different changes per byte) makes
  // Asset::open_memory fail with a damage code, before anything is decoded.
  const std::vector<uint8_t>& file = small_asset().file;
  ASSERT_FALSE(file.empty());
  for (size_t i = 0; i < file.size(); ++i) {
    for (uint8_t flip : {uint8_t(0x01), uint8_t(0x80), uint8_t(0x5A)}) {
      std::vector<uint8_t> damaged = file;
      damaged[i] ^= flip;
      auto asset = Asset::open_memory(std::move(damaged));
      ASSERT_FALSE(asset.ok()) << "byte " << i << " xor " << int(flip) << " accepted";
      EXPECT_NE(asset.error().code, ErrorCode::internal) << asset.error().describe();
    }
  }
}

TEST(CodecReliability, EveryTruncationAndExtensionIsRefused) {
  // Property: every prefix of the file, and the file with bytes appended, is an error.
  const std::vector<uint8_t>& file = small_asset().file;
  ASSERT_FALSE(file.empty());
  for (size_t length = 0; length < file.size(); ++length) {
    auto asset = Asset::open_memory(std::vector<uint8_t>(file.begin(), file.begin() + std::ptrdiff_t(length)));
    ASSERT_FALSE(asset.ok()) << "prefix of " << length << " bytes accepted";
  }
  for (size_t extra : {size_t(1), size_t(64), size_t(4096)}) {
    std::vector<uint8_t> longer = file;
    longer.resize(file.size() + extra, 0);
    EXPECT_FALSE(Asset::open_memory(std::move(longer)).ok()) << extra << " bytes appended";
  }
}

TEST(CodecReliability, ByteChangesBehindRecomputedChecksumsNeverCrash) {
  // Property: a hostile file can carry valid checksums over damaged contents. Every single-byte
  // change of every chunk, with the checksums recomputed, is decoded or refused by open,
  // decode_topology and decode_segment without a crash or an out-of-bounds access (the
  // sanitizer build checks that), and whatever is accepted has the shapes it announces.
  const std::vector<uint8_t>& file = small_asset().file;
  ASSERT_FALSE(file.empty());
  auto view = format::parse_container(file);
  ASSERT_TRUE(view.ok());
  size_t tried = 0, refused = 0;
  for (const format::ChunkEntry& chunk : view->chunks) {
    for (size_t i = size_t(chunk.offset); i < size_t(chunk.offset + chunk.size); ++i) {
      for (uint8_t flip : {uint8_t(0x01), uint8_t(0x10), uint8_t(0xFF)}) {
        std::vector<uint8_t> damaged = file;
        damaged[i] ^= flip;
        fuzz::fix_container_checksums(damaged);
        ++tried;
        if (test::load_everything(damaged)) ++refused;
        expect_consistent(damaged);
        if (HasFatalFailure()) {
          ADD_FAILURE() << "byte " << i << " xor " << int(flip);
          return;
        }
      }
    }
  }
  std::printf("[ info ] %zu changes behind valid checksums, %zu refused\n", tried, refused);
  EXPECT_GT(refused, tried / 2);
}

TEST(CodecReliability, ChunksCutShortBehindRecomputedChecksumsNeverCrash) {
  // Property: each chunk declared shorter (every length from 0, checksums recomputed) is refused
  // or decoded without a crash; a chunk cut by 4 bytes or more is always refused.
  const std::vector<uint8_t>& file = small_asset().file;
  ASSERT_FALSE(file.empty());
  auto view = format::parse_container(file);
  ASSERT_TRUE(view.ok());
  for (size_t c = 0; c < view->chunks.size(); ++c) {
    const format::ChunkEntry& chunk = view->chunks[c];
    for (uint64_t size = 0; size < chunk.size; ++size) {
      std::vector<uint8_t> damaged = file;
      uint8_t* entry = damaged.data() + format::kHeaderSize + c * format::kTocEntrySize;
      fuzz::store_u64(entry + 16, size);
      std::fill(damaged.begin() + std::ptrdiff_t(chunk.offset + size), damaged.begin() + std::ptrdiff_t(chunk.offset + chunk.size), 0);
      fuzz::fix_container_checksums(damaged);
      const bool refused = test::load_everything(damaged).has_value();
      if (size + 4 <= chunk.size) {
        EXPECT_TRUE(refused) << format::chunk_type_name(chunk.type) << " " << chunk.index << " cut to " << size << " of "
                             << chunk.size << " bytes accepted";
      }
      expect_consistent(damaged);
      if (HasFatalFailure()) return;
    }
  }
}

}  // namespace
}  // namespace coddyac
