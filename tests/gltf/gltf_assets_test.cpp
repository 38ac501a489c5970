// The Khronos sample assets in ../shared/assets (skipped when absent): counts as their README
// gives them, and baking checked against evaluations done here independently (raw buffer reads,
// the spec's formulas written out with plain arrays).
#include "common/test_assets.h"
#include "gltf/gltf_writer.h"

#include <coddyac/cooker/gltf_import.h>

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <cmath>
#include <fstream>
#include <map>
#include <numeric>

namespace coddyac::cooker {
namespace {

namespace fs = std::filesystem;

struct AssetFacts {
  std::string folder, name;
  uint32_t vertices, triangles;
  std::vector<std::pair<std::string, double>> clips;  // name ("" = any) and README duration in s
  bool binary_only_text = false;                       // only the glTF/ variant exists
};

const std::vector<AssetFacts>& asset_facts() {
  static const std::vector<AssetFacts> facts{
      {"gltf-CesiumMan", "CesiumMan", 3273, 4672, {{"", 2.0}}},
      {"gltf-Fox", "Fox", 1728, 576, {{"Survey", 3.4}, {"Walk", 0.7}, {"Run", 1.2}}},
      {"gltf-RiggedSimple", "RiggedSimple", 160, 188, {{"", 2.1}}},
      {"gltf-SimpleSkin", "SimpleSkin", 10, 8, {{"", 5.5}}, true},
      {"gltf-AnimatedMorphCube", "AnimatedMorphCube", 24, 12, {{"", 4.2}}},
      {"gltf-AnimatedMorphSphere", "AnimatedMorphSphere", 1876, 960, {{"", 7.2}}},
      {"gltf-SimpleMorph", "SimpleMorph", 3, 1, {{"", 4.0}}, true},
      {"gltf-MorphStressTest", "MorphStressTest", 1528, 2412, {{"Individuals", -1}, {"TheWave", -1}, {"Pulse", -1}}},
  };
  return facts;
}

std::vector<std::string> variants(const AssetFacts& asset) {
  std::vector<std::string> paths;
  const fs::path root = test::assets_dir() / asset.folder;
  for (const fs::path& p : {root / "glTF" / (asset.name + ".gltf"), root / "glTF-Binary" / (asset.name + ".glb")}) {
    if (fs::exists(p)) paths.push_back(p.string());
  }
  return paths;
}

#define SKIP_WITHOUT(relative)                                                                  \
  do {                                                                                          \
    if (!test::has_asset(relative)) GTEST_SKIP() << test::missing_asset_message(relative);      \
  } while (0)

SourceAnimation import_ok(const std::string& path, const GltfImportOptions& options = {}) {
  auto result = import_gltf(path, options);
  EXPECT_TRUE(result.ok()) << path << ": " << (result.ok() ? "" : result.error().describe());
  if (!result.ok()) return {};
  return std::move(result.value());
}

TEST(GltfAssets, EveryAssetImportsWithTheReadmeCounts) {
  // Property: vertex and triangle counts, clip names and durations as the assets' README says,
  // positions of the documented size and all finite, for the .gltf and the .glb variants.
  SKIP_WITHOUT("README.md");
  for (const AssetFacts& asset : asset_facts()) {
    const auto paths = variants(asset);
    EXPECT_EQ(paths.size(), asset.binary_only_text ? 1u : 2u) << asset.folder;
    for (const std::string& path : paths) {
      SCOPED_TRACE(path);
      const SourceAnimation animation = import_ok(path);
      EXPECT_EQ(animation.vertex_count, asset.vertices);
      EXPECT_EQ(animation.triangles.size(), size_t(asset.triangles) * 3);
      ASSERT_EQ(animation.clips.size(), asset.clips.size());
      for (size_t c = 0; c < asset.clips.size(); ++c) {
        const SourceClip& clip = animation.clips[c];
        if (!asset.clips[c].first.empty()) {
          EXPECT_EQ(clip.name, asset.clips[c].first);
        }
        if (asset.clips[c].second > 0) {
          // The README rounds durations to 0.1 s; frame_count = floor(duration * 30) + 1.
          EXPECT_NEAR(double(clip.frame_count), asset.clips[c].second * 30 + 1, 0.05 * 30 + 1) << clip.name;
        }
        EXPECT_GT(clip.frame_count, 1u);
      }
      ASSERT_EQ(animation.positions.size(), size_t(animation.total_frames()) * animation.vertex_count * 3);
      EXPECT_TRUE(std::all_of(animation.positions.begin(), animation.positions.end(), [](float v) { return std::isfinite(v); }));
      for (uint32_t index : animation.triangles) ASSERT_LT(index, animation.vertex_count);
    }
  }
}

TEST(GltfAssets, TextAndBinaryVariantsBakeTheSamePositions) {
  // Property: the .gltf (external buffers) and .glb (BIN chunk) of one asset bake identically.
  SKIP_WITHOUT("README.md");
  for (const AssetFacts& asset : asset_facts()) {
    const auto paths = variants(asset);
    if (paths.size() != 2) continue;
    const SourceAnimation text = import_ok(paths[0]), binary = import_ok(paths[1]);
    EXPECT_EQ(text.positions, binary.positions) << asset.folder;
    EXPECT_EQ(text.triangles, binary.triangles) << asset.folder;
    EXPECT_EQ(text.texcoords, binary.texcoords) << asset.folder;
  }
}

std::vector<uint8_t> file_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(GltfAssets, TexturedAssetsKeepTheirImageFilesByteForByte) {
  // Property: base colour images are the external files' exact bytes; TEXCOORD_0 per vertex.
  SKIP_WITHOUT("gltf-CesiumMan/glTF/CesiumMan.gltf");
  SKIP_WITHOUT("gltf-Fox/glTF/Fox.gltf");
  const std::pair<const char*, const char*> cases[] = {{"gltf-CesiumMan/glTF/CesiumMan.gltf", "gltf-CesiumMan/glTF/CesiumMan_img0.jpg"},
                                                       {"gltf-Fox/glTF/Fox.gltf", "gltf-Fox/glTF/Texture.png"}};
  for (const auto& [model, image] : cases) {
    const SourceAnimation animation = import_ok((test::assets_dir() / model).string());
    ASSERT_EQ(animation.images.size(), 1u) << model;
    EXPECT_EQ(animation.images[0].encoded, file_bytes(test::assets_dir() / image)) << model;
    EXPECT_EQ(animation.images[0].mime_type, std::string(image).ends_with(".png") ? "image/png" : "image/jpeg");
    ASSERT_EQ(animation.materials.size(), 1u);
    EXPECT_EQ(animation.materials[0].base_color_image, 0);
    EXPECT_EQ(animation.texcoords.size(), size_t(animation.vertex_count) * 2);
    EXPECT_EQ(animation.triangle_material.size(), animation.triangles.size() / 3);
  }
}

uint32_t find_root(std::vector<uint32_t>& parent, uint32_t v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}

TEST(GltfAssets, MorphStressTestHasNineComponentsAfterWelding) {
  // Property: the README's 9 connected components, counting vertices at the same rest position as
  // one (glTF duplicates vertices along seams).
  SKIP_WITHOUT("gltf-MorphStressTest/glTF-Binary/MorphStressTest.glb");
  const SourceAnimation animation = import_ok((test::assets_dir() / "gltf-MorphStressTest/glTF-Binary/MorphStressTest.glb").string());
  std::map<std::array<float, 3>, uint32_t> welded;
  std::vector<uint32_t> weld(animation.vertex_count);
  for (uint32_t v = 0; v < animation.vertex_count; ++v) {
    const float* p = animation.positions.data() + size_t(v) * 3;
    weld[v] = welded.emplace(std::array<float, 3>{p[0], p[1], p[2]}, uint32_t(welded.size())).first->second;
  }
  std::vector<uint32_t> parent(welded.size());
  std::iota(parent.begin(), parent.end(), 0u);
  for (size_t t = 0; t < animation.triangles.size(); t += 3) {
    for (int e = 1; e < 3; ++e) parent[find_root(parent, weld[animation.triangles[t + e]])] = find_root(parent, weld[animation.triangles[t]]);
  }
  size_t components = 0;
  for (uint32_t v = 0; v < parent.size(); ++v) components += find_root(parent, v) == v;
  EXPECT_EQ(components, 9u);
  EXPECT_EQ(animation.materials.size(), 2u);
}

// An accessor of floats read straight from the buffer bytes (tinygltf only parses the JSON).
std::vector<double> raw_floats(const tinygltf::Model& model, int index) {
  const tinygltf::Accessor& accessor = model.accessors[size_t(index)];
  const tinygltf::BufferView& view = model.bufferViews[size_t(accessor.bufferView)];
  const std::vector<unsigned char>& buffer = model.buffers[size_t(view.buffer)].data;
  const size_t components = size_t(tinygltf::GetNumComponentsInType(uint32_t(accessor.type)));
  const size_t stride = view.byteStride ? view.byteStride : components * 4;
  EXPECT_EQ(accessor.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  std::vector<double> values;
  for (size_t i = 0; i < accessor.count; ++i) {
    for (size_t c = 0; c < components; ++c) {
      float v;
      std::memcpy(&v, buffer.data() + view.byteOffset + accessor.byteOffset + i * stride + c * 4, 4);
      values.push_back(v);
    }
  }
  return values;
}

bool keep_nothing(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) { return true; }

tinygltf::Model parse(const fs::path& path) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&keep_nothing, nullptr);
  tinygltf::Model model;
  std::string err, warn;
  const bool ok = path.extension() == ".glb" ? loader.LoadBinaryFromFile(&model, &err, &warn, path.string())
                                             : loader.LoadASCIIFromFile(&model, &err, &warn, path.string());
  EXPECT_TRUE(ok) << err;
  return model;
}

TEST(GltfAssets, SimpleMorphMatchesTheSpecByHand) {
  // Property: every frame = base + w0 * target0 + w1 * target1, with the weights interpolated
  // linearly between the keyframes (times and weights read from the raw buffer).
  SKIP_WITHOUT("gltf-SimpleMorph/glTF/SimpleMorph.gltf");
  const fs::path path = test::assets_dir() / "gltf-SimpleMorph/glTF/SimpleMorph.gltf";
  const tinygltf::Model model = parse(path);
  const tinygltf::Primitive& primitive = model.meshes[0].primitives[0];
  const auto base = raw_floats(model, primitive.attributes.at("POSITION"));
  const auto delta0 = raw_floats(model, primitive.targets[0].at("POSITION"));
  const auto delta1 = raw_floats(model, primitive.targets[1].at("POSITION"));
  const auto times = raw_floats(model, model.animations[0].samplers[0].input);
  const auto weights = raw_floats(model, model.animations[0].samplers[0].output);  // 2 per keyframe
  ASSERT_EQ(weights.size(), times.size() * 2);
  const SourceAnimation animation = import_ok(path.string());
  const uint32_t frames = animation.clips[0].frame_count;
  ASSERT_EQ(frames, uint32_t(std::floor(times.back() * 30 + 1e-6)) + 1);
  for (uint32_t f = 0; f < frames; ++f) {
    const double t = f + 1 == frames ? times.back() : f / 30.0;
    size_t k = 0;
    while (k + 2 < times.size() && t >= times[k + 1]) ++k;
    const double s = std::clamp((t - times[k]) / (times[k + 1] - times[k]), 0.0, 1.0);
    const double w0 = weights[2 * k] + s * (weights[2 * k + 2] - weights[2 * k]);
    const double w1 = weights[2 * k + 1] + s * (weights[2 * k + 3] - weights[2 * k + 1]);
    for (size_t i = 0; i < base.size(); ++i) {
      EXPECT_NEAR(animation.frame_positions(f)[i], base[i] + w0 * delta0[i] + w1 * delta1[i], 1e-5) << "frame " << f;
    }
  }
}

TEST(GltfAssets, SimpleSkinMatchesTheSpecByHand) {
  // Property: the second joint turns about z; slerp of z-rotations is a linear angle, so every
  // frame is v' = w0 * v + w1 * (T(0,1) R(angle(t)) T(0,-1) v), computed with plain arrays.
  SKIP_WITHOUT("gltf-SimpleSkin/glTF/SimpleSkin.gltf");
  const fs::path path = test::assets_dir() / "gltf-SimpleSkin/glTF/SimpleSkin.gltf";
  const tinygltf::Model model = parse(path);
  const tinygltf::Primitive& primitive = model.meshes[0].primitives[0];
  const auto positions = raw_floats(model, primitive.attributes.at("POSITION"));
  const auto weights = raw_floats(model, primitive.attributes.at("WEIGHTS_0"));
  const auto times = raw_floats(model, model.animations[0].samplers[0].input);
  const auto rotations = raw_floats(model, model.animations[0].samplers[0].output);
  // JOINTS_0 (unsigned shorts) read raw too.
  const tinygltf::Accessor& joints_accessor = model.accessors[size_t(primitive.attributes.at("JOINTS_0"))];
  const tinygltf::BufferView& joints_view = model.bufferViews[size_t(joints_accessor.bufferView)];
  const SourceAnimation animation = import_ok(path.string());
  const uint32_t frames = animation.clips[0].frame_count;
  ASSERT_EQ(frames, 166u);
  for (uint32_t f = 0; f < frames; ++f) {
    const double t = f + 1 == frames ? times.back() : f / 30.0;
    size_t k = 0;
    while (k + 2 < times.size() && t >= times[k + 1]) ++k;
    const double s = std::clamp((t - times[k]) / (times[k + 1] - times[k]), 0.0, 1.0);
    const double a0 = 2 * std::atan2(rotations[4 * k + 2], rotations[4 * k + 3]);
    const double a1 = 2 * std::atan2(rotations[4 * k + 6], rotations[4 * k + 7]);
    const double angle = a0 + s * (a1 - a0);  // keyframes here stay within (-90, 90) degrees
    for (size_t v = 0; v < positions.size() / 3; ++v) {
      double total[3] = {0, 0, 0};
      for (int i = 0; i < 4; ++i) {
        uint16_t joint;
        std::memcpy(&joint, model.buffers[size_t(joints_view.buffer)].data.data() + joints_view.byteOffset +
                                joints_accessor.byteOffset + v * (joints_view.byteStride ? joints_view.byteStride : 8) + i * 2,
                    2);
        const double w = weights[v * 4 + size_t(i)];
        const double x = positions[v * 3], y = positions[v * 3 + 1], z = positions[v * 3 + 2];
        if (joint == 0) {  // the root joint never moves, its inverse bind is the identity
          total[0] += w * x, total[1] += w * y, total[2] += w * z;
        } else {  // bind: translated by (0, 1); inverse bind takes it back to the origin
          const double ly = y - 1;
          total[0] += w * (std::cos(angle) * x - std::sin(angle) * ly);
          total[1] += w * (std::sin(angle) * x + std::cos(angle) * ly + 1);
          total[2] += w * z;
        }
      }
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(animation.frame_positions(f)[v * 3 + size_t(c)], total[c], 1e-4) << f << " " << v;
    }
  }
}

TEST(GltfAssets, MorphAssetsFrameZeroMatchesADirectEvaluation) {
  // Property: frame 0 (time 0) of the morph assets is base + sum(weights(0) x delta) for every
  // vertex, the weights being the first keyframe (all clips start at or after 0 here).
  for (const char* relative : {"gltf-AnimatedMorphCube/glTF/AnimatedMorphCube.gltf", "gltf-AnimatedMorphSphere/glTF/AnimatedMorphSphere.gltf"}) {
    SKIP_WITHOUT(relative);
    const fs::path path = test::assets_dir() / relative;
    const tinygltf::Model model = parse(path);
    const tinygltf::Primitive& primitive = model.meshes[0].primitives[0];
    const auto base = raw_floats(model, primitive.attributes.at("POSITION"));
    const auto weights = raw_floats(model, model.animations[0].samplers[0].output);
    const SourceAnimation animation = import_ok(path.string());
    std::vector<double> expected = base;
    for (size_t target = 0; target < primitive.targets.size(); ++target) {
      const auto delta = raw_floats(model, primitive.targets[target].at("POSITION"));
      for (size_t i = 0; i < expected.size(); ++i) expected[i] += weights[target] * delta[i];
    }
    // The mesh node's T R S, applied here with v' = v + 2w (q x v) + 2 q x (q x v).
    const tinygltf::Node& node = model.nodes[0];
    ASSERT_EQ(node.mesh, 0);
    const double q[4] = {node.rotation.empty() ? 0 : node.rotation[0], node.rotation.empty() ? 0 : node.rotation[1],
                         node.rotation.empty() ? 0 : node.rotation[2], node.rotation.empty() ? 1 : node.rotation[3]};
    for (size_t v = 0; v < expected.size() / 3; ++v) {
      double p[3];
      for (int c = 0; c < 3; ++c) p[c] = expected[v * 3 + size_t(c)] * (node.scale.empty() ? 1.0 : node.scale[size_t(c)]);
      const double u[3] = {q[1] * p[2] - q[2] * p[1], q[2] * p[0] - q[0] * p[2], q[0] * p[1] - q[1] * p[0]};
      const double uu[3] = {q[1] * u[2] - q[2] * u[1], q[2] * u[0] - q[0] * u[2], q[0] * u[1] - q[1] * u[0]};
      for (int c = 0; c < 3; ++c) {
        const double world = p[c] + 2 * q[3] * u[c] + 2 * uu[c] + (node.translation.empty() ? 0.0 : node.translation[size_t(c)]);
        EXPECT_NEAR(animation.positions[v * 3 + size_t(c)], world, 1e-3) << relative << " vertex " << v;
      }
    }
  }
}

// Writes a copy of `source` without animations, materials and images (JSON and buffers embedded).
std::string without_animation(const fs::path& source, const test::TempDir& dir) {
  tinygltf::Model model = parse(source);
  model.animations.clear();
  model.materials.clear();
  model.textures.clear();
  model.images.clear();
  model.samplers.clear();
  for (auto& mesh : model.meshes) {
    for (auto& primitive : mesh.primitives) primitive.material = -1;
  }
  tinygltf::TinyGLTF writer;
  const std::string out = dir.file("static.gltf");
  EXPECT_TRUE(writer.WriteGltfSceneToFile(&model, out, false, true, false, false));
  return out;
}

// Column-major 4x4 matrices as plain arrays.
using Matrix = std::array<double, 16>;

Matrix multiply(const Matrix& a, const Matrix& b) {
  Matrix m{};
  for (int col = 0; col < 4; ++col) {
    for (int row = 0; row < 4; ++row) {
      for (int k = 0; k < 4; ++k) m[size_t(col * 4 + row)] += a[size_t(k * 4 + row)] * b[size_t(col * 4 + k)];
    }
  }
  return m;
}

Matrix node_local(const tinygltf::Node& node) {
  if (!node.matrix.empty()) {
    Matrix m;
    std::copy(node.matrix.begin(), node.matrix.end(), m.begin());
    return m;
  }
  const double x = node.rotation.empty() ? 0 : node.rotation[0], y = node.rotation.empty() ? 0 : node.rotation[1];
  const double z = node.rotation.empty() ? 0 : node.rotation[2], w = node.rotation.empty() ? 1 : node.rotation[3];
  const double s[3] = {node.scale.empty() ? 1 : node.scale[0], node.scale.empty() ? 1 : node.scale[1], node.scale.empty() ? 1 : node.scale[2]};
  const Matrix r{1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w), 0,
                 2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w), 0,
                 2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y), 0,
                 0, 0, 0, 1};
  Matrix m = r;
  for (int col = 0; col < 3; ++col) {
    for (int row = 0; row < 3; ++row) m[size_t(col * 4 + row)] *= s[col];
  }
  for (int row = 0; row < 3; ++row) m[size_t(12 + row)] = node.translation.empty() ? 0 : node.translation[size_t(row)];
  return m;
}

// The world matrix of `target` at the rest pose, walking up through its parents.
Matrix rest_world(const tinygltf::Model& model, int target) {
  Matrix world = node_local(model.nodes[size_t(target)]);
  for (int child = target;;) {
    int parent = -1;
    for (size_t n = 0; n < model.nodes.size(); ++n) {
      if (std::find(model.nodes[n].children.begin(), model.nodes[n].children.end(), child) != model.nodes[n].children.end()) parent = int(n);
    }
    if (parent < 0) return world;
    world = multiply(node_local(model.nodes[size_t(parent)]), world);
    child = parent;
  }
}

// JOINTS_0 (unsigned byte or short) read straight from the buffer.
std::vector<uint32_t> raw_joints(const tinygltf::Model& model, int index) {
  const tinygltf::Accessor& accessor = model.accessors[size_t(index)];
  const tinygltf::BufferView& view = model.bufferViews[size_t(accessor.bufferView)];
  const size_t size = accessor.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ? 1 : 2;
  const size_t stride = view.byteStride ? view.byteStride : 4 * size;
  const unsigned char* base = model.buffers[size_t(view.buffer)].data.data() + view.byteOffset + accessor.byteOffset;
  std::vector<uint32_t> joints;
  for (size_t i = 0; i < accessor.count * 4; ++i) {
    const unsigned char* p = base + (i / 4) * stride + (i % 4) * size;
    joints.push_back(size == 1 ? p[0] : uint32_t(p[0] | p[1] << 8));
  }
  return joints;
}

TEST(GltfAssets, SkinnedAssetsAtRestPoseMatchLinearBlendSkinningByHand) {
  // Property: with the animations removed, every vertex is sum(w_i x world(joint_i) x
  // inverseBind_i x v) with the nodes' rest transforms, evaluated here with plain arrays (the
  // skinned mesh node's own transform not applied). For CesiumMan and Fox the rest pose is the
  // bind pose, so the joint matrices all equal the mesh node's world matrix.
  for (const char* relative : {"gltf-CesiumMan/glTF/CesiumMan.gltf", "gltf-RiggedSimple/glTF/RiggedSimple.gltf", "gltf-Fox/glTF/Fox.gltf"}) {
    SKIP_WITHOUT(relative);
    test::TempDir dir;
    const fs::path source = test::assets_dir() / relative;
    const SourceAnimation animation = import_ok(without_animation(source, dir));
    ASSERT_EQ(animation.clips.size(), 1u);
    EXPECT_EQ(animation.clips[0].name, "static");
    const tinygltf::Model model = parse(source);
    const tinygltf::Skin& skin = model.skins[0];
    const auto inverse_bind = raw_floats(model, skin.inverseBindMatrices);
    std::vector<Matrix> joint_matrices;
    for (size_t j = 0; j < skin.joints.size(); ++j) {
      Matrix ibm;
      std::copy_n(inverse_bind.begin() + std::ptrdiff_t(j * 16), 16, ibm.begin());
      joint_matrices.push_back(multiply(rest_world(model, skin.joints[j]), ibm));
    }
    const tinygltf::Primitive& primitive = model.meshes[0].primitives[0];
    const auto raw = raw_floats(model, primitive.attributes.at("POSITION"));
    const auto weights = raw_floats(model, primitive.attributes.at("WEIGHTS_0"));
    const auto joints = raw_joints(model, primitive.attributes.at("JOINTS_0"));
    ASSERT_EQ(raw.size(), animation.positions.size());
    double extent = 0, worst = 0;
    for (size_t v = 0; v < raw.size() / 3; ++v) {
      const double total = weights[v * 4] + weights[v * 4 + 1] + weights[v * 4 + 2] + weights[v * 4 + 3];
      for (int row = 0; row < 3; ++row) {
        double expected = 0;
        for (size_t i = 0; i < 4; ++i) {
          const Matrix& m = joint_matrices[joints[v * 4 + i]];
          double moved = m[size_t(12 + row)];
          for (int k = 0; k < 3; ++k) moved += m[size_t(k * 4 + row)] * raw[v * 3 + size_t(k)];
          expected += weights[v * 4 + i] / total * moved;
        }
        extent = std::max(extent, std::abs(expected));
        worst = std::max(worst, std::abs(expected - animation.positions[v * 3 + size_t(row)]));
      }
    }
    EXPECT_LT(worst, 1e-5 * extent) << relative;
    if (std::string(relative).find("RiggedSimple") == std::string::npos) {
      int mesh_node = -1;
      for (size_t n = 0; n < model.nodes.size(); ++n) mesh_node = model.nodes[n].mesh == 0 ? int(n) : mesh_node;
      const Matrix mesh_world = rest_world(model, mesh_node);
      for (const Matrix& m : joint_matrices) {
        for (size_t i = 0; i < 16; ++i) EXPECT_NEAR(m[i], mesh_world[i], 1e-3 * std::max(1.0, std::abs(mesh_world[i]))) << relative;
      }
    }
  }
}

}  // namespace
}  // namespace coddyac::cooker
