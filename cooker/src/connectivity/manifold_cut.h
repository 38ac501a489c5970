// Turns any indexed triangle list into a closed, oriented manifold corner table for Edgebreaker.
//
// 1. Triangles with a repeated index are set aside (they cannot be part of a manifold).
// 2. Half-edges are paired with an opposite-direction half-edge of the same undirected edge (first
//    with first, in triangle order); what stays unpaired is boundary. Edges of 3+ triangles,
//    duplicated triangles and neighbours of opposite orientation thereby become boundary.
// 3. The corners of each input vertex are grouped into fans linked by those pairings; each fan is
//    one manifold vertex (a cut copy of the input vertex when there are several: bowties etc.).
// 4. Every boundary loop is closed by a fan of triangles around one new dummy vertex.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace coddyac::cooker::connectivity {

constexpr uint32_t kHoleVertex = 0xFFFFFFFFu;

struct ClosedMesh {
  uint32_t real_triangle_count = 0;    // non-degenerate input triangles, in input order
  uint32_t triangle_count = 0;         // real triangles, then the hole fan triangles
  std::vector<uint32_t> corner_vertex;  // manifold vertex of each corner (3 per triangle)
  std::vector<uint32_t> opposite;       // opposite corner of each corner: a complete involution
  std::vector<uint32_t> vertex_input;   // manifold vertex -> input vertex, kHoleVertex for dummies
  std::vector<uint32_t> degenerate;     // the set-aside triangles, 3 input indices each
  uint32_t holes = 0;
  uint32_t cut_vertices = 0;  // manifold vertices beyond one per input vertex in a real triangle
};

// `triangles` must hold indices < vertex_count (checked by the caller).
ClosedMesh build_closed_mesh(std::span<const uint32_t> triangles, uint32_t vertex_count);

}  // namespace coddyac::cooker::connectivity
