// The chunk container layer: what the writer lays out, the reader gets back exactly; every damaged
// byte and every truncation is reported as an error (never a crash, never accepted).
#include <coddyac/cooker/container_writer.h>

#include "asset/container.h"
#include "asset/crc32c.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

namespace coddyac {
namespace {

using format::ChunkType;

std::vector<uint8_t> text_bytes(const std::string& text) { return std::vector<uint8_t>(text.begin(), text.end()); }

std::vector<uint8_t> small_container() {
  cooker::ContainerWriter writer;
  writer.add_chunk(format::kChunkMesh, 0, text_bytes("mesh counts"), true);
  writer.add_chunk({'X', 'T', 'R', 'A'}, 7, text_bytes("an extension an old reader skips"));
  writer.add_chunk(format::kChunkGeometry, 0, {}, true);  // empty chunks are allowed
  writer.add_chunk(format::kChunkGeometry, 1, text_bytes("segment one"), true);
  return writer.finish();
}

// Property: CRC-32C matches the published check value, and continuing a CRC equals one pass.
TEST(Crc32c, KnownValueAndIncremental) {
  std::vector<uint8_t> digits = text_bytes("123456789");
  EXPECT_EQ(format::crc32c(digits), 0xE3069283u);
  std::vector<uint8_t> long_text = text_bytes("The quick brown fox jumps over the lazy dog, twice over the dog.");
  uint32_t whole = format::crc32c(long_text);
  for (size_t split = 0; split <= long_text.size(); ++split) {
    uint32_t first = format::crc32c(std::span(long_text).first(split));
    EXPECT_EQ(format::crc32c(std::span(long_text).subspan(split), first), whole) << split;
  }
}

// Property: exact round trip of every chunk (type, index, flags, bytes); chunks aligned.
TEST(Container, RoundTripWithUnknownChunks) {
  std::vector<uint8_t> file = small_container();
  auto view = format::parse_container(file);
  ASSERT_TRUE(view.ok()) << view.error().describe();
  ASSERT_EQ(view->chunks.size(), 4u);
  EXPECT_EQ(view->version, format::kVersion);
  const char* expected[] = {"mesh counts", "an extension an old reader skips", "", "segment one"};
  for (size_t i = 0; i < 4; ++i) {
    const format::ChunkEntry& chunk = view->chunks[i];
    EXPECT_EQ(chunk.offset % format::kChunkAlignment, 0u);
    std::span<const uint8_t> bytes = format::chunk_bytes(file, chunk);
    EXPECT_EQ(std::string(bytes.begin(), bytes.end()), expected[i]);
  }
  EXPECT_EQ(format::chunk_type_name(view->chunks[1].type), "XTRA");
  EXPECT_EQ(view->chunks[1].index, 7u);
  EXPECT_EQ(view->chunks[1].flags, 0u);
  EXPECT_EQ(view->chunks[3].flags, format::kChunkFlagCritical);
  EXPECT_EQ(view->chunks[3].index, 1u);
}

// Property: any change of any single byte is detected (checksums cover header, table of contents
// and chunks; padding must be zero).
TEST(Container, EverySingleByteChangeIsDetected) {
  const std::vector<uint8_t> file = small_container();
  for (size_t i = 0; i < file.size(); ++i) {
    for (uint8_t flip : {uint8_t(0x01), uint8_t(0x80), uint8_t(0xFF)}) {
      std::vector<uint8_t> damaged = file;
      damaged[i] ^= flip;
      EXPECT_FALSE(format::parse_container(damaged).ok()) << "byte " << i << " xor " << int(flip);
    }
  }
}

// Property: every truncation point, and trailing garbage, is an error.
TEST(Container, EveryTruncationIsAnError) {
  const std::vector<uint8_t> file = small_container();
  for (size_t length = 0; length < file.size(); ++length) {
    std::vector<uint8_t> truncated(file.begin(), file.begin() + std::ptrdiff_t(length));
    auto view = format::parse_container(truncated);
    EXPECT_FALSE(view.ok()) << length;
  }
  std::vector<uint8_t> longer = file;
  longer.push_back(0);
  EXPECT_FALSE(format::parse_container(longer).ok());
}

// Property: a table of contents claiming more chunks than the file can hold is refused as truncated
// (before the entries are allocated), even with valid checksums.
TEST(Container, HugeChunkCountRefused) {
  std::vector<uint8_t> file = small_container();
  uint32_t count = 0xFFFFFFF0u;
  std::memcpy(file.data() + 20, &count, 4);
  uint32_t header_crc = format::crc32c(std::span(file).first(60));
  std::memcpy(file.data() + 60, &header_crc, 4);
  auto view = format::parse_container(file);
  ASSERT_FALSE(view.ok());
  EXPECT_EQ(view.error().code, ErrorCode::truncated);
}

// Property: empty chunks are accepted wherever they sit in the table (the writer puts an empty
// chunk at the offset of the chunk after it; the reader's sort must not put that chunk first).
TEST(Container, ManyEmptyChunksBesideOthers) {
  for (int pairs : {1, 8, 16, 40}) {
    cooker::ContainerWriter writer;
    for (int i = 0; i < pairs; ++i) {
      writer.add_chunk({'X', 'T', 'R', 'A'}, uint32_t(i), {});
      writer.add_chunk(format::kChunkGeometry, uint32_t(i), text_bytes("ten bytes!"));
    }
    std::vector<uint8_t> file = writer.finish();
    auto view = format::parse_container(file);
    ASSERT_TRUE(view.ok()) << pairs << " pairs: " << view.error().describe();
    EXPECT_EQ(view->chunks.size(), size_t(2 * pairs));
  }
}

// Property: the header's flags and reserved bytes are zero in this version (refused otherwise,
// even under a valid checksum).
TEST(Container, NonZeroHeaderFlagsOrReservedBytesRefused) {
  for (size_t offset : {44u, 48u, 59u}) {
    std::vector<uint8_t> file = small_container();
    file[offset] = 1;
    uint32_t header_crc = format::crc32c(std::span(file).first(60));
    std::memcpy(file.data() + 60, &header_crc, 4);
    auto view = format::parse_container(file);
    ASSERT_FALSE(view.ok()) << offset;
    EXPECT_EQ(view.error().code, ErrorCode::corrupt);
  }
}

// Property: a future version is reported as unsupported, not as damage.
TEST(Container, FutureVersionUnsupported) {
  std::vector<uint8_t> file = small_container();
  uint32_t version = format::kVersion + 1;
  std::memcpy(file.data() + 8, &version, 4);
  uint32_t header_crc = format::crc32c(std::span(file).first(60));
  std::memcpy(file.data() + 60, &header_crc, 4);
  auto view = format::parse_container(file);
  ASSERT_FALSE(view.ok());
  EXPECT_EQ(view.error().code, ErrorCode::unsupported);
}

// Property: the versions this reader reads are exactly kOldestReadVersion .. kVersion (older
// files hold streams it no longer decodes and are refused as unsupported, not as damage).
TEST(Container, ReadsTheVersionsItSupportsAndRefusesOlderOnes) {
  for (uint32_t version = 1; version <= format::kVersion; ++version) {
    std::vector<uint8_t> file = small_container();
    std::memcpy(file.data() + 8, &version, 4);
    uint32_t header_crc = format::crc32c(std::span(file).first(60));
    std::memcpy(file.data() + 60, &header_crc, 4);
    auto view = format::parse_container(file);
    if (version >= format::kOldestReadVersion) {
      ASSERT_TRUE(view.ok()) << "version " << version << ": " << view.error().describe();
      EXPECT_EQ(view->version, version);
    } else {
      ASSERT_FALSE(view.ok()) << "version " << version;
      EXPECT_EQ(view.error().code, ErrorCode::unsupported);
    }
  }
}

}  // namespace
}  // namespace coddyac
