#include "vulkan/normal_adjacency.h"

namespace coddyac::vk {

VertexTriangleAdjacency build_vertex_triangle_adjacency(std::span<const uint32_t> triangles, uint32_t vertex_count) {
  VertexTriangleAdjacency out;
  out.offsets.assign(size_t(vertex_count) + 1, 0);
  const size_t triangle_count = triangles.size() / 3;
  auto distinct_corner = [&](size_t t, int c) {
    const uint32_t* tri = &triangles[3 * t];
    return (c < 1 || tri[c] != tri[0]) && (c < 2 || tri[c] != tri[1]);
  };
  // Counting pass, prefix sum, then a filling pass (triangle ids come out ascending).
  for (size_t t = 0; t < triangle_count; ++t)
    for (int c = 0; c < 3; ++c)
      if (distinct_corner(t, c)) ++out.offsets[triangles[3 * t + c] + 1];
  for (uint32_t v = 0; v < vertex_count; ++v) out.offsets[v + 1] += out.offsets[v];
  out.triangles.resize(out.offsets[vertex_count]);
  std::vector<uint32_t> cursor(out.offsets.begin(), out.offsets.end() - 1);
  for (size_t t = 0; t < triangle_count; ++t)
    for (int c = 0; c < 3; ++c)
      if (distinct_corner(t, c)) out.triangles[cursor[triangles[3 * t + c]]++] = uint32_t(t);
  return out;
}

}  // namespace coddyac::vk
