// Baking of small glTF files written by the tests, against expectations computed here in other
// ways than the importer: rotations about one axis as interpolated angles (what slerp must give),
// cubic splines as Bezier curves by de Casteljau, hierarchies composed by hand.
#include "gltf/gltf_writer.h"

#include <coddyac/cooker/gltf_import.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace coddyac::cooker {
namespace {

using test::GltfWriter;
using test::TempDir;

constexpr double kPi = 3.14159265358979323846;

std::string num(double v) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.9g", v);
  return text;
}

SourceAnimation import_ok(const std::string& path, const GltfImportOptions& options = {}) {
  auto result = import_gltf(path, options);
  EXPECT_TRUE(result.ok()) << (result.ok() ? "" : result.error().describe());
  if (!result.ok()) return {};
  return std::move(result.value());
}

// The time of frame f as the contract defines it (last frame exactly at the end).
double frame_time(uint32_t f, uint32_t frame_count, double end, double fps = 30.0) {
  return f + 1 == frame_count ? end : f / fps;
}

// A triangle (0,0,0) (1,0,0) (0,1,0) on node 0, whose `path` is animated by one sampler.
std::string one_channel_file(const TempDir& dir, const std::string& path, const std::string& interpolation,
                             const std::vector<float>& times, const std::vector<float>& values) {
  GltfWriter w;
  const int positions = w.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3");
  const int input = w.floats(times, "SCALAR");
  const int output = w.floats(values, path == "rotation" ? "VEC4" : "VEC3");
  return w.write(dir, "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(positions) +
                          "}}]}],\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}],\"scene\":0,"
                          "\"animations\":[{\"name\":\"move\",\"samplers\":[{\"input\":" +
                          std::to_string(input) + ",\"output\":" + std::to_string(output) + ",\"interpolation\":\"" +
                          interpolation + "\"}],\"channels\":[{\"sampler\":0,\"target\":{\"node\":0,\"path\":\"" + path + "\"}}]}]");
}

// A unit quaternion (x, y, z, w) for `degrees` about +z.
std::vector<float> z_rotation(double degrees) {
  const double half = degrees * kPi / 360.0;
  return {0, 0, float(std::sin(half)), float(std::cos(half))};
}

TEST(GltfBaking, LinearTranslationInterpolatesBetweenKeyframes) {
  // Property: vertex 1 = (1,0,0) + lerp of the keyed translations at every frame time.
  TempDir dir;
  const std::vector<float> times{0, 1, 2};
  const std::vector<float> values{0, 0, 0, 3, 0, 0, 3, -6, 0};
  auto animation = import_ok(one_channel_file(dir, "translation", "LINEAR", times, values));
  ASSERT_EQ(animation.clips.size(), 1u);
  EXPECT_EQ(animation.clips[0].name, "move");
  ASSERT_EQ(animation.clips[0].frame_count, 61u);
  for (uint32_t f = 0; f < 61; ++f) {
    const double t = frame_time(f, 61, 2.0);
    const double x = t <= 1 ? 3 * t : 3.0, y = t <= 1 ? 0.0 : -6 * (t - 1);
    const float* p = animation.frame_positions(f);
    EXPECT_NEAR(p[3], 1 + x, 1e-5) << "frame " << f;
    EXPECT_NEAR(p[4], y, 1e-5) << "frame " << f;
  }
}

TEST(GltfBaking, StepTranslationHoldsThePreviousKeyframe) {
  // Property: STEP gives the value of the last keyframe at or before the frame time.
  TempDir dir;
  auto animation = import_ok(one_channel_file(dir, "translation", "STEP", {0, 0.5f, 1}, {0, 0, 0, 2, 0, 0, 5, 0, 0}));
  ASSERT_EQ(animation.clips[0].frame_count, 31u);
  for (uint32_t f = 0; f < 31; ++f) {
    const double expected = f < 15 ? 0.0 : (f < 30 ? 2.0 : 5.0);
    EXPECT_NEAR(animation.frame_positions(f)[0], expected, 1e-6) << "frame " << f;
  }
}

TEST(GltfBaking, StepKeysAtFloatFrameTimesAreReachedOnTheirFrames) {
  // Property: a STEP key stored as float32(k / 30) shows on frame k at 30 fps, also where the
  // float rounds above the frame's time (21 of these 31 keys).
  TempDir dir;
  std::vector<float> times, values;
  for (int k = 0; k <= 30; ++k) {
    times.push_back(float(k / 30.0));
    values.insert(values.end(), {float(k), 0, 0});
  }
  auto animation = import_ok(one_channel_file(dir, "translation", "STEP", times, values));
  ASSERT_EQ(animation.clips[0].frame_count, 31u);
  for (uint32_t f = 0; f < 31; ++f) EXPECT_EQ(animation.frame_positions(f)[0], float(f)) << "frame " << f;
}

TEST(GltfBaking, CubicSplineTranslationMatchesTheBezierForm) {
  // Property: the glTF Hermite spline equals the Bezier curve with control points
  // v_k, v_k + b_k*dt/3, v_k+1 - a_k+1*dt/3, v_k+1 (evaluated here by de Casteljau).
  TempDir dir;
  const std::vector<float> times{0, 2};
  // Per keyframe: in-tangent, value, out-tangent (VEC3 each).
  const std::vector<float> values{9, 9, 9, 0, 0, 0, 1, -2, 0.5f, -3, 1, 0, 4, 1, -1, 7, 7, 7};
  auto animation = import_ok(one_channel_file(dir, "translation", "CUBICSPLINE", times, values));
  ASSERT_EQ(animation.clips[0].frame_count, 61u);
  const double dt = 2.0;
  for (uint32_t f = 0; f < 61; ++f) {
    const double s = frame_time(f, 61, 2.0) / dt;
    for (int c = 0; c < 3; ++c) {
      double p[4] = {values[3 + c], values[3 + c] + values[6 + c] * dt / 3, values[12 + c] - values[9 + c] * dt / 3, values[12 + c]};
      for (int level = 3; level > 0; --level) {
        for (int i = 0; i < level; ++i) p[i] = p[i] + s * (p[i + 1] - p[i]);
      }
      EXPECT_NEAR(animation.frame_positions(f)[c], p[0], 1e-5) << "frame " << f << " component " << c;
    }
  }
}

// The angle about z that the baked position of vertex 1 = (1,0,0) shows.
double baked_angle_degrees(const SourceAnimation& animation, uint32_t frame) {
  const float* p = animation.frame_positions(frame) + 3;
  EXPECT_NEAR(std::hypot(p[0], p[1]), 1.0, 1e-5);
  return std::atan2(p[1], p[0]) * 180.0 / kPi;
}

double wrap_degrees(double a) { return std::remainder(a, 360.0); }

TEST(GltfBaking, LinearRotationIsSlerpAlongTheShortestArc) {
  // Property: slerp between rotations about one axis turns the angle linearly; the keyframe given
  // as -q (the same rotation) is still reached along the shorter arc.
  TempDir dir;
  std::vector<float> values;
  for (double a : {0.0, 120.0, 240.0}) {
    auto q = z_rotation(a);
    values.insert(values.end(), q.begin(), q.end());
  }
  auto last = z_rotation(300.0);
  for (float& c : last) c = -c;
  values.insert(values.end(), last.begin(), last.end());
  auto animation = import_ok(one_channel_file(dir, "rotation", "LINEAR", {0, 1, 2, 3}, values));
  ASSERT_EQ(animation.clips[0].frame_count, 91u);
  for (uint32_t f = 0; f < 91; ++f) {
    const double t = frame_time(f, 91, 3.0);
    const double expected = t <= 2 ? 120 * t : 240 + 60 * (t - 2);
    EXPECT_NEAR(wrap_degrees(baked_angle_degrees(animation, f) - expected), 0.0, 1e-3) << "frame " << f;
  }
}

TEST(GltfBaking, StepRotationHoldsThePreviousKeyframe) {
  // Property: STEP rotations jump at keyframes.
  TempDir dir;
  std::vector<float> values;
  for (double a : {10.0, 80.0}) {
    auto q = z_rotation(a);
    values.insert(values.end(), q.begin(), q.end());
  }
  auto animation = import_ok(one_channel_file(dir, "rotation", "STEP", {0, 1}, values));
  for (uint32_t f = 0; f < 31; ++f) {
    EXPECT_NEAR(wrap_degrees(baked_angle_degrees(animation, f) - (f < 30 ? 10.0 : 80.0)), 0.0, 1e-3) << "frame " << f;
  }
}

TEST(GltfBaking, CubicSplineRotationIsNormalisedBezierOfTheComponents) {
  // Property: CUBICSPLINE rotations are the spline of the quaternion components, normalised.
  TempDir dir;
  const auto q0 = z_rotation(0), q1 = z_rotation(100);
  const std::vector<float> b0{0, 0, 0.4f, 0}, a1{0, 0, -0.2f, 0.1f};
  std::vector<float> values;
  for (const auto* part : {&a1, &q0, &b0, &a1, &q1, &b0}) values.insert(values.end(), part->begin(), part->end());
  auto animation = import_ok(one_channel_file(dir, "rotation", "CUBICSPLINE", {0, 1}, values));
  for (uint32_t f = 0; f < 31; ++f) {
    const double s = frame_time(f, 31, 1.0);
    double q[4];
    for (int c = 0; c < 4; ++c) {
      double p[4] = {q0[c], q0[c] + b0[c] / 3.0, q1[c] - a1[c] / 3.0, q1[c]};
      for (int level = 3; level > 0; --level) {
        for (int i = 0; i < level; ++i) p[i] = p[i] + s * (p[i + 1] - p[i]);
      }
      q[c] = p[0];
    }
    const double expected = 2 * std::atan2(q[2], q[3]) * 180.0 / kPi;  // a rotation about z whatever the length
    EXPECT_NEAR(wrap_degrees(baked_angle_degrees(animation, f) - expected), 0.0, 1e-3) << "frame " << f;
  }
}

TEST(GltfBaking, FrameCountIncludesTheEndAndTheLastFrameIsAtTheEnd) {
  // Property: 0.75 s at 30 fps gives floor(22.5) + 1 = 23 frames, the last one at 0.75 s (not 22/30).
  TempDir dir;
  auto animation = import_ok(one_channel_file(dir, "translation", "LINEAR", {0, 0.75f}, {0, 0, 0, 7.5f, 0, 0}));
  ASSERT_EQ(animation.clips[0].frame_count, 23u);
  EXPECT_NEAR(animation.frame_positions(21)[0], 7.5 * (21 / 30.0) / 0.75, 1e-5);
  EXPECT_NEAR(animation.frame_positions(22)[0], 7.5, 1e-6);
  GltfImportOptions options;
  options.frames_per_second = 4;
  auto slow = import_ok(one_channel_file(dir, "translation", "LINEAR", {0, 0.75f}, {0, 0, 0, 7.5f, 0, 0}), options);
  ASSERT_EQ(slow.clips[0].frame_count, 4u);  // 0, 0.25, 0.5, 0.75
  EXPECT_FLOAT_EQ(slow.clips[0].frames_per_second, 4.0f);
  EXPECT_NEAR(slow.frame_positions(1)[0], 2.5, 1e-5);
}

TEST(GltfBaking, HierarchyComposesParentsFirstWithMatrixAndTrs) {
  // Property: world = T(t) S (root) * R (middle) * M (leaf matrix), applied here step by step.
  TempDir dir;
  GltfWriter w;
  const int positions = w.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3");
  const int input = w.floats({0, 1}, "SCALAR");
  const int output = w.floats({0, 0, 0, 0, 10, 0}, "VEC3");
  const auto r = z_rotation(90);
  const std::string rest =
      "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(positions) + "}}]}],"
      "\"nodes\":[{\"scale\":[2,2,2],\"children\":[1]},{\"rotation\":[" + num(r[0]) + "," + num(r[1]) + "," + num(r[2]) + "," +
      num(r[3]) + "],\"children\":[2]},{\"matrix\":[1,0,0,0, 0,1,0,0, 0,0,1,0, 1,0,0.5,1],\"mesh\":0}],"
      "\"scenes\":[{\"nodes\":[0]}],\"animations\":[{\"samplers\":[{\"input\":" + std::to_string(input) +
      ",\"output\":" + std::to_string(output) + "}],\"channels\":[{\"sampler\":0,\"target\":{\"node\":0,\"path\":\"translation\"}}]}]";
  auto animation = import_ok(w.write(dir, rest));
  ASSERT_EQ(animation.clips[0].frame_count, 31u);
  EXPECT_EQ(animation.clips[0].name, "animation 0");
  const double source[3][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  for (uint32_t f = 0; f < 31; ++f) {
    const double t = frame_time(f, 31, 1.0);
    for (int v = 0; v < 3; ++v) {
      double p[3] = {source[v][0] + 1, source[v][1], source[v][2] + 0.5};  // leaf matrix: translate (1, 0, 0.5)
      const double rotated[3] = {-p[1], p[0], p[2]};                        // 90 degrees about z
      const double expected[3] = {2 * rotated[0], 2 * rotated[1] + 10 * t, 2 * rotated[2]};
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(animation.frame_positions(f)[v * 3 + c], expected[c], 1e-5) << f << " " << v;
    }
  }
}

TEST(GltfBaking, VerticesFollowDepthFirstNodeOrderAndStaticFilesGiveOneFrame) {
  // Property: instances appear in depth-first order of the scene, children in array order; a file
  // without animation is one frame of clip "static" with a warning; rigid instances keep their
  // node's transform.
  TempDir dir;
  GltfWriter w;
  std::string meshes;
  for (int m = 0; m < 4; ++m) {
    const int positions = w.floats({float(m), 0, 0, float(m), 1, 0, float(m), 0, 1}, "VEC3");
    meshes += std::string(m ? "," : "") + "{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(positions) + "}}]}";
  }
  // Node 0 (mesh 0) has children [2, 1]; node 2 has mesh 2, node 1 mesh 1; node 3 (mesh 3, moved
  // by 10 in y) is the second scene root.
  const std::string rest = "\"meshes\":[" + meshes +
                           "],\"nodes\":[{\"mesh\":0,\"children\":[2,1]},{\"mesh\":1},{\"mesh\":2},"
                           "{\"mesh\":3,\"translation\":[0,10,0]}],\"scenes\":[{\"nodes\":[0,3]}],\"scene\":0";
  auto animation = import_ok(w.write(dir, rest));
  ASSERT_EQ(animation.vertex_count, 12u);
  ASSERT_EQ(animation.clips.size(), 1u);
  EXPECT_EQ(animation.clips[0].name, "static");
  EXPECT_EQ(animation.clips[0].frame_count, 1u);
  EXPECT_TRUE(std::any_of(animation.warnings.begin(), animation.warnings.end(),
                          [](const std::string& s) { return s.find("no animation") != std::string::npos; }));
  const float expected_x[4] = {0, 2, 1, 3};
  for (int i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(animation.positions[i * 9], expected_x[i]);
  EXPECT_FLOAT_EQ(animation.positions[9 * 3 + 4], 11.0f);  // mesh 3, vertex 1: y = 1 + 10
  EXPECT_EQ(animation.triangles, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11}));
}

TEST(GltfBaking, MirroringNodesKeepTrianglesCounterClockwise) {
  // Property: a triangle facing +z faces +z after baking whatever its node's transform: plain, a
  // mirroring scale, under a parent whose matrix mirrors, or both (no mirror); its normal is the
  // transformed normal (the inverse transpose), not the transformed corners' winding.
  TempDir dir;
  GltfWriter w;
  const int positions = w.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3");
  const std::string rest = "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(positions) +
                           "}}]}],\"nodes\":[{\"mesh\":0},{\"mesh\":0,\"scale\":[-1,1,1]},"
                           "{\"matrix\":[1,0,0,0,0,1,0,0,0,0,-1,0,0,0,0,1],\"children\":[3,4]},{\"mesh\":0},"
                           "{\"mesh\":0,\"scale\":[1,-1,1]}],\"scenes\":[{\"nodes\":[0,1,2]}],\"scene\":0";
  auto animation = import_ok(w.write(dir, rest));
  ASSERT_EQ(animation.triangles.size(), 12u);
  // Expected normal z per instance: identity +z; scale x -1: +z; parent z -1: -z; both: -z.
  const double expected_z[4] = {1, 1, -1, -1};
  for (int i = 0; i < 4; ++i) {
    const float* p = animation.positions.data();
    const uint32_t* t = &animation.triangles[size_t(i) * 3];
    const double ax = p[t[1] * 3] - p[t[0] * 3], ay = p[t[1] * 3 + 1] - p[t[0] * 3 + 1];
    const double bx = p[t[2] * 3] - p[t[0] * 3], by = p[t[2] * 3 + 1] - p[t[0] * 3 + 1];
    EXPECT_EQ(ax * by - ay * bx > 0 ? 1.0 : -1.0, expected_z[i]) << "instance " << i;
  }
}

TEST(GltfBaking, MorphTargetsSparseNormalizedAndNodeWeights) {
  // Property: position = base + sum(weight x delta) with a sparse target (no bufferView: zeros
  // plus the listed values), a normalized SHORT target (16383 -> 16383/32767), node weights
  // overriding the mesh's default weights, and animated weights overriding both.
  TempDir dir;
  GltfWriter w;
  const int positions = w.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3");
  const int sparse_indices = w.view({1, 0, 2, 0});  // UNSIGNED_SHORT 1, 2
  std::vector<float> sparse_values{0, 2, 0, 0, 0, 4};
  std::vector<uint8_t> value_bytes(sparse_values.size() * 4);
  std::memcpy(value_bytes.data(), sparse_values.data(), value_bytes.size());
  const int sparse_view = w.view(value_bytes);
  const int sparse = w.accessor_json("{\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"sparse\":{\"count\":2,"
                                     "\"indices\":{\"bufferView\":" + std::to_string(sparse_indices) +
                                     ",\"componentType\":5123},\"values\":{\"bufferView\":" + std::to_string(sparse_view) + "}}}");
  const int normalized = w.i16_normalized({16383, 0, 0, 0, 0, 0, 0, 0, -32768}, "VEC3");
  const int input = w.floats({0, 1}, "SCALAR");
  const int output = w.floats({1, 0, 0, 1}, "SCALAR");  // weights (1, 0) then (0, 1)
  const std::string mesh = "{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(positions) +
                           "},\"targets\":[{\"POSITION\":" + std::to_string(sparse) + "},{\"POSITION\":" + std::to_string(normalized) +
                           "}]}],\"weights\":[0.5,0.25]}";
  const std::string rest = "\"meshes\":[" + mesh + "],\"nodes\":[{\"mesh\":0},{\"mesh\":0,\"weights\":[0,1]},{\"mesh\":0}],"
                           "\"scenes\":[{\"nodes\":[0,1,2]}],\"animations\":[{\"samplers\":[{\"input\":" + std::to_string(input) +
                           ",\"output\":" + std::to_string(output) + "}],\"channels\":[{\"sampler\":0,\"target\":{\"node\":2,\"path\":\"weights\"}}]}]";
  auto animation = import_ok(w.write(dir, rest));
  ASSERT_EQ(animation.vertex_count, 9u);
  const double n = 16383.0 / 32767.0;
  const double base[3][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const double sparse_delta[3][3] = {{0, 0, 0}, {0, 2, 0}, {0, 0, 4}};
  const double normalized_delta[3][3] = {{n, 0, 0}, {0, 0, 0}, {0, 0, -1}};
  for (uint32_t f = 0; f < animation.clips[0].frame_count; ++f) {
    const double t = frame_time(f, 31, 1.0);
    const double weights[3][2] = {{0.5, 0.25}, {0, 1}, {1 - t, t}};
    for (int instance = 0; instance < 3; ++instance) {
      for (int v = 0; v < 3; ++v) {
        for (int c = 0; c < 3; ++c) {
          const double expected = base[v][c] + weights[instance][0] * sparse_delta[v][c] + weights[instance][1] * normalized_delta[v][c];
          EXPECT_NEAR(animation.frame_positions(f)[(instance * 3 + v) * 3 + c], expected, 1e-5) << f << " " << instance << " " << v;
        }
      }
    }
  }
}

TEST(GltfBaking, SkinUsesEveryWeightSetNormalisedAndIgnoresTheMeshNode) {
  // Property: skinned position = sum(w x world(joint) x inverseBind x p) with the weights of
  // JOINTS_0/WEIGHTS_0 and JOINTS_1/WEIGHTS_1 normalised to sum 1; the skinned node's own
  // translation (100, 0, 0) has no effect.
  TempDir dir;
  GltfWriter w;
  const int positions = w.floats({0, 0, 0, 0, 1, 0, 0, 2, 0}, "VEC3");
  const int joints0 = w.u16({0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0}, "VEC4");
  const int weights0 = w.floats({1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0, 0}, "VEC4");
  const int joints1 = w.u16({0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0}, "VEC4");
  const int weights1 = w.floats({0, 0, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0}, "VEC4");
  const int inverse_bind = w.floats({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1,  //
                                     1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1, 0, 1},
                                    "MAT4");
  const int input = w.floats({0, 1}, "SCALAR");
  const int output = w.floats({0, 1, 0, 5, 1, 0}, "VEC3");
  const std::string rest =
      "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(positions) + ",\"JOINTS_0\":" +
      std::to_string(joints0) + ",\"WEIGHTS_0\":" + std::to_string(weights0) + ",\"JOINTS_1\":" + std::to_string(joints1) +
      ",\"WEIGHTS_1\":" + std::to_string(weights1) + "}}]}],"
      "\"skins\":[{\"joints\":[1,2],\"inverseBindMatrices\":" + std::to_string(inverse_bind) + "}],"
      "\"nodes\":[{\"mesh\":0,\"skin\":0,\"translation\":[100,0,0]},{\"children\":[2]},{\"translation\":[0,1,0]}],"
      "\"scenes\":[{\"nodes\":[0,1]}],\"animations\":[{\"samplers\":[{\"input\":" + std::to_string(input) + ",\"output\":" +
      std::to_string(output) + "}],\"channels\":[{\"sampler\":0,\"target\":{\"node\":2,\"path\":\"translation\"}}]}]";
  auto animation = import_ok(w.write(dir, rest));
  ASSERT_EQ(animation.vertex_count, 3u);
  for (uint32_t f = 0; f < 31; ++f) {
    const double t = frame_time(f, 31, 1.0);
    const double expected[3][3] = {{0, 0, 0}, {5 * t, 1, 0}, {0.75 * 5 * t, 2, 0}};
    for (int v = 0; v < 3; ++v) {
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(animation.frame_positions(f)[v * 3 + c], expected[v][c], 1e-5) << f << " " << v;
    }
  }
}

TEST(GltfBaking, StripsAndFansBecomeListsWithOrientationKeptAndPointsAreSkipped) {
  // Property: strip triangle i is {v_i, v_i+1+i%2, v_i+2-i%2}, fan triangle i is {v_i+1, v_i+2, v_0}
  // (glTF 2.0 section 3.7.2.1); points and lines are skipped with a warning; primitives without
  // indices use 0..n-1.
  TempDir dir;
  GltfWriter w;
  const int positions = w.floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 2, 0, 0}, "VEC3");
  const int strip_indices = w.u16({0, 1, 2, 3, 4}, "SCALAR");
  const int fan_indices = w.u32({4, 0, 1, 2}, "SCALAR");
  const std::string p = std::to_string(positions);
  const std::string rest = "\"meshes\":[{\"primitives\":["
                           "{\"attributes\":{\"POSITION\":" + p + "},\"mode\":5,\"indices\":" + std::to_string(strip_indices) + "},"
                           "{\"attributes\":{\"POSITION\":" + p + "},\"mode\":0},"
                           "{\"attributes\":{\"POSITION\":" + p + "},\"mode\":1},"
                           "{\"attributes\":{\"POSITION\":" + p + "},\"mode\":6,\"indices\":" + std::to_string(fan_indices) + "},"
                           "{\"attributes\":{\"POSITION\":" + p + "},\"mode\":5}]}],"
                           "\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}]";
  auto animation = import_ok(w.write(dir, rest));
  ASSERT_EQ(animation.vertex_count, 15u);  // three triangle primitives of 5 vertices
  const std::vector<uint32_t> expected{0, 1, 2, 1, 3, 2, 2, 3, 4,          // strip
                                       5 + 0, 5 + 1, 5 + 4, 5 + 1, 5 + 2, 5 + 4,  // fan around vertex 4
                                       10, 11, 12, 11, 13, 12, 12, 13, 14};       // strip, implicit indices
  EXPECT_EQ(animation.triangles, expected);
  const auto skipped = std::count_if(animation.warnings.begin(), animation.warnings.end(),
                                     [](const std::string& s) { return s.find("skipped") != std::string::npos; });
  EXPECT_EQ(skipped, 2);
}

std::string base64(const std::vector<uint8_t>& bytes) {
  static const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t chunk = uint32_t(bytes[i]) << 16;
    if (i + 1 < bytes.size()) chunk |= uint32_t(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) chunk |= bytes[i + 2];
    out += alphabet[(chunk >> 18) & 63];
    out += alphabet[(chunk >> 12) & 63];
    out += i + 1 < bytes.size() ? alphabet[(chunk >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? alphabet[chunk & 63] : '=';
  }
  return out;
}

TEST(GltfBaking, MaterialsTexcoordsAndEncodedImagesFromEverySource) {
  // Property: per-triangle material indices; base colour factors; images kept byte for byte from a
  // bufferView, a data URI and an external file; TEXCOORD_0 per vertex; a default material is
  // appended for a primitive without one.
  TempDir dir;
  GltfWriter w;
  const std::vector<uint8_t> png{0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A, 1, 2, 3, 4, 5};
  const std::vector<uint8_t> jpeg{0xFF, 0xD8, 0xFF, 0xE0, 9, 8, 7};
  const std::vector<uint8_t> external{0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A, 42};
  test::write_bytes(dir.file("tex.png"), external);
  const int positions = w.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3");
  const int uv = w.floats({0.25f, 0.5f, 1, 0, 0, 1}, "VEC2");
  const int png_view = w.view(png);
  std::string primitives;
  for (int m : {0, 1, -1, 2}) {
    primitives += std::string(primitives.empty() ? "" : ",") + "{\"attributes\":{\"POSITION\":" + std::to_string(positions) +
                  ",\"TEXCOORD_0\":" + std::to_string(uv) + "}" + (m >= 0 ? ",\"material\":" + std::to_string(m) : "") + "}";
  }
  const std::string rest =
      "\"meshes\":[{\"primitives\":[" + primitives + "]}],\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}],"
      "\"materials\":[{\"name\":\"red\",\"pbrMetallicRoughness\":{\"baseColorFactor\":[1,0.5,0.25,0.75],\"baseColorTexture\":{\"index\":0}}},"
      "{\"pbrMetallicRoughness\":{\"baseColorTexture\":{\"index\":1}}},{\"pbrMetallicRoughness\":{\"baseColorTexture\":{\"index\":2}}}],"
      "\"textures\":[{\"source\":0},{\"source\":1},{\"source\":2}],"
      "\"images\":[{\"bufferView\":" + std::to_string(png_view) + ",\"mimeType\":\"image/png\"},"
      "{\"uri\":\"data:image/jpeg;base64," + base64(jpeg) + "\"},{\"uri\":\"tex.png\"}]";
  auto animation = import_ok(w.write(dir, rest));
  ASSERT_EQ(animation.vertex_count, 12u);
  EXPECT_EQ(animation.triangle_material, (std::vector<uint32_t>{0, 1, 3, 2}));
  ASSERT_EQ(animation.materials.size(), 4u);
  EXPECT_EQ(animation.materials[0].name, "red");
  EXPECT_EQ(animation.materials[0].base_color_factor, (std::array<float, 4>{1, 0.5f, 0.25f, 0.75f}));
  EXPECT_EQ(animation.materials[3].name, "default");
  EXPECT_EQ(animation.materials[3].base_color_image, -1);
  ASSERT_EQ(animation.images.size(), 3u);
  EXPECT_EQ(animation.images[size_t(animation.materials[0].base_color_image)].encoded, png);
  EXPECT_EQ(animation.images[size_t(animation.materials[1].base_color_image)].encoded, jpeg);
  EXPECT_EQ(animation.images[size_t(animation.materials[1].base_color_image)].mime_type, "image/jpeg");
  EXPECT_EQ(animation.images[size_t(animation.materials[2].base_color_image)].encoded, external);
  EXPECT_EQ(animation.images[size_t(animation.materials[2].base_color_image)].mime_type, "image/png");
  ASSERT_EQ(animation.texcoords.size(), 24u);
  for (int p = 0; p < 4; ++p) {
    EXPECT_FLOAT_EQ(animation.texcoords[p * 6 + 0], 0.25f);
    EXPECT_FLOAT_EQ(animation.texcoords[p * 6 + 1], 0.5f);
    EXPECT_FLOAT_EQ(animation.texcoords[p * 6 + 5], 1.0f);
  }
}

TEST(GltfBaking, ClipNamesPickClipsAndGlbGivesTheSameResult) {
  // Property: clip_names selects animations in the order named; a GLB holding the same JSON and
  // buffer bakes the same positions as the .gltf.
  TempDir dir;
  GltfWriter w;
  const int positions = w.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3");
  const int input = w.floats({0, 1}, "SCALAR");
  const int up = w.floats({0, 0, 0, 0, 1, 0}, "VEC3");
  const int down = w.floats({0, 0, 0, 0, -2, 0}, "VEC3");
  auto animation_json = [&](const char* name, int output) {
    return "{\"name\":\"" + std::string(name) + "\",\"samplers\":[{\"input\":" + std::to_string(input) + ",\"output\":" +
           std::to_string(output) + "}],\"channels\":[{\"sampler\":0,\"target\":{\"node\":0,\"path\":\"translation\"}}]}";
  };
  const std::string rest = "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(positions) +
                           "}}]}],\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}],\"animations\":[" + animation_json("Up", up) +
                           "," + animation_json("Down", down) + "]";
  const std::string gltf = w.write(dir, rest);
  auto both = import_ok(gltf);
  ASSERT_EQ(both.clips.size(), 2u);
  EXPECT_EQ(both.clips[0].name, "Up");
  EXPECT_EQ(both.total_frames(), 62u);
  GltfImportOptions options;
  options.clip_names = {"Down"};
  auto down_only = import_ok(gltf, options);
  ASSERT_EQ(down_only.clips.size(), 1u);
  EXPECT_EQ(down_only.clips[0].name, "Down");
  EXPECT_NEAR(down_only.frame_positions(30)[1], -2.0, 1e-6);

  test::write_bytes(dir.file("same.glb"), w.glb(rest));
  auto binary = import_ok(dir.file("same.glb"));
  EXPECT_EQ(binary.positions, both.positions);
  EXPECT_EQ(binary.triangles, both.triangles);
}

}  // namespace
}  // namespace coddyac::cooker
