#include "connectivity/manifold_cut.h"

#include <algorithm>
#include <numeric>

namespace coddyac::cooker::connectivity {
namespace {

constexpr uint32_t kNone = 0xFFFFFFFFu;

uint32_t next_corner(uint32_t c) { return c % 3 == 2 ? c - 2 : c + 1; }
uint32_t prev_corner(uint32_t c) { return c % 3 == 0 ? c + 2 : c - 1; }

// Pairs each half-edge a->b with one b->a (first with first in corner order). Half-edges are
// bucketed by their smaller vertex (counting sort, which keeps corner order), each as a key
// (other end, direction, corner), then sorted inside the small buckets.
void pair_half_edges(const std::vector<uint32_t>& vertex, uint32_t vertex_count, std::vector<uint32_t>& opposite) {
  const uint32_t corners = uint32_t(vertex.size());
  // The half-edge of corner c runs from vertex(next(c)) to vertex(prev(c)).
  std::vector<uint32_t> bucket_start(size_t(vertex_count) + 1, 0);
  for (uint32_t t = 0; t < corners; t += 3) {
    const uint32_t v0 = vertex[t], v1 = vertex[t + 1], v2 = vertex[t + 2];
    ++bucket_start[std::min(v1, v2) + 1];
    ++bucket_start[std::min(v2, v0) + 1];
    ++bucket_start[std::min(v0, v1) + 1];
  }
  std::partial_sum(bucket_start.begin(), bucket_start.end(), bucket_start.begin());
  std::vector<uint32_t> cursor(bucket_start.begin(), bucket_start.end() - 1);
  std::vector<uint64_t> keys(corners);
  auto place = [&](uint32_t c, uint32_t from, uint32_t to) {
    const uint32_t low = std::min(from, to), high = std::max(from, to);
    keys[cursor[low]++] = (uint64_t(high) << 1 | uint64_t(from > to ? 1 : 0)) << 32 | c;
  };
  for (uint32_t t = 0; t < corners; t += 3) {
    const uint32_t v0 = vertex[t], v1 = vertex[t + 1], v2 = vertex[t + 2];
    place(t, v1, v2);
    place(t + 1, v2, v0);
    place(t + 2, v0, v1);
  }
  // Within a bucket: by other end, forward (from the smaller vertex) first, then corner order.
  for (uint32_t v = 0; v < vertex_count; ++v) {
    uint64_t* begin = keys.data() + bucket_start[v];
    uint64_t* end = keys.data() + bucket_start[v + 1];
    if (end - begin < 2) continue;
    if (end - begin <= 16) {
      // Small bucket (in corner order already): each forward half-edge takes the first unmatched
      // backward one with the same other end, the same pairing as the sorted groups below.
      for (uint64_t* f = begin; f < end; ++f) {
        if ((*f >> 32) & 1) continue;
        for (uint64_t* b = begin; b < end; ++b) {
          if ((*b >> 33) != (*f >> 33) || !((*b >> 32) & 1) || opposite[uint32_t(*b)] != kNone) continue;
          opposite[uint32_t(*f)] = uint32_t(*b);
          opposite[uint32_t(*b)] = uint32_t(*f);
          break;
        }
      }
      continue;
    }
    std::sort(begin, end);
    uint64_t* i = begin;
    while (i < end) {
      const uint64_t other = *i >> 33;
      uint64_t* forward_end = i;
      while (forward_end < end && *forward_end >> 33 == other && !((*forward_end >> 32) & 1)) ++forward_end;
      uint64_t* group_end = forward_end;
      while (group_end < end && *group_end >> 33 == other) ++group_end;
      const ptrdiff_t matched = std::min(forward_end - i, group_end - forward_end);
      for (ptrdiff_t k = 0; k < matched; ++k) {
        const uint32_t c = uint32_t(i[k]);
        const uint32_t d = uint32_t(forward_end[k]);
        opposite[c] = d;
        opposite[d] = c;
      }
      i = group_end;
    }
  }
}

}  // namespace

ClosedMesh build_closed_mesh(std::span<const uint32_t> triangles, uint32_t vertex_count) {
  ClosedMesh mesh;
  std::vector<uint32_t> input_of_corner;
  input_of_corner.reserve(triangles.size());
  for (size_t i = 0; i + 2 < triangles.size(); i += 3) {
    const uint32_t a = triangles[i], b = triangles[i + 1], c = triangles[i + 2];
    std::vector<uint32_t>& target = (a == b || b == c || a == c) ? mesh.degenerate : input_of_corner;
    target.push_back(a);
    target.push_back(b);
    target.push_back(c);
  }
  const uint32_t real_corners = uint32_t(input_of_corner.size());
  mesh.real_triangle_count = real_corners / 3;

  std::vector<uint32_t> opposite(real_corners, kNone);
  pair_half_edges(input_of_corner, vertex_count, opposite);

  // Manifold vertices: the corners of one input vertex linked across paired edges, found by
  // walking around the vertex (swing) from each corner not numbered yet, both ways when the walk
  // meets a free edge. Numbered in order of their smallest corner.
  mesh.corner_vertex.assign(real_corners, kNone);
  std::vector<uint8_t> input_used(vertex_count, 0);
  uint32_t distinct_inputs = 0;
  for (uint32_t c = 0; c < real_corners; ++c) {
    if (mesh.corner_vertex[c] != kNone) continue;
    const uint32_t id = uint32_t(mesh.vertex_input.size());
    mesh.vertex_input.push_back(input_of_corner[c]);
    if (!input_used[input_of_corner[c]]) {
      input_used[input_of_corner[c]] = 1;
      ++distinct_inputs;
    }
    mesh.corner_vertex[c] = id;
    // One way: across the edge opposite next(x) to the corner after its partner.
    uint32_t x = c;
    bool closed = false;
    for (;;) {
      const uint32_t across = opposite[next_corner(x)];
      if (across == kNone) break;
      x = next_corner(across);
      if (x == c) {
        closed = true;
        break;
      }
      mesh.corner_vertex[x] = id;
    }
    if (closed) continue;
    // The other way: across the edge opposite prev(x) to the corner before its partner.
    x = c;
    for (;;) {
      const uint32_t across = opposite[prev_corner(x)];
      if (across == kNone) break;
      x = prev_corner(across);
      mesh.corner_vertex[x] = id;
    }
  }
  mesh.cut_vertices = uint32_t(mesh.vertex_input.size()) - distinct_inputs;

  // Boundary loops: each boundary manifold vertex starts exactly one free half-edge.
  std::vector<uint32_t> free_leaving(mesh.vertex_input.size(), kNone);
  uint32_t free_count = 0;
  for (uint32_t c = 0; c < real_corners; ++c) {
    if (opposite[c] == kNone) {
      free_leaving[mesh.corner_vertex[next_corner(c)]] = c;
      ++free_count;
    }
  }
  mesh.triangle_count = mesh.real_triangle_count;
  mesh.corner_vertex.reserve(size_t(real_corners) + size_t(free_count) * 3);
  opposite.reserve(size_t(real_corners) + size_t(free_count) * 3);
  std::vector<uint8_t> in_loop(real_corners, 0);
  std::vector<uint32_t> loop;
  for (uint32_t start = 0; start < real_corners; ++start) {
    if (opposite[start] != kNone || in_loop[start]) continue;
    loop.clear();
    uint32_t e = start;
    do {
      in_loop[e] = 1;
      loop.push_back(e);
      e = free_leaving[mesh.corner_vertex[prev_corner(e)]];
    } while (e != start);
    // Fan of the loop's edges a_i -> b_i around dummy d: triangle (b_i, a_i, d).
    const uint32_t dummy = uint32_t(mesh.vertex_input.size());
    mesh.vertex_input.push_back(kHoleVertex);
    ++mesh.holes;
    const uint32_t first_triangle = mesh.triangle_count;
    const uint32_t k = uint32_t(loop.size());
    for (uint32_t i = 0; i < k; ++i) {
      const uint32_t edge = loop[i];
      const uint32_t t = mesh.triangle_count++;
      mesh.corner_vertex.push_back(mesh.corner_vertex[prev_corner(edge)]);
      mesh.corner_vertex.push_back(mesh.corner_vertex[next_corner(edge)]);
      mesh.corner_vertex.push_back(dummy);
      const uint32_t next_t = first_triangle + (i + 1) % k;
      opposite.push_back(kNone);  // corner 0: set by the previous fan triangle
      opposite.push_back(3 * next_t);
      opposite.push_back(edge);
      opposite[edge] = 3 * t + 2;
    }
    for (uint32_t i = 0; i < k; ++i) {
      const uint32_t t = first_triangle + i;
      const uint32_t next_t = first_triangle + (i + 1) % k;
      opposite[3 * next_t] = 3 * t + 1;
    }
  }
  mesh.opposite = std::move(opposite);
  return mesh;
}

}  // namespace coddyac::cooker::connectivity
