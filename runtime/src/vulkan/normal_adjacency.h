// Vertex -> triangle adjacency in compressed sparse row form, for the normal gather on the GPU.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace coddyac::vk {

struct VertexTriangleAdjacency {
  std::vector<uint32_t> offsets;    // vertex_count + 1; triangles of v: [offsets[v], offsets[v+1])
  std::vector<uint32_t> triangles;  // triangle ids, ascending per vertex
};

// Each triangle is listed once per distinct corner vertex (a degenerate triangle with a repeated
// vertex is not counted twice for it). All indices must be < vertex_count (the caller checks).
VertexTriangleAdjacency build_vertex_triangle_adjacency(std::span<const uint32_t> triangles, uint32_t vertex_count);

}  // namespace coddyac::vk
