// coddyac_fuzz_corpus OUT_DIR [ASSETS_DIR]: rebuilds the fuzzers' seed corpora (see README.md).
// Writes OUT_DIR/<target>/<name> for the targets asset, connectivity, geometry and gltf, from
// generated meshes and, where ASSETS_DIR (the shared assets) is given, the smallest CC0 glTF
// samples cooked to .cmp. Deterministic: the same sources give the same bytes.
#include <coddyac/connectivity.h>
#include <coddyac/cooker/connectivity_encoder.h>
#include <coddyac/cooker/cook.h>
#include <coddyac/cooker/geometry_encoder.h>
#include <coddyac/cooker/gltf_import.h>

#include "fuzz_support.h"
#include "geometry/geometry_format.h"
#include "gltf/gltf_writer.h"
#include "seed_meshes.h"

#include <cmath>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

using namespace coddyac;
namespace fs = std::filesystem;

fs::path g_out;
int g_failures = 0;

void write_seed(const std::string& target, const std::string& name, const std::vector<uint8_t>& bytes) {
  fs::create_directories(g_out / target);
  std::ofstream out(g_out / target / name, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  std::printf("%-13s %-28s %6zu bytes\n", target.c_str(), name.c_str(), bytes.size());
}

void fail(const std::string& what, const Error& error) {
  std::fprintf(stderr, "coddyac_fuzz_corpus: %s: %s\n", what.c_str(), error.describe().c_str());
  ++g_failures;
}

// Cooks with explicit, small parameters: seeds must stay small and fast to decode.
void cook_seed(const std::string& name, const cooker::SourceAnimation& animation, uint32_t bases,
               uint32_t segment_frames) {
  cooker::CookOptions options;
  options.explicit_parameters = true;
  options.parameters.basis_count = bases;
  options.parameters.coefficient_step = 1.0 / 256;
  options.parameters.basis_step = 1.0 / 256;
  options.segment_frames = segment_frames;
  auto cooked = cooker::cook_animation(animation, options);
  if (!cooked) return fail("cooking " + name, cooked.error());
  write_seed("asset", name, cooked->bytes);
}

void connectivity_seed(const std::string& name, const std::vector<uint32_t>& triangles, uint32_t vertex_count) {
  auto bytes = cooker::encode_connectivity(triangles, vertex_count);
  if (!bytes) return fail("connectivity " + name, bytes.error());
  write_seed("connectivity", name, *bytes);
}

void connectivity_seeds() {
  const fuzz::FuzzMesh grid = fuzz::geometry_fuzz_mesh();
  connectivity_seed("grid4x4_isolated", grid.triangles, grid.vertex_count);
  connectivity_seed("single_triangle", {0, 1, 2}, 3);
  connectivity_seed("isolated_only", {}, 5);
  // Three triangles on one edge, a flipped neighbour and a duplicate: non-manifold cuts.
  connectivity_seed("non_manifold", {0, 1, 2, 1, 0, 3, 0, 1, 4, 2, 1, 5, 1, 2, 5, 1, 2, 5}, 6);
  // A closed tetrahedron and a separate quad: two components, no boundary on the first.
  connectivity_seed("tetra_and_quad", {0, 1, 2, 0, 3, 1, 1, 3, 2, 2, 3, 0, 4, 5, 6, 5, 7, 6}, 8);
  // A 4 x 4 torus: a handle (S operations with offsets).
  std::vector<uint32_t> torus;
  constexpr uint32_t n = 4;
  for (uint32_t i = 0; i < n; ++i) {
    for (uint32_t j = 0; j < n; ++j) {
      const uint32_t a = i * n + j, b = i * n + (j + 1) % n, c = ((i + 1) % n) * n + j, d = ((i + 1) % n) * n + (j + 1) % n;
      torus.insert(torus.end(), {a, b, c, b, d, c});
    }
  }
  connectivity_seed("torus4x4", torus, n * n);
  // A grid with a hole (the middle cell removed).
  std::vector<uint32_t> holed;
  for (uint32_t y = 0; y < 3; ++y) {
    for (uint32_t x = 0; x < 3; ++x) {
      if (x == 1 && y == 1) continue;
      const uint32_t v = y * 4 + x;
      holed.insert(holed.end(), {v, v + 1, v + 4, v + 1, v + 5, v + 4});
    }
  }
  connectivity_seed("grid_with_hole", holed, 16);
}

void geometry_seeds() {
  const fuzz::FuzzMesh mesh = fuzz::geometry_fuzz_mesh();
  auto bytes = cooker::encode_connectivity(mesh.triangles, mesh.vertex_count);
  if (!bytes) return fail("fuzz mesh connectivity", bytes.error());
  auto connectivity = decode_connectivity(*bytes);
  if (!connectivity) return fail("fuzz mesh connectivity", connectivity.error());
  struct Case {
    const char* name;
    uint32_t frames, bases;
    double step;
  };
  for (const Case& c : {Case{"k1_f1", 1, 1, 1.0 / 64}, Case{"k2_f6", 6, 2, 1.0 / 256}, Case{"k4_f12", 12, 4, 1.0 / 1024},
                        Case{"k8_f20_fine", 20, 8, 1.0 / 65536}}) {
    std::vector<float> positions;
    for (uint32_t f = 0; f < c.frames; ++f) {
      for (uint32_t v = 0; v < mesh.vertex_count; ++v) {
        const float x = float(v % 4), y = float(v / 4);
        positions.insert(positions.end(), {x + 0.1f * float(f), y, std::sin(0.5f * x + 0.3f * float(f)) * y});
      }
    }
    cooker::SegmentFrames frames{mesh.vertex_count, c.frames, positions};
    cooker::GeometryParams params;
    params.basis_count = c.bases;
    params.coefficient_step = c.step;
    params.basis_step = c.step;
    auto encoded = cooker::encode_geometry(frames, *connectivity, params);
    if (!encoded) {
      fail(std::string("geometry ") + c.name, encoded.error());
      continue;
    }
    write_seed("geometry", c.name, encoded->bytes);
  }
  // The row fit's decoding path: an irregular rest shape (every vertex moved within its cell),
  // coded with the fit.
  std::vector<float> positions;
  const uint32_t frames = 16;
  for (uint32_t f = 0; f < frames; ++f)
    for (uint32_t v = 0; v < mesh.vertex_count; ++v) {
      const float x = float(v % 4) + 0.3f * std::sin(float(v * 7 + 1)), y = float(v / 4) + 0.3f * std::cos(float(v * 5 + 2));
      const float t = 0.2f * float(f);
      positions.insert(positions.end(), {x + 0.2f * std::sin(0.4f * y + t), y + 0.2f * std::cos(0.5f * x - t),
                                         std::sin(0.5f * x + t) * std::cos(0.4f * y - t)});
    }
  cooker::SegmentFrames irregular{mesh.vertex_count, frames, positions};
  cooker::GeometryEncodeOptions with_fit;
  with_fit.row_fit = cooker::RowFit::always;
  auto encoded =
      cooker::encode_geometry(irregular, *connectivity, cooker::GeometryParams{6, 1.0 / 16384, 1.0 / 16384}, with_fit);
  if (!encoded) return fail("geometry k6_f16_row_fit", encoded.error());
  if (encoded->bytes.size() < 7 || encoded->bytes[6] != 1) {
    std::fprintf(stderr, "coddyac_fuzz_corpus: geometry k6_f16_row_fit: coded without the row fit\n");
    ++g_failures;
    return;
  }
  write_seed("geometry", "k6_f16_row_fit", encoded->bytes);
  // The smoothing's decoding path (geometry version 9): the same segment with the smoothing flag
  // and strengths (1/2 and 1/4 by class) put in front of its streams, where the encoder left them out (a
  // mesh this small does not pay for them).
  std::vector<uint8_t> smoothed = encoded->bytes;
  if (!(smoothed[7] & geometry::kSmoothedFlag)) {
    smoothed[7] |= geometry::kSmoothedFlag;
    smoothed.insert(smoothed.begin() + std::ptrdiff_t(geometry::smoothing_offset(6, smoothed[5])), geometry::smoothing_bytes(6), uint8_t(0x48));
  }
  write_seed("geometry", "k6_f16_smoothed", smoothed);
}

// glTF seeds, self-contained (GLB, or .gltf with data URIs) since the fuzzer writes one file.
std::string base64(const std::vector<uint8_t>& bytes) {
  static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string text;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t chunk = uint32_t(bytes[i]) << 16 | (i + 1 < bytes.size() ? uint32_t(bytes[i + 1]) << 8 : 0) |
                           (i + 2 < bytes.size() ? uint32_t(bytes[i + 2]) : 0);
    text += digits[chunk >> 18 & 63];
    text += digits[chunk >> 12 & 63];
    text += i + 1 < bytes.size() ? digits[chunk >> 6 & 63] : '=';
    text += i + 2 < bytes.size() ? digits[chunk & 63] : '=';
  }
  return text;
}

std::vector<uint8_t> text_bytes(const std::string& text) { return std::vector<uint8_t>(text.begin(), text.end()); }

std::string n(int value) { return std::to_string(value); }

void gltf_seeds() {
  using test::GltfWriter;
  {  // An indexed triangle moved by a translation channel.
    GltfWriter w;
    const int positions = w.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3");
    const int indices = w.u16({0, 1, 2}, "SCALAR");
    const int input = w.floats({0, 1}, "SCALAR");
    const int output = w.floats({0, 0, 0, 1, 0, 0}, "VEC3");
    const std::string rest =
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + n(positions) + "},\"indices\":" + n(indices) +
        "}]}],\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}],\"scene\":0,\"animations\":[{\"name\":\"move\","
        "\"samplers\":[{\"input\":" + n(input) + ",\"output\":" + n(output) + "}],\"channels\":[{\"sampler\":0,"
        "\"target\":{\"node\":0,\"path\":\"translation\"}}]}]";
    write_seed("gltf", "translation.glb", w.glb(rest));
    write_seed("gltf", "translation_data_uri.gltf",
               text_bytes(w.json(rest, "data:application/octet-stream;base64," + base64(w.bin()))));
  }
  {  // Morph targets (one sparse) with STEP weights, texture coordinates, a material with an image.
    GltfWriter w;
    const int positions = w.floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}, "VEC3");
    const int uv = w.floats({0, 0, 1, 0, 0, 1, 1, 1}, "VEC2");
    const int indices = w.u32({0, 1, 2, 1, 3, 2}, "SCALAR");
    const int target0 = w.floats({0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 1}, "VEC3");
    const int sparse_indices = w.view({1, 0, 2, 0});
    const float sparse_floats[6] = {0, 2, 0, 0, 0, 4};
    std::vector<uint8_t> sparse_bytes(sizeof(sparse_floats));
    std::memcpy(sparse_bytes.data(), sparse_floats, sizeof(sparse_floats));
    const int sparse_values = w.view(sparse_bytes);
    const int target1 = w.accessor_json("{\"componentType\":5126,\"count\":4,\"type\":\"VEC3\",\"sparse\":{\"count\":2,"
                                        "\"indices\":{\"bufferView\":" + n(sparse_indices) + ",\"componentType\":5123},"
                                        "\"values\":{\"bufferView\":" + n(sparse_values) + "}}}");
    const int input = w.floats({0, 0.5f, 1}, "SCALAR");
    const int output = w.floats({0, 0, 1, 0.5f, 0, 1}, "SCALAR");
    const int png = w.view({0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A, 1, 2});
    const std::string rest =
        "\"meshes\":[{\"weights\":[0,0],\"primitives\":[{\"attributes\":{\"POSITION\":" + n(positions) +
        ",\"TEXCOORD_0\":" + n(uv) + "},\"indices\":" + n(indices) + ",\"material\":0,\"targets\":[{\"POSITION\":" +
        n(target0) + "},{\"POSITION\":" + n(target1) + "}]}]}],\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}],"
        "\"materials\":[{\"name\":\"m\",\"pbrMetallicRoughness\":{\"baseColorFactor\":[1,0.5,0.25,1],"
        "\"baseColorTexture\":{\"index\":0}}}],\"textures\":[{\"source\":0}],\"images\":[{\"bufferView\":" + n(png) +
        ",\"mimeType\":\"image/png\"}],\"animations\":[{\"name\":\"blend\",\"samplers\":[{\"input\":" + n(input) +
        ",\"output\":" + n(output) + ",\"interpolation\":\"STEP\"}],\"channels\":[{\"sampler\":0,\"target\":{\"node\":0,"
        "\"path\":\"weights\"}}]}]";
    write_seed("gltf", "morph_sparse_material.glb", w.glb(rest));
  }
  {  // A skin of two joints in a hierarchy, rotation by cubic spline, a triangle strip.
    GltfWriter w;
    const int positions = w.floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 2, 0}, "VEC3");
    const int joints = w.u16({0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, "VEC4");
    const int weights = w.floats({1, 0, 0, 0, 1, 0, 0, 0, 0.5f, 0.5f, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, "VEC4");
    const int inverse_bind = w.floats({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1,  //
                                       1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1, 0, 1},
                                      "MAT4");
    const int input = w.floats({0, 1}, "SCALAR");
    const int output = w.floats({0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0.7071f, 0.7071f, 0, 0, 0, 0},
                                "VEC4");
    const std::string rest =
        "\"meshes\":[{\"primitives\":[{\"mode\":5,\"attributes\":{\"POSITION\":" + n(positions) + ",\"JOINTS_0\":" +
        n(joints) + ",\"WEIGHTS_0\":" + n(weights) + "}}]}],\"skins\":[{\"joints\":[1,2],\"inverseBindMatrices\":" +
        n(inverse_bind) + "}],\"nodes\":[{\"mesh\":0,\"skin\":0},{\"children\":[2],\"scale\":[1,2,1]},"
        "{\"translation\":[0,1,0]}],\"scenes\":[{\"nodes\":[0,1]}],\"animations\":[{\"name\":\"bend\",\"samplers\":"
        "[{\"input\":" + n(input) + ",\"output\":" + n(output) + ",\"interpolation\":\"CUBICSPLINE\"}],\"channels\":"
        "[{\"sampler\":0,\"target\":{\"node\":2,\"path\":\"rotation\"}}]}]";
    write_seed("gltf", "skin_strip_cubic.glb", w.glb(rest));
  }
  {  // Two mesh instances under matrix and TRS parents, a fan, no animation (one static frame).
    GltfWriter w;
    const int positions = w.floats({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, "VEC3");
    const std::string rest =
        "\"meshes\":[{\"primitives\":[{\"mode\":6,\"attributes\":{\"POSITION\":" + n(positions) + "}}]}],"
        "\"nodes\":[{\"children\":[1,2],\"matrix\":[1,0,0,0,0,1,0,0,0,0,1,0,5,0,0,1]},{\"mesh\":0},"
        "{\"mesh\":0,\"rotation\":[0,0,0.7071,0.7071]}],\"scenes\":[{\"nodes\":[0]}],\"scene\":0";
    write_seed("gltf", "instances_static.gltf",
               text_bytes(w.json(rest, "data:application/octet-stream;base64," + base64(w.bin()))));
  }
}

void asset_seeds(const fs::path& assets) {
  cook_seed("grid5_6frames.cmp", fuzz::waving_grid(5, 6), 3, 0);
  cook_seed("grid4_two_segments.cmp", fuzz::waving_grid(4, 9), 2, 4);
  cook_seed("textured_two_clips.cmp", fuzz::textured_strip(), 2, 0);
  if (assets.empty()) return;
  for (const char* relative : {"gltf-SimpleSkin/glTF/SimpleSkin.gltf", "gltf-AnimatedMorphCube/glTF/AnimatedMorphCube.gltf"}) {
    const fs::path path = assets / relative;
    cooker::GltfImportOptions options;
    options.frames_per_second = 4.0f;  // few frames: small seeds
    auto animation = cooker::import_gltf(path.string(), options);
    if (!animation) {
      fail(path.string(), animation.error());
      continue;
    }
    cook_seed(path.stem().string() + ".cmp", *animation, 3, 8);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: coddyac_fuzz_corpus OUT_DIR [ASSETS_DIR]\n");
    return 2;
  }
  g_out = argv[1];
  asset_seeds(argc == 3 ? fs::path(argv[2]) : fs::path());
  connectivity_seeds();
  geometry_seeds();
  gltf_seeds();
  return g_failures == 0 ? 0 : 1;
}
