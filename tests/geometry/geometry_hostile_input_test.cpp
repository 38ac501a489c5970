// decode_geometry on damaged and hostile bytes: always an error or a well-formed segment, never a
// crash; and headers that claim more than the bytes can hold are refused before allocating.
#include <coddyac/cooker/geometry_encoder.h>

#include "geometry/geometry_decoder.h"
#include "geometry/geometry_format.h"
#include "geometry_test_meshes.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <cstdlib>
#include <cstring>
#include <new>
#include <random>

// Records the largest single allocation, so tests can check what a decode asked for. (GCC's
// mismatched-new-delete check does not see that operator new below is malloc.)
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
namespace {
std::atomic<size_t> g_largest_allocation{0};
}
void* operator new(size_t size) {
  size_t seen = g_largest_allocation.load();
  while (size > seen && !g_largest_allocation.compare_exchange_weak(seen, size)) {
  }
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t size) { return operator new(size); }
void* operator new(size_t size, const std::nothrow_t&) noexcept {
  try {
    return operator new(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](size_t size, const std::nothrow_t& tag) noexcept { return operator new(size, tag); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }

namespace coddyac {
namespace {

struct Encoded {
  DecodedConnectivity connectivity;
  std::vector<uint8_t> bytes;
};

Encoded encode_small() {
  test::GridMesh mesh = test::make_grid(8, 6, 2);
  Encoded e;
  e.connectivity = test::make_connectivity(mesh.triangles, mesh.vertex_count, {5});
  std::vector<float> p = test::animate_grid(mesh, 10);
  auto r = cooker::encode_geometry({mesh.vertex_count, 10, p}, e.connectivity, {6, 1.0 / 500, 1.0 / 1000});
  EXPECT_TRUE(r);
  e.bytes = r->bytes;
  return e;
}

void expect_well_formed(const DecodedSegment& s, uint32_t vertices) {
  EXPECT_EQ(s.vertex_count, vertices);
  EXPECT_EQ(s.mean.size(), size_t(s.frame_count) * 3);
  EXPECT_EQ(s.basis.size(), size_t(s.frame_count) * 3 * s.basis_count);
  EXPECT_EQ(s.coefficients.size(), size_t(s.vertex_count) * s.basis_count);
  for (float v : s.mean) EXPECT_TRUE(std::isfinite(v));
}

TEST(GeometryHostileInput, EveryTruncationIsAnError) {
  Encoded e = encode_small();
  ASSERT_TRUE(decode_geometry(e.bytes, e.connectivity));
  for (size_t size = 0; size < e.bytes.size(); ++size) {
    auto r = decode_geometry(std::span<const uint8_t>(e.bytes.data(), size), e.connectivity);
    ASSERT_FALSE(r) << "prefix of " << size << " bytes decoded";
  }
  std::vector<uint8_t> longer = e.bytes;
  longer.push_back(0);
  EXPECT_FALSE(decode_geometry(longer, e.connectivity));
}

TEST(GeometryHostileInput, BitFlipsNeverCrash) {
  Encoded e = encode_small();
  size_t failures = 0, flips = 0;
  for (size_t byte = 0; byte < e.bytes.size(); ++byte)
    for (int bit = 0; bit < 8; ++bit) {
      std::vector<uint8_t> damaged = e.bytes;
      damaged[byte] ^= uint8_t(1u << bit);
      auto r = decode_geometry(damaged, e.connectivity);
      ++flips;
      if (!r)
        ++failures;
      else
        expect_well_formed(*r, e.connectivity.input_vertex_count);
    }
  EXPECT_GT(failures, flips / 2);  // most damage is detected (length, range and symbol checks)
}

TEST(GeometryHostileInput, RandomBytesNeverCrash) {
  Encoded e = encode_small();
  std::mt19937 rng(7);
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<uint8_t> bytes(rng() % 400);
    for (uint8_t& b : bytes) b = uint8_t(rng());
    if (trial % 2 == 0 && bytes.size() >= 28)  // a plausible header over random payload
      std::copy(e.bytes.begin(), e.bytes.begin() + 28, bytes.begin());
    auto r = decode_geometry(bytes, e.connectivity);
    if (r) expect_well_formed(*r, e.connectivity.input_vertex_count);
  }
}

TEST(GeometryHostileInput, AnySmoothingStrengthsDecodeToFiniteValues) {
  // The strengths are not checked (every nibble is a valid strength, 0 to 15/16): whatever they
  // are, the decoded coefficients stay finite, and the header without them is truncated. The
  // segment is given the smoothing flag and strengths in front of its streams if it has none.
  Encoded e = encode_small();
  ASSERT_EQ(e.bytes[4], geometry::kVersion);
  const uint32_t K = geometry::read_u32(&e.bytes[16]);
  const size_t at = geometry::smoothing_offset(K, e.bytes[5]);
  if (!(e.bytes[7] & geometry::kSmoothedFlag)) {
    e.bytes[7] |= geometry::kSmoothedFlag;
    e.bytes.insert(e.bytes.begin() + at, geometry::smoothing_bytes(K), 0);
  }
  ASSERT_TRUE(decode_geometry(e.bytes, e.connectivity));
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<uint8_t> bytes = e.bytes;
    for (size_t i = 0; i < geometry::smoothing_bytes(K); ++i) bytes[at + i] = trial == 0 ? 0xFF : uint8_t(rng());
    auto r = decode_geometry(bytes, e.connectivity);
    ASSERT_TRUE(r) << r.error().describe();
    expect_well_formed(*r, e.connectivity.input_vertex_count);
    for (float c : r->coefficients) ASSERT_TRUE(std::isfinite(c));
  }
  auto cut = decode_geometry(std::span<const uint8_t>(e.bytes.data(), at + geometry::smoothing_bytes(K) - 1), e.connectivity);
  ASSERT_FALSE(cut);
  EXPECT_EQ(cut.error().code, ErrorCode::truncated);
  // The smoothing byte's other bits are reserved.
  std::vector<uint8_t> reserved = e.bytes;
  reserved[7] |= 2;
  auto refused = decode_geometry(reserved, e.connectivity);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::corrupt);
}

std::vector<uint8_t> header(uint32_t vertices, uint32_t frames, uint32_t bases, size_t payload) {
  std::vector<uint8_t> h(geometry::header_bytes(bases, 1) + payload, 0);  // weights 0: valid
  std::memcpy(h.data(), geometry::kMagic, 4);
  h[4] = geometry::kVersion;
  h[5] = 1;  // one stream
  geometry::write_u32(&h[8], vertices);
  geometry::write_u32(&h[12], frames);
  geometry::write_u32(&h[16], bases);
  const float one = 1.0f;
  uint32_t bits;
  std::memcpy(&bits, &one, 4);
  for (size_t at = 20; at + 4 <= geometry::kFixedHeaderBytes + 4 * size_t(bases); at += 4) geometry::write_u32(&h[at], bits);
  for (uint32_t k = 0; k < bases; ++k) geometry::write_u16(&h[geometry::fit_scales_offset(bases) + 2 * size_t(k)], 16);
  return h;
}

TEST(GeometryHostileInput, OversizedHeadersAreRefusedBeforeAllocating) {
  Encoded e = encode_small();
  const uint32_t V = e.connectivity.input_vertex_count;
  struct Case {
    uint32_t frames, bases;
    ErrorCode expected;
  };
  for (Case c : {Case{1000000000u, 4, ErrorCode::limit_exceeded}, Case{60000, 40, ErrorCode::truncated},
                 Case{60000, 2, ErrorCode::truncated}, Case{100, 5000, ErrorCode::limit_exceeded},
                 Case{20, 40, ErrorCode::truncated}, Case{10, 40, ErrorCode::corrupt}}) {
    std::vector<uint8_t> bytes = header(V, c.frames, c.bases, 16);
    if (bytes.size() > 1000) bytes.resize(1000);
    g_largest_allocation = 0;
    auto r = decode_geometry(bytes, e.connectivity);
    ASSERT_FALSE(r) << c.frames << " frames, " << c.bases << " bases";
    EXPECT_EQ(r.error().code, c.expected) << r.error().describe();
    EXPECT_LT(g_largest_allocation.load(), 64u * 1024) << r.error().describe();
  }
  // Vertex count that does not match the connectivity.
  auto r = decode_geometry(header(V + 1, 4, 1, 64), e.connectivity);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::corrupt);
}

TEST(GeometryHostileInput, LimitsAreHonoured) {
  Encoded e = encode_small();
  GeometryLimits tight;
  tight.max_frames = 9;
  EXPECT_EQ(decode_geometry(e.bytes, e.connectivity, tight).error().code, ErrorCode::limit_exceeded);
  tight = {};
  tight.max_bases = 5;
  EXPECT_EQ(decode_geometry(e.bytes, e.connectivity, tight).error().code, ErrorCode::limit_exceeded);
  tight = {};
  tight.max_decoded_bytes = 100;
  EXPECT_EQ(decode_geometry(e.bytes, e.connectivity, tight).error().code, ErrorCode::limit_exceeded);
}

TEST(GeometryHostileInput, PredictorWeightOutOfRangeIsCorrupt) {
  // The per-coefficient parallelogram weights are header bytes in [0, 4]; anything else is damage.
  Encoded e = encode_small();
  const uint32_t K = geometry::read_u32(&e.bytes[16]);
  ASSERT_GT(K, 0u);
  for (uint8_t bad : {uint8_t(5), uint8_t(255)}) {
    std::vector<uint8_t> bytes = e.bytes;
    bytes[geometry::kFixedHeaderBytes + 4 * size_t(K) + K - 1] = bad;
    auto r = decode_geometry(bytes, e.connectivity);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::corrupt) << r.error().describe();
  }
}

TEST(GeometryHostileInput, UnknownHeaderFlagsAreCorrupt) {
  Encoded e = encode_small();
  for (uint8_t flags : {uint8_t(2), uint8_t(0x81)}) {
    std::vector<uint8_t> bytes = e.bytes;
    bytes[6] = flags;
    auto r = decode_geometry(bytes, e.connectivity);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::corrupt) << r.error().describe();
  }
}

// Property: steps outside [FLT_MIN, 2^30] (denormal, huge, infinite, NaN) are refused: within it
// every decoded value and position is finite, also through the smoothing (a denormal step had
// made its weights infinite and the coefficients NaN; a 1e38 mean step, the mean infinite).
TEST(GeometryHostileInput, StepsOutsideTheirRangeAreCorrupt) {
  Encoded e = encode_small();
  const uint32_t K = geometry::read_u32(&e.bytes[16]);
  ASSERT_GT(K, 0u);
  auto with_step = [&](size_t offset, float step) {
    std::vector<uint8_t> bytes = e.bytes;
    uint32_t bits;
    std::memcpy(&bits, &step, 4);
    geometry::write_u32(&bytes[offset], bits);
    return bytes;
  };
  const size_t basis_step_0 = geometry::kFixedHeaderBytes;
  for (size_t offset : {size_t(20), size_t(24), basis_step_0}) {
    for (float bad : {1e-40f, 1e38f, 0x1p31f, std::numeric_limits<float>::infinity(), std::nanf(""), -1.0f, 0.0f}) {
      auto r = decode_geometry(with_step(offset, bad), e.connectivity);
      ASSERT_FALSE(r) << "step " << bad << " at " << offset;
      EXPECT_EQ(r.error().code, ErrorCode::corrupt) << r.error().describe();
    }
    // The ends of the range decode, to finite values and positions.
    for (float edge : {0x1p-126f, 0x1p30f}) {
      auto r = decode_geometry(with_step(offset, edge), e.connectivity);
      ASSERT_TRUE(r) << "step " << edge << " at " << offset << ": " << r.error().describe();
      for (float c : r->coefficients) ASSERT_TRUE(std::isfinite(c));
      std::vector<float> frame(size_t(r->vertex_count) * 3);
      r->reconstruct_frame(0, frame);
      for (float x : frame) ASSERT_TRUE(std::isfinite(x)) << "step " << edge << " at " << offset;
    }
  }
}

TEST(GeometryHostileInput, FitScaleZeroIsCorrupt) {
  // The row fit's scales are at least 1 (a zero would weigh a coefficient infinitely).
  Encoded e = encode_small();
  const uint32_t K = geometry::read_u32(&e.bytes[16]);
  ASSERT_GT(K, 0u);
  std::vector<uint8_t> bytes = e.bytes;
  geometry::write_u16(&bytes[geometry::fit_scales_offset(K) + 2 * size_t(K - 1)], 0);
  auto r = decode_geometry(bytes, e.connectivity);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::corrupt) << r.error().describe();
}

TEST(GeometryHostileInput, StreamBlocksOutOfOrderAreCorrupt) {
  // A two-stream segment's block boundary must lie strictly inside (0, K).
  Encoded e = encode_small();
  const uint32_t K = geometry::read_u32(&e.bytes[16]);
  ASSERT_GT(K, 2u);
  std::vector<uint8_t> two = e.bytes;
  // Rewrite the header for two streams: boundary, then the first stream's size (any).
  const size_t blocks_at = geometry::stream_blocks_offset(K);
  two.insert(two.begin() + std::ptrdiff_t(blocks_at), 8, 0);
  two[5] = 2;
  for (uint32_t boundary : {0u, K, K + 7}) {
    std::vector<uint8_t> bytes = two;
    geometry::write_u32(&bytes[blocks_at], boundary);
    auto r = decode_geometry(bytes, e.connectivity);
    ASSERT_FALSE(r) << boundary;
    EXPECT_EQ(r.error().code, ErrorCode::corrupt) << r.error().describe();
  }
}

TEST(GeometryHostileInput, BadConnectivityIsAnErrorNotACrash) {
  Encoded e = encode_small();
  DecodedConnectivity bad = e.connectivity;
  bad.triangles[4] = 100000;
  EXPECT_FALSE(decode_geometry(e.bytes, bad));
  bad = e.connectivity;
  bad.input_vertex[3] = bad.input_vertex_count;
  EXPECT_FALSE(decode_geometry(e.bytes, bad));
}

}  // namespace
}  // namespace coddyac
