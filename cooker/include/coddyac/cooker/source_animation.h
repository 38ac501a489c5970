// What importers produce and the cooker consumes: an animated triangle mesh with fixed
// connectivity, its positions in every frame of every clip, and what is kept for rendering.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace coddyac::cooker {

struct SourceClip {
  std::string name;
  float frames_per_second = 30.0f;
  uint32_t frame_count = 0;
};

struct SourceImage {
  std::string name;               // the glTF image name or URI, for tools and error messages
  std::string mime_type;          // "image/png" or "image/jpeg"
  std::vector<uint8_t> encoded;   // the image file's bytes
};

struct SourceMaterial {
  std::string name;
  std::array<float, 4> base_color_factor{1, 1, 1, 1};
  int32_t base_color_image = -1;  // index into SourceAnimation::images, or -1
};

struct SourceAnimation {
  uint32_t vertex_count = 0;
  std::vector<uint32_t> triangles;  // 3 vertex indices per triangle

  std::vector<SourceClip> clips;    // at least one
  // Positions of every vertex in every frame: clips one after another, each frame
  // vertex_count x 3 floats. Size: total_frames() * vertex_count * 3.
  std::vector<float> positions;

  std::vector<float> texcoords;             // empty, or vertex_count x 2 (TEXCOORD_0)
  std::vector<uint32_t> triangle_material;  // empty (one default material), or one per triangle
  std::vector<SourceMaterial> materials;
  std::vector<SourceImage> images;

  std::vector<std::string> warnings;  // things the importer skipped or assumed, for the user

  uint32_t total_frames() const {
    uint32_t total = 0;
    for (const SourceClip& clip : clips) total += clip.frame_count;
    return total;
  }
  const float* frame_positions(uint32_t global_frame) const {
    return positions.data() + size_t(global_frame) * vertex_count * 3;
  }
};

}  // namespace coddyac::cooker
