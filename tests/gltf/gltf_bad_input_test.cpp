// Hostile and broken glTF files, generated from a valid one by editing its JSON or bytes: each
// must give an error that names the problem (never a crash, never a partial result).
#include "gltf/gltf_writer.h"

#include <coddyac/cooker/gltf_import.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace coddyac::cooker {
namespace {

using test::GltfWriter;
using test::TempDir;

// A valid file: an indexed triangle with texture coordinates, one translation animation.
struct ValidFile {
  GltfWriter writer;
  std::string rest;
  int positions = -1;

  explicit ValidFile(std::vector<float> position_values = {0, 0, 0, 1, 0, 0, 0, 1, 0}) {
    positions = writer.floats(position_values, "VEC3");
    const int indices = writer.u16({0, 1, 2}, "SCALAR");
    const int input = writer.floats({0, 1}, "SCALAR");
    const int output = writer.floats({0, 0, 0, 1, 0, 0}, "VEC3");
    rest = "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(positions) + "},\"indices\":" +
           std::to_string(indices) + "}]}],\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}],\"scene\":0,"
           "\"animations\":[{\"name\":\"move\",\"samplers\":[{\"input\":" + std::to_string(input) + ",\"output\":" +
           std::to_string(output) + "}],\"channels\":[{\"sampler\":0,\"target\":{\"node\":0,\"path\":\"translation\"}}]}]";
  }
  std::string json() const { return writer.json(rest); }
  std::string write(const TempDir& dir) const { return writer.write(dir, rest); }
};

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "the test's edit did not apply: " << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// Imports `path` and checks it fails with a message containing every one of `words`.
void expect_error(const std::string& path, std::initializer_list<const char*> words, const GltfImportOptions& options = {}) {
  auto result = import_gltf(path, options);
  ASSERT_FALSE(result.ok()) << "imported although broken: " << path;
  const std::string message = result.error().describe();
  for (const char* word : words) EXPECT_NE(message.find(word), std::string::npos) << "'" << word << "' not in: " << message;
}

// Writes data.bin and `json` as test.gltf; returns the path.
std::string write_json(const TempDir& dir, const ValidFile& file, const std::string& json) {
  test::write_bytes(dir.file("data.bin"), file.writer.bin());
  test::write_text(dir.file("test.gltf"), json);
  return dir.file("test.gltf");
}

TEST(GltfBadInput, TheValidBaseFileImports) {
  // Property: the file every other case breaks is itself fine (so each error is the edit's).
  TempDir dir;
  ValidFile file;
  auto result = import_gltf(file.write(dir));
  ASSERT_TRUE(result.ok()) << result.error().describe();
  EXPECT_EQ(result->total_frames(), 31u);
}

TEST(GltfBadInput, MissingUnreadableAndEmptyFiles) {
  // Property: a missing path, a folder and an empty file are i/o or truncation errors naming it.
  TempDir dir;
  expect_error(dir.file("absent.gltf"), {"absent.gltf", "does not exist"});
  expect_error(dir.path().string(), {"not a readable file"});
  test::write_text(dir.file("empty.gltf"), "");
  expect_error(dir.file("empty.gltf"), {"empty"});
}

TEST(GltfBadInput, BadJson) {
  // Property: malformed JSON (cut off, or not an object) is refused.
  TempDir dir;
  ValidFile file;
  const std::string json = file.json();
  expect_error(write_json(dir, file, json.substr(0, json.size() / 2)), {"corrupt"});
  expect_error(write_json(dir, file, "[1, 2, 3]"), {"corrupt"});
  expect_error(write_json(dir, file, "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": 7}"), {"corrupt"});
}

TEST(GltfBadInput, EveryTruncationOfAGlbIsRefused) {
  // Property: any prefix of a valid GLB fails (the header's length, the chunk lengths, the
  // buffer's byteLength all disagree with what is left), without crashing.
  TempDir dir;
  ValidFile file;
  const std::vector<uint8_t> glb = file.writer.glb(file.rest);
  test::write_bytes(dir.file("whole.glb"), glb);
  ASSERT_TRUE(import_gltf(dir.file("whole.glb")).ok());
  for (size_t size = 1; size < glb.size(); size += (size < 40 ? 1 : 7)) {
    test::write_bytes(dir.file("cut.glb"), std::vector<uint8_t>(glb.begin(), glb.begin() + std::ptrdiff_t(size)));
    auto result = import_gltf(dir.file("cut.glb"));
    EXPECT_FALSE(result.ok()) << "prefix of " << size << " bytes imported";
  }
  expect_error(dir.file("cut.glb"), {"truncated", "GLB"});
}

TEST(GltfBadInput, BufferShorterThanDeclared) {
  // Property: an external buffer with fewer bytes than its byteLength is refused.
  TempDir dir;
  ValidFile file;
  const std::string path = file.write(dir);
  const std::vector<uint8_t>& bin = file.writer.bin();
  ASSERT_GT(bin.size(), 8u);
  test::write_bytes(dir.file("data.bin"), std::vector<uint8_t>(bin.begin(), bin.end() - 8));
  expect_error(path, {"data.bin"});
}

TEST(GltfBadInput, BufferViewOutOfItsBuffer) {
  // Property: a bufferView reaching past its buffer's bytes is found before anything is read.
  TempDir dir;
  ValidFile file;
  const std::string json = replaced(file.json(), "\"byteOffset\":0,\"byteLength\":36", "\"byteOffset\":60,\"byteLength\":36");
  expect_error(write_json(dir, file, json), {"bufferView 0", "out of range"});
  const std::string huge = replaced(file.json(), "\"byteOffset\":0,\"byteLength\":36", "\"byteOffset\":18446744073709551000,\"byteLength\":36");
  expect_error(write_json(dir, file, huge), {"corrupt"});
}

TEST(GltfBadInput, AccessorOutOfItsBufferView) {
  // Property: count, byteOffset and byteStride are checked against the bufferView's length.
  TempDir dir;
  ValidFile file;
  std::string json = replaced(file.json(), "\"count\":3,\"type\":\"VEC3\"", "\"count\":4,\"type\":\"VEC3\"");
  expect_error(write_json(dir, file, json), {"POSITION", "run past"});
  json = replaced(file.json(), "\"bufferView\":0,\"componentType\":5126,\"count\":3",
                  "\"bufferView\":0,\"byteOffset\":4,\"componentType\":5126,\"count\":3");
  expect_error(write_json(dir, file, json), {"POSITION", "run past"});
  json = replaced(file.json(), "\"byteOffset\":0,\"byteLength\":36}", "\"byteOffset\":0,\"byteLength\":36,\"byteStride\":4}");
  expect_error(write_json(dir, file, json), {"byteStride"});
  json = replaced(file.json(), "\"byteOffset\":0,\"byteLength\":36}", "\"byteOffset\":0,\"byteLength\":36,\"byteStride\":16}");
  expect_error(write_json(dir, file, json), {"run past"});
  json = replaced(file.json(), "\"count\":3,\"type\":\"VEC3\"", "\"count\":3000000000,\"type\":\"VEC3\"");
  expect_error(write_json(dir, file, json), {"count"});
  json = replaced(file.json(), "\"POSITION\":0", "\"POSITION\":99");
  expect_error(write_json(dir, file, json), {"99"});
}

TEST(GltfBadInput, IndicesOutOfRange) {
  // Property: an index not below the primitive's vertex count is named with its position.
  TempDir dir;
  ValidFile file;
  std::vector<uint8_t> bin = file.writer.bin();
  bin[36 + 2] = 7;  // second index (bufferView 1 starts at 36) becomes 7
  test::write_bytes(dir.file("data.bin"), bin);
  test::write_text(dir.file("test.gltf"), file.json());
  expect_error(dir.file("test.gltf"), {"index 7", "out of range"});
}

TEST(GltfBadInput, NonFinitePositionsInTheFileOrAfterBaking) {
  // Property: NaN or infinite positions are refused, and so are finite ones that baking turns
  // into infinities (here a scale of 1e30 on coordinates of 1e30).
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    TempDir dir;
    ValidFile file({0, 0, 0, bad, 0, 0, 0, 1, 0});
    expect_error(file.write(dir), {"POSITION", "not finite"});
  }
  TempDir dir;
  ValidFile file({0, 0, 0, 1e30f, 0, 0, 0, 1, 0});
  const std::string json = replaced(file.json(), "\"nodes\":[{\"mesh\":0}]", "\"nodes\":[{\"mesh\":0,\"scale\":[1e30,1,1]}]");
  expect_error(write_json(dir, file, json), {"non-finite baked position", "vertex 1"});
}

TEST(GltfBadInput, UnsupportedRequiredExtensionIsNamed) {
  // Property: a required extension we cannot honour is an 'unsupported' error naming it; a
  // required extension we can honour (KHR_mesh_quantization) is accepted.
  TempDir dir;
  ValidFile file;
  std::string json = replaced(file.json(), "\"asset\":", "\"extensionsUsed\":[\"KHR_draco_mesh_compression\",\"EXT_meshopt_compression\"],"
                                                         "\"extensionsRequired\":[\"KHR_draco_mesh_compression\",\"EXT_meshopt_compression\"],\"asset\":");
  expect_error(write_json(dir, file, json), {"unsupported", "KHR_draco_mesh_compression", "EXT_meshopt_compression"});
  json = replaced(file.json(), "\"asset\":", "\"extensionsUsed\":[\"KHR_mesh_quantization\"],\"extensionsRequired\":[\"KHR_mesh_quantization\"],\"asset\":");
  EXPECT_TRUE(import_gltf(write_json(dir, file, json)).ok());
}

TEST(GltfBadInput, ExternalUrisMustStayInsideTheAssetFolder) {
  // Property: '../', percent-encoded '../' and absolute URIs are refused even where the file
  // exists, for buffers and for images.
  TempDir dir;
  ValidFile file;
  std::filesystem::create_directories(dir.path() / "sub");
  test::write_bytes(dir.file("data.bin"), file.writer.bin());
  for (const std::string& uri : {std::string("../data.bin"), std::string("..%2Fdata.bin"), std::string("x/../../data.bin"), dir.file("data.bin")}) {
    test::write_text(dir.file("sub/test.gltf"), replaced(file.json(), "\"uri\":\"data.bin\"", "\"uri\":\"" + uri + "\""));
    expect_error(dir.file("sub/test.gltf"), {"outside the asset's folder"});
  }
  test::write_bytes(dir.file("sub/data.bin"), file.writer.bin());
  test::write_bytes(dir.file("secret.png"), {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A});
  const std::string with_image = file.json().substr(0, file.json().size() - 1) +
                                 ",\"materials\":[{\"pbrMetallicRoughness\":{\"baseColorTexture\":{\"index\":0}}}],"
                                 "\"textures\":[{\"source\":0}],\"images\":[{\"uri\":\"../secret.png\"}]}";
  test::write_text(dir.file("sub/test.gltf"), with_image);
  expect_error(dir.file("sub/test.gltf"), {"../secret.png", "outside the asset's folder"});
  test::write_text(dir.file("sub/test.gltf"), replaced(with_image, "../secret.png", "missing.png"));
  expect_error(dir.file("sub/test.gltf"), {"image 0", "could not be read"});
}

TEST(GltfBadInput, FilesLargerThanTheLimit) {
  // Property: max_file_bytes bounds the main file and each external file.
  TempDir dir;
  ValidFile file;
  const std::string path = file.write(dir);
  GltfImportOptions options;
  options.max_file_bytes = 64;
  expect_error(path, {"limit exceeded", "max_file_bytes"}, options);
  options.max_file_bytes = std::filesystem::file_size(path);  // the .gltf fits, data.bin (bigger?) must not
  ASSERT_GT(file.writer.bin().size(), 0u);
  test::write_bytes(dir.file("data.bin"), std::vector<uint8_t>(options.max_file_bytes + 1, 0));
  expect_error(path, {"limit exceeded", "data.bin"}, options);

  // Property: max_total_file_bytes bounds all files together, when many URIs name one file.
  TempDir many;
  ValidFile repeated;
  const std::string repeated_path = repeated.write(many);
  const uint64_t bin = repeated.writer.bin().size(), gltf = std::filesystem::file_size(repeated_path);
  GltfImportOptions total;
  total.max_total_file_bytes = gltf + bin;  // the file and its one buffer fit
  EXPECT_TRUE(import_gltf(repeated_path, total).ok());
  const std::string buffer = "{\"byteLength\":" + std::to_string(bin) + ",\"uri\":\"data.bin\"}";
  std::string json = replaced(repeated.json(), "\"buffers\":[" + buffer + "]", "\"buffers\":[" + buffer + "," + buffer + "]");
  ASSERT_NE(json, repeated.json()) << "the buffer list was not found";
  test::write_text(repeated_path, json);
  total.max_total_file_bytes = std::filesystem::file_size(repeated_path) + bin;
  expect_error(repeated_path, {"limit exceeded", "max_total_file_bytes"}, total);
}

TEST(GltfBadInput, SparseJointAndHierarchyErrors) {
  // Property: a sparse index beyond the count, a joint beyond the skin, and a node hierarchy
  // with a cycle or a node with two parents are refused.
  TempDir dir;
  {
    ValidFile file;
    const int indices = file.writer.u16({5, 0}, "SCALAR");
    const int values = file.writer.floats({0, 1, 0}, "VEC3");
    const int sparse = file.writer.accessor_json(
        "{\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"sparse\":{\"count\":1,\"indices\":{\"bufferView\":" +
        std::to_string(indices) + ",\"componentType\":5123},\"values\":{\"bufferView\":" + std::to_string(values) + "}}}");
    file.rest = replaced(file.rest, "\"indices\":1}", "\"indices\":1,\"targets\":[{\"POSITION\":" + std::to_string(sparse) + "}]}");
    expect_error(file.write(dir), {"sparse index 5", "out of range"});
  }
  {
    ValidFile file;
    const int joints = file.writer.u16({0, 0, 0, 0, 3, 0, 0, 0, 0, 0, 0, 0}, "VEC4");
    const int weights = file.writer.floats({1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, "VEC4");
    file.rest = replaced(file.rest, "\"POSITION\":0}", "\"POSITION\":0,\"JOINTS_0\":" + std::to_string(joints) + ",\"WEIGHTS_0\":" +
                                                           std::to_string(weights) + "}");
    file.rest = replaced(file.rest, "\"nodes\":[{\"mesh\":0}]", "\"skins\":[{\"joints\":[1]}],\"nodes\":[{\"mesh\":0,\"skin\":0},{}]");
    expect_error(file.write(dir), {"joint 3", "1 joints"});
  }
  {
    ValidFile file;
    file.rest = replaced(file.rest, "\"nodes\":[{\"mesh\":0}]", "\"nodes\":[{\"mesh\":0,\"children\":[1]},{\"children\":[0]}]");
    expect_error(file.write(dir), {"cycle"});
  }
  {
    ValidFile file;
    file.rest = replaced(file.rest, "\"nodes\":[{\"mesh\":0}]", "\"nodes\":[{\"mesh\":0,\"children\":[2]},{\"children\":[2]},{}]");
    file.rest = replaced(file.rest, "\"scenes\":[{\"nodes\":[0]}]", "\"scenes\":[{\"nodes\":[0,1]}]");
    expect_error(file.write(dir), {"node 2", "more than one parent"});
  }
  {
    ValidFile file;
    file.rest = replaced(file.rest, "\"nodes\":[{\"mesh\":0}]", "\"nodes\":[{\"mesh\":4}]");
    expect_error(file.write(dir), {"mesh 4", "does not exist"});
  }
}

TEST(GltfBadInput, BrokenAnimations) {
  // Property: unknown clip names are listed; output counts that do not match the keyframes,
  // decreasing times and unknown interpolations are refused.
  TempDir dir;
  ValidFile file;
  const std::string path = file.write(dir);
  GltfImportOptions options;
  options.clip_names = {"move", "jump", "swim"};
  expect_error(path, {"invalid argument", "'jump'", "'swim'"}, options);
  options.clip_names.clear();
  options.frames_per_second = 0;
  expect_error(path, {"frames_per_second"}, options);

  std::string json = replaced(file.json(), "\"count\":2,\"type\":\"VEC3\"", "\"count\":1,\"type\":\"VEC3\"");
  expect_error(write_json(dir, file, json), {"output values", "expected 2"});
  json = replaced(file.json(), "\"samplers\":[{\"input\":2,\"output\":3}]",
                  "\"samplers\":[{\"input\":2,\"output\":3,\"interpolation\":\"BOUNCE\"}]");
  expect_error(write_json(dir, file, json), {"BOUNCE"});
  std::vector<uint8_t> bin = file.writer.bin();
  const float late = 5.0f;
  std::memcpy(bin.data() + 44, &late, 4);  // first keyframe time (bufferView 2 at 44) after the second
  test::write_bytes(dir.file("data.bin"), bin);
  test::write_text(dir.file("test.gltf"), file.json());
  expect_error(dir.file("test.gltf"), {"keyframe time 1", "decreases"});
}

TEST(GltfBadInput, HugeBakedOutputIsALimitNotAnAllocation) {
  // Property: a keyframe time of 1e9 s would need billions of frames: refused by
  // max_position_bytes before anything is allocated.
  TempDir dir;
  ValidFile file;
  std::vector<uint8_t> bin = file.writer.bin();
  const float far = 1e9f;
  std::memcpy(bin.data() + 48, &far, 4);  // the last keyframe time
  test::write_bytes(dir.file("data.bin"), bin);
  test::write_text(dir.file("test.gltf"), file.json());
  expect_error(dir.file("test.gltf"), {"limit exceeded", "max_position_bytes"});
}

TEST(GltfBadInput, ByteChangesAnywhereInAGlbNeverBreakTheContract) {
  // Property: for 500 deterministic single-byte changes of a valid GLB, the import
  // either fails with a message or gives a consistent result (sizes as documented, indices in
  // range, finite positions); it never crashes (this also runs under the sanitizers).
  ValidFile file;
  file.rest = replaced(file.rest, "\"indices\":1}", "\"indices\":1,\"mode\":4}");
  const std::vector<uint8_t> glb = file.writer.glb(file.rest);
  TempDir dir;
  uint32_t state = 12345;
  auto next = [&] { return state = state * 1664525u + 1013904223u; };
  size_t imported = 0;
  for (int trial = 0; trial < 500; ++trial) {
    std::vector<uint8_t> bytes = glb;
    const size_t at = next() % bytes.size();
    const uint8_t values[] = {uint8_t(next() >> 24), '9', '-', '"', '}', '0', 0xFF};
    bytes[at] = values[next() % 7];
    test::write_bytes(dir.file("mutated.glb"), bytes);
    auto result = import_gltf(dir.file("mutated.glb"));
    if (!result.ok()) {
      EXPECT_FALSE(result.error().message.empty());
      continue;
    }
    ++imported;
    const SourceAnimation& a = result.value();
    ASSERT_EQ(a.positions.size(), size_t(a.total_frames()) * a.vertex_count * 3) << "byte " << at;
    ASSERT_EQ(a.triangles.size() % 3, 0u);
    for (uint32_t index : a.triangles) ASSERT_LT(index, a.vertex_count) << "byte " << at;
    for (float v : a.positions) ASSERT_TRUE(std::isfinite(v)) << "byte " << at;
    ASSERT_EQ(a.triangle_material.size(), a.triangles.size() / 3);
  }
  EXPECT_GT(imported, 0u);  // changes in padding or unused bytes still import
}

}  // namespace
}  // namespace coddyac::cooker
