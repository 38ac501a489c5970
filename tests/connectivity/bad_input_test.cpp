// Hostile input to the connectivity decoder: every truncation, single bit flips, random bytes and
// forged headers (fixed seeds). Each must give an error or a well-formed mesh, never a crash,
// hang or out-of-bounds read (this test also runs under ASan+UBSan).
#include "connectivity/connectivity_test_support.h"

#include <coddyac/connectivity.h>
#include <coddyac/cooker/connectivity_encoder.h>

#include <gtest/gtest.h>

namespace coddyac::test {
namespace {

// A small mesh that exercises every part of the stream: holes, a handle, a cut vertex, a
// degenerate triangle, isolated vertices.
Mesh small_mesh() {
  Mesh m = make_torus(4, 3);
  std::mt19937 rng(1);
  punch_holes(m, 2, rng);
  Mesh tet = make_tetrahedron();
  append_mesh(m, tet);
  m.add(m.vertex_count - 1, 0, 1);  // joins the components at vertex 0 (non-manifold)
  m.add(2, 2, 5);
  m.vertex_count += 2;
  return m;
}

// An error, or a mesh whose indices are all in range.
void expect_error_or_valid(std::span<const uint8_t> bytes, const ConnectivityLimits& limits = {}) {
  auto decoded = decode_connectivity(bytes, limits);
  if (!decoded.ok()) {
    EXPECT_FALSE(decoded.error().message.empty());
    return;
  }
  const DecodedConnectivity& d = *decoded;
  ASSERT_EQ(d.triangles.size() % 3, 0u);
  for (uint32_t v : d.triangles) ASSERT_LT(v, d.decoded_vertex_count());
  for (uint32_t v : d.input_vertex) ASSERT_LT(v, d.input_vertex_count);
}

std::vector<uint8_t> encoded_small_mesh() {
  const Mesh m = small_mesh();
  auto encoded = cooker::encode_connectivity(m.triangles, m.vertex_count);
  EXPECT_TRUE(encoded.ok());
  auto decoded = decode_connectivity(*encoded);
  EXPECT_TRUE(decoded.ok());
  if (decoded.ok()) {
    EXPECT_TRUE(same_triangles_under_map(m.triangles, *decoded));
  }
  return encoded.ok() ? *encoded : std::vector<uint8_t>{};
}

TEST(ConnectivityBadInput, EveryTruncationFailsCleanly) {
  const std::vector<uint8_t> bytes = encoded_small_mesh();
  ASSERT_GT(bytes.size(), 16u);
  for (size_t length = 0; length < bytes.size(); ++length) {
    SCOPED_TRACE("length " + std::to_string(length));
    expect_error_or_valid(std::span(bytes.data(), length));
  }
  // The header alone, without payload, is rejected.
  EXPECT_FALSE(decode_connectivity(std::span(bytes.data(), 16)).ok());
}

// Property: the decoder reads exactly the encoder's bytes; a byte appended is refused (the .cmp
// checksums cover a chunk, not whether its stream ends where the chunk does).
TEST(ConnectivityBadInput, BytesAfterTheStreamAreRefused) {
  std::vector<uint8_t> bytes = encoded_small_mesh();
  ASSERT_TRUE(decode_connectivity(bytes).ok());
  for (uint8_t extra : {uint8_t(0), uint8_t(0xA5)}) {
    std::vector<uint8_t> longer = bytes;
    longer.push_back(extra);
    auto decoded = decode_connectivity(longer);
    ASSERT_FALSE(decoded.ok());
    EXPECT_NE(decoded.error().message.find("1 bytes after the stream"), std::string::npos) << decoded.error().message;
  }
}

TEST(ConnectivityBadInput, EverySingleBitFlip) {
  const std::vector<uint8_t> bytes = encoded_small_mesh();
  for (size_t bit = 0; bit < bytes.size() * 8; ++bit) {
    std::vector<uint8_t> flipped = bytes;
    flipped[bit / 8] ^= uint8_t(1u << (bit % 8));
    SCOPED_TRACE("bit " + std::to_string(bit));
    expect_error_or_valid(flipped);
  }
}

TEST(ConnectivityBadInput, RandomBytesAndForgedHeaders) {
  std::mt19937 rng(77);
  const std::vector<uint8_t> valid = encoded_small_mesh();
  ConnectivityLimits tight;
  tight.max_vertices = 1u << 16;
  tight.max_triangles = 1u << 16;
  for (int i = 0; i < 3000; ++i) {
    std::vector<uint8_t> bytes(rng() % 200);
    for (uint8_t& b : bytes) b = uint8_t(rng());
    if (i % 2 && bytes.size() >= 16) std::copy(valid.begin(), valid.begin() + 4, bytes.begin());  // magic
    if (i % 4 == 1 && bytes.size() >= 16) {
      // Plausible small counts so the decoder gets past the header checks.
      for (int k = 4; k < 16; ++k) bytes[k] = k % 4 == 0 ? uint8_t(rng() % 64) : 0;
    }
    SCOPED_TRACE("case " + std::to_string(i));
    expect_error_or_valid(bytes, tight);
    if (::testing::Test::HasFailure()) return;
  }
  // Huge declared counts with a few bytes are refused before allocating.
  std::vector<uint8_t> huge = valid;
  huge.resize(24);
  for (int k = 4; k < 12; ++k) huge[k] = 0xFF;
  auto decoded = decode_connectivity(huge);
  ASSERT_FALSE(decoded.ok());
  huge[4] = huge[5] = huge[6] = huge[7] = 0;
  huge[8] = huge[9] = huge[10] = 0xFF;
  huge[11] = 0x00;
  EXPECT_FALSE(decode_connectivity(huge).ok());
}

// Isolated vertices cost one bit each, so a short stream cannot claim many: the encoder's stream
// for 5 isolated vertices with its vertex count raised is refused from the header alone (before
// any per-vertex allocation), and decodes again once the count is back.
TEST(ConnectivityBadInput, IsolatedVertexCountIsBoundedByTheBytes) {
  auto encoded = cooker::encode_connectivity({}, 5);
  ASSERT_TRUE(encoded.ok());
  std::vector<uint8_t> bytes = *encoded;
  auto decoded = decode_connectivity(bytes);
  ASSERT_TRUE(decoded.ok()) << decoded.error().describe();
  EXPECT_EQ(decoded->decoded_vertex_count(), 5u);
  for (uint32_t claimed : {1000u, 1u << 20, ConnectivityLimits{}.max_vertices}) {
    std::vector<uint8_t> forged = bytes;
    for (int k = 0; k < 4; ++k) forged[4 + k] = uint8_t(claimed >> (8 * k));
    auto header = read_connectivity_header(forged);
    ASSERT_FALSE(header.ok()) << claimed << " vertices accepted from " << forged.size() << " bytes";
    EXPECT_EQ(header.error().code, ErrorCode::truncated);
    EXPECT_FALSE(decode_connectivity(forged).ok());
  }
  // One vertex more than coded: the header passes (a byte holds more than one bit), the missing
  // bit is found when the isolated vertices are read.
  std::vector<uint8_t> one_more = bytes;
  one_more[4] = 6;
  ASSERT_TRUE(read_connectivity_header(one_more).ok());
  auto more = decode_connectivity(one_more);
  ASSERT_FALSE(more.ok()) << "6 isolated vertices decoded from 5 bits";
  EXPECT_NE(more.error().message.find("isolated vertices"), std::string::npos) << more.error().message;
}

// read_connectivity_header gives the encoder's counts without decoding, and refuses what
// decode_connectivity refuses from the header: bad magic, other versions, counts beyond the limits.
TEST(ConnectivityBadInput, HeaderReadsTheDeclaredCounts) {
  const Mesh m = small_mesh();
  cooker::ConnectivityStats stats;
  auto encoded = cooker::encode_connectivity(m.triangles, m.vertex_count, &stats);
  ASSERT_TRUE(encoded.ok());
  auto header = read_connectivity_header(*encoded);
  ASSERT_TRUE(header.ok()) << header.error().describe();
  EXPECT_EQ(header->input_vertex_count, m.vertex_count);
  auto decoded = decode_connectivity(*encoded);
  ASSERT_TRUE(decoded.ok());
  EXPECT_GE(header->max_triangle_count(), decoded->triangle_count());
  EXPECT_EQ(decoded->triangle_count(), m.triangle_count());
  std::vector<uint8_t> bad = *encoded;
  bad[0] ^= 1;
  EXPECT_EQ(read_connectivity_header(bad).error().code, ErrorCode::corrupt);
  bad = *encoded;
  for (uint8_t version : {uint8_t(3), uint8_t(4), uint8_t(7)}) {  // 3, 4: earlier coder rates, vertex map coding; 7: none yet
    bad[3] = version;
    EXPECT_EQ(read_connectivity_header(bad).error().code, ErrorCode::unsupported);
    EXPECT_EQ(decode_connectivity(bad).error().code, ErrorCode::unsupported);
  }
  ConnectivityLimits tight;
  tight.max_vertices = m.vertex_count - 1;
  EXPECT_EQ(read_connectivity_header(*encoded, tight).error().code, ErrorCode::limit_exceeded);
  EXPECT_EQ(read_connectivity_header(std::span(encoded->data(), 15)).error().code, ErrorCode::truncated);
}

TEST(ConnectivityBadInput, EncoderRejectsIndicesOutOfRange) {
  const std::vector<uint32_t> triangles = {0, 1, 5};
  auto encoded = cooker::encode_connectivity(triangles, 5);
  ASSERT_FALSE(encoded.ok());
  EXPECT_EQ(encoded.error().code, ErrorCode::invalid_argument);
  const std::vector<uint32_t> partial = {0, 1};
  EXPECT_FALSE(cooker::encode_connectivity(partial, 5).ok());
}

}  // namespace
}  // namespace coddyac::test
