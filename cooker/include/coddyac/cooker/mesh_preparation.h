// Mesh preparation: the vertex spaces of docs/design.md from a SourceAnimation.
//   source vertex -> render vertex: same position in every frame and same texture coordinate
//   render vertex -> (welded) vertex: same position in every frame (texture coordinates ignored)
// Both maps number their targets by first appearance (render ids in source order, vertex ids in
// render order), which is what the .cmp source map and render attribute chunks code compactly.
// Equality is exact (bitwise, with -0 == +0): welding never moves a vertex.
#pragma once

#include <coddyac/cooker/source_animation.h>
#include <coddyac/result.h>

#include <cstdint>
#include <vector>

namespace coddyac::cooker {

struct PreparedMesh {
  uint32_t vertex_count = 0;                 // welded
  std::vector<uint32_t> source_to_render;    // per source vertex
  std::vector<uint32_t> render_to_vertex;    // per render vertex
  std::vector<uint32_t> render_source;       // per render vertex: a source vertex it stands for
  std::vector<uint32_t> vertex_source;       // per welded vertex: a source vertex it stands for
  std::vector<float> texcoords;              // 2 per render vertex, or empty
  std::vector<uint32_t> triangles;           // the source triangles over welded vertices
  std::vector<uint32_t> render_triangles;    // the source triangles over render vertices

  uint32_t render_vertex_count() const { return uint32_t(render_to_vertex.size()); }
};

// Fails on an animation that breaks SourceAnimation's contract (sizes, indices out of range,
// non-finite positions or texture coordinates), naming the problem.
Result<PreparedMesh> prepare_mesh(const SourceAnimation& animation);

// The positions of `frame_count` frames from `first_frame` (global frame index), welded:
// frame_count x vertex_count x 3 floats.
std::vector<float> welded_frames(const SourceAnimation& animation, const PreparedMesh& mesh, uint32_t first_frame,
                                 uint32_t frame_count);

}  // namespace coddyac::cooker
