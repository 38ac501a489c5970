// Small generated animated meshes: seeds for the fuzzers and inputs for the reliability tests.
// Each is a few hundred bytes once cooked, so byte-by-byte walks over them stay fast under ASan.
#pragma once

#include <coddyac/cooker/source_animation.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace coddyac::fuzz {

// A side x side grid waving over `frames` frames: one clip "wave".
inline cooker::SourceAnimation waving_grid(uint32_t side, uint32_t frames, float fps = 30.0f) {
  cooker::SourceAnimation a;
  a.vertex_count = side * side;
  for (uint32_t y = 0; y + 1 < side; ++y) {
    for (uint32_t x = 0; x + 1 < side; ++x) {
      const uint32_t v = y * side + x;
      a.triangles.insert(a.triangles.end(), {v, v + 1, v + side, v + 1, v + side + 1, v + side});
    }
  }
  a.clips.push_back(cooker::SourceClip{"wave", fps, frames});
  for (uint32_t f = 0; f < frames; ++f) {
    for (uint32_t y = 0; y < side; ++y) {
      for (uint32_t x = 0; x < side; ++x) {
        const float phase = 0.7f * float(x) + 0.4f * float(y) + 0.3f * float(f);
        a.positions.insert(a.positions.end(), {float(x), float(y), 0.25f * std::sin(phase)});
      }
    }
  }
  return a;
}

// A textured, two-material strip with a UV seam (source vertex 6 has vertex 2's position but its
// own texture coordinate), an isolated vertex, an embedded "image" and two clips.
inline cooker::SourceAnimation textured_strip() {
  cooker::SourceAnimation a;
  a.vertex_count = 8;
  // 0 1 2 / 3 4 5; triangle (1 6 4) uses the seam copy of 2 instead of... a fan over the strip.
  a.triangles = {0, 1, 3, 1, 4, 3, 1, 6, 4, 2, 5, 4};
  a.clips.push_back(cooker::SourceClip{"bend", 24.0f, 5});
  a.clips.push_back(cooker::SourceClip{"twist", 30.0f, 3});
  const float base[6][2] = {{0, 0}, {1, 0}, {2, 0}, {0, 1}, {1, 1}, {2, 1}};
  for (uint32_t f = 0; f < a.total_frames(); ++f) {
    const float t = 0.2f * float(f);
    for (int v = 0; v < 6; ++v) {
      a.positions.insert(a.positions.end(), {base[v][0], base[v][1], t * base[v][0] * base[v][1]});
    }
    a.positions.insert(a.positions.end(), {base[2][0], base[2][1], t * base[2][0] * base[2][1]});  // seam copy
    a.positions.insert(a.positions.end(), {5.0f, 5.0f, t});                                            // isolated
  }
  for (int v = 0; v < 6; ++v) a.texcoords.insert(a.texcoords.end(), {base[v][0] * 0.5f, base[v][1]});
  a.texcoords.insert(a.texcoords.end(), {0.9f, 0.1f, 0.0f, 0.0f});
  a.triangle_material = {0, 0, 1, 1};
  a.materials.push_back(cooker::SourceMaterial{"skin", {1, 0.8f, 0.7f, 1}, 0});
  a.materials.push_back(cooker::SourceMaterial{"cloth", {0.2f, 0.3f, 1, 1}, -1});
  a.images.push_back(cooker::SourceImage{"skin.png", "image/png", {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n', 0, 0}});
  return a;
}

}  // namespace coddyac::fuzz
