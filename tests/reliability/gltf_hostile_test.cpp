// Hostile glTF files (from a mod, a download or a broken exporter): malformed and deeply nested
// JSON, huge counts, deep and cyclic node graphs, offsets whose arithmetic overflows 64 bits,
// absurd animation times. Each is refused with an error or imported within the limits: never a
// crash, a hang or an allocation of what the file claims.
#include "gltf/gltf_writer.h"

#include <coddyac/cooker/gltf_import.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace coddyac::cooker {
namespace {

using test::GltfWriter;
using test::TempDir;

std::string n(uint64_t value) { return std::to_string(value); }

// A triangle on node 0, translated over one second: `rest` after the accessors.
struct Triangle {
  GltfWriter writer;
  std::string rest;
  Triangle() {
    const int positions = writer.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3");
    const int indices = writer.u16({0, 1, 2}, "SCALAR");
    const int input = writer.floats({0, 1}, "SCALAR");
    const int output = writer.floats({0, 0, 0, 1, 0, 0}, "VEC3");
    rest = "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + n(positions) + "},\"indices\":" + n(indices) +
           "}]}],\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}],\"scene\":0,\"animations\":[{\"samplers\":"
           "[{\"input\":" + n(input) + ",\"output\":" + n(output) + "}],\"channels\":[{\"sampler\":0,\"target\":"
           "{\"node\":0,\"path\":\"translation\"}}]}]";
  }
};

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "edit did not apply: " << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// Imports `json` (with the triangle's data.bin beside it) and expects an error.
void expect_refused(const TempDir& dir, const Triangle& file, const std::string& json, const std::string& what,
                    const GltfImportOptions& options = {}) {
  test::write_bytes(dir.file("data.bin"), file.writer.bin());
  test::write_text(dir.file("test.gltf"), json);
  auto result = import_gltf(dir.file("test.gltf"), options);
  EXPECT_FALSE(result.ok()) << what << ": imported";
  if (!result.ok()) {
    EXPECT_FALSE(result.error().message.empty()) << what;
  }
}

TEST(GltfHostile, TheBaseFileImports) {
  // Property: the file every case edits is valid (so each refusal is the edit's doing).
  TempDir dir;
  Triangle file;
  auto result = import_gltf(file.writer.write(dir, file.rest));
  ASSERT_TRUE(result.ok()) << result.error().describe();
  EXPECT_EQ(result->vertex_count, 3u);
}

TEST(GltfHostile, MalformedAndDeeplyNestedJson) {
  // Property: garbage, wrong types and JSON nested 100,000 deep (a recursive parser or a
  // recursive destructor would overflow the stack) give errors.
  TempDir dir;
  Triangle file;
  const std::string valid = file.writer.json(file.rest);
  const std::string deep_array = std::string(100000, '[') + std::string(100000, ']');
  std::string deep_object;
  for (int i = 0; i < 100000; ++i) deep_object += "{\"a\":";
  deep_object += "0" + std::string(100000, '}');
  const std::pair<std::string, std::string> cases[] = {
      {"", "an empty file"},
      {"null", "null"},
      {"[]", "an array"},
      {"{\"asset\":{\"version\":\"2.0\"}", "an unterminated object"},
      {std::string("\x00\xff\xfe{", 4), "binary garbage"},
      {deep_array, "arrays nested 100000 deep"},
      {"{\"asset\":{\"version\":\"2.0\"},\"extras\":" + deep_object + "}", "objects nested 100000 deep in extras"},
      {replaced(valid, "\"nodes\":[{\"mesh\":0}]", "\"nodes\":{\"mesh\":0}"), "nodes as an object"},
      {replaced(valid, "\"count\":3,\"type\":\"VEC3\"", "\"count\":\"three\",\"type\":\"VEC3\""), "a count as a string"},
      {replaced(valid, "\"count\":3,\"type\":\"VEC3\"", "\"count\":-3,\"type\":\"VEC3\""), "a negative count"},
      {replaced(valid, "\"count\":3,\"type\":\"VEC3\"", "\"count\":1e300,\"type\":\"VEC3\""), "a count of 1e300"},
      {replaced(valid, "\"type\":\"VEC3\"", "\"type\":\"VEC7\""), "an unknown accessor type"},
      {replaced(valid, "\"componentType\":5126", "\"componentType\":1"), "an unknown component type"},
  };
  for (const auto& [json, what] : cases) expect_refused(dir, file, json, what);
}

TEST(GltfHostile, HugeCountsAreCheckedAgainstTheBuffers) {
  // Property: accessor, sparse, buffer and bufferView counts far beyond the bytes present are
  // refused (not allocated), including values that only fit in 64 bits.
  TempDir dir;
  Triangle file;
  const std::string valid = file.writer.json(file.rest);
  const std::string position_count = "\"count\":3,\"type\":\"VEC3\"";
  for (uint64_t count : {uint64_t(1) << 31, uint64_t(0xFFFFFFFFu), uint64_t(1) << 40, uint64_t(1) << 62,
                         std::numeric_limits<uint64_t>::max()}) {
    expect_refused(dir, file, replaced(valid, position_count, "\"count\":" + n(count) + ",\"type\":\"VEC3\""),
                   "POSITION count " + n(count));
  }
  expect_refused(dir, file, replaced(valid, "\"buffers\":[{\"byteLength\":", "\"buffers\":[{\"byteLength\":9223372036854775807,\"x\":"),
                 "a buffer of 2^63 bytes");
  // A sparse accessor whose sparse count is huge.
  Triangle sparse;
  const int values = sparse.writer.floats({0, 1, 0}, "VEC3");
  const int indices = sparse.writer.u16({1, 0}, "SCALAR");
  const int target = sparse.writer.accessor_json(
      "{\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"sparse\":{\"count\":4294967295,\"indices\":"
      "{\"bufferView\":" + n(uint64_t(indices)) + ",\"componentType\":5123},\"values\":{\"bufferView\":" +
      n(uint64_t(values)) + "}}}");
  sparse.rest = replaced(sparse.rest, "\"indices\":1}", "\"indices\":1,\"targets\":[{\"POSITION\":" + n(uint64_t(target)) + "}]}");
  expect_refused(dir, sparse, sparse.writer.json(sparse.rest), "a sparse count of 2^32 - 1");
}

TEST(GltfHostile, OffsetArithmeticOverflowingSixtyFourBits) {
  // Property: byteOffset + count * stride is computed without wrapping: offsets and strides chosen
  // so that the 64-bit sum wraps to a small number are refused, not read out of bounds.
  TempDir dir;
  Triangle file;
  const std::string valid = file.writer.json(file.rest);
  const std::string view0 = "{\"buffer\":0,\"byteOffset\":0,\"byteLength\":36}";
  const std::pair<std::string, std::string> views[] = {
      {"{\"buffer\":0,\"byteOffset\":18446744073709551612,\"byteLength\":36}", "bufferView offset 2^64 - 4"},
      {"{\"buffer\":0,\"byteOffset\":4,\"byteLength\":18446744073709551615}", "bufferView length 2^64 - 1"},
      {"{\"buffer\":0,\"byteOffset\":0,\"byteLength\":36,\"byteStride\":252}", "stride 252 beyond the view"},
  };
  for (const auto& [view, what] : views) expect_refused(dir, file, replaced(valid, view0, view), what);
  const std::string accessor0 = "{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}";
  const std::pair<std::string, std::string> accessors[] = {
      {"{\"bufferView\":0,\"byteOffset\":18446744073709551608,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}",
       "accessor offset 2^64 - 8"},
      // 12 x 1537228672809129302 = 2^64 + 8: a wrapping product would look like 8 bytes.
      {"{\"bufferView\":0,\"componentType\":5126,\"count\":1537228672809129302,\"type\":\"VEC3\"}",
       "count whose byte size wraps to 8"},
      {"{\"bufferView\":0,\"byteOffset\":18446744073709551615,\"componentType\":5126,\"count\":1,\"type\":\"VEC3\"}",
       "accessor offset 2^64 - 1"},
  };
  for (const auto& [accessor, what] : accessors) expect_refused(dir, file, replaced(valid, accessor0, accessor), what);
}

TEST(GltfHostile, DeepAndCyclicNodeGraphs) {
  // Property: cycles (a node its own child, a longer loop, a scene root inside a loop) are
  // refused; a legal chain of 20,000 nested nodes imports without overflowing the stack.
  TempDir dir;
  Triangle file;
  const std::string valid = file.writer.json(file.rest);
  expect_refused(dir, file, replaced(valid, "\"nodes\":[{\"mesh\":0}]", "\"nodes\":[{\"mesh\":0,\"children\":[0]}]"),
                 "a node that is its own child");
  expect_refused(dir, file,
                 replaced(valid, "\"nodes\":[{\"mesh\":0}]",
                          "\"nodes\":[{\"mesh\":0,\"children\":[1]},{\"children\":[2]},{\"children\":[1]}]"),
                 "a loop below the root");
  expect_refused(dir, file,
                 replaced(valid, "\"nodes\":[{\"mesh\":0}]", "\"nodes\":[{\"mesh\":0,\"children\":[4294967295]}]"),
                 "a child index of 2^32 - 1");
  expect_refused(dir, file, replaced(valid, "\"nodes\":[{\"mesh\":0}]", "\"nodes\":[{\"mesh\":0,\"children\":[-1]}]"),
                 "a child index of -1");

  constexpr int kDepth = 20000;
  std::string nodes = "\"nodes\":[";
  for (int i = 0; i < kDepth; ++i) {
    nodes += std::string(i ? "," : "") + "{\"translation\":[0.001,0,0],\"children\":[" + std::to_string(i + 1) + "]}";
  }
  nodes += ",{\"mesh\":0}]";
  std::string chain = replaced(valid, "\"nodes\":[{\"mesh\":0}]", nodes);
  chain = replaced(chain, "\"target\":{\"node\":0", "\"target\":{\"node\":" + std::to_string(kDepth));
  test::write_bytes(dir.file("data.bin"), file.writer.bin());
  test::write_text(dir.file("chain.gltf"), chain);
  auto result = import_gltf(dir.file("chain.gltf"));
  ASSERT_TRUE(result.ok()) << result.error().describe();
  EXPECT_NEAR(result->positions[0], kDepth * 0.001, 1e-2);
}

TEST(GltfHostile, AbsurdAnimationTimes) {
  // Property: keyframe times that are NaN, infinite or a million years long are refused (or kept
  // within GltfImportOptions::max_position_bytes), never turned into a huge allocation.
  TempDir dir;
  for (float last : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(), 3.2e13f, 1e38f}) {
    Triangle file;
    std::vector<uint8_t>& bin = file.writer.bin();
    std::memcpy(bin.data() + 48, &last, 4);  // bufferView 2 (times) starts at 44: its second key
    auto result = import_gltf(file.writer.write(dir, file.rest));
    EXPECT_FALSE(result.ok()) << "last keyframe at " << last << " s imported";
  }
  Triangle file;
  GltfImportOptions options;
  options.frames_per_second = 1e30f;
  auto result = import_gltf(file.writer.write(dir, file.rest), options);
  EXPECT_FALSE(result.ok()) << "sampling at 1e30 frames per second imported";
}

}  // namespace
}  // namespace coddyac::cooker
