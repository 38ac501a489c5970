// Test support for the connectivity codec: mesh generators, mesh surgery, a tiny OBJ face reader
// and the checks every round trip uses (same oriented triangles under the vertex map, traversal
// order property).
#pragma once

#include <coddyac/connectivity.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

namespace coddyac::test {

struct Mesh {
  uint32_t vertex_count = 0;
  std::vector<uint32_t> triangles;
  uint32_t triangle_count() const { return uint32_t(triangles.size() / 3); }
  void add(uint32_t a, uint32_t b, uint32_t c) { triangles.insert(triangles.end(), {a, b, c}); }
};

// --- generators ---------------------------------------------------------------------------------

// Open (w x h)-quad grid: a disk with one boundary loop.
inline Mesh make_grid(uint32_t w, uint32_t h) {
  Mesh m;
  m.vertex_count = (w + 1) * (h + 1);
  auto id = [&](uint32_t x, uint32_t y) { return y * (w + 1) + x; };
  for (uint32_t y = 0; y < h; ++y) {
    for (uint32_t x = 0; x < w; ++x) {
      m.add(id(x, y), id(x + 1, y), id(x + 1, y + 1));
      m.add(id(x, y), id(x + 1, y + 1), id(x, y + 1));
    }
  }
  return m;
}

// Closed torus of u x v quads (genus 1); u, v >= 3.
inline Mesh make_torus(uint32_t u, uint32_t v) {
  Mesh m;
  m.vertex_count = u * v;
  auto id = [&](uint32_t x, uint32_t y) { return (y % v) * u + (x % u); };
  for (uint32_t y = 0; y < v; ++y) {
    for (uint32_t x = 0; x < u; ++x) {
      m.add(id(x, y), id(x + 1, y), id(x + 1, y + 1));
      m.add(id(x, y), id(x + 1, y + 1), id(x, y + 1));
    }
  }
  return m;
}

// Closed UV sphere (genus 0): `around` >= 3 segments, `rings` >= 2 bands, two poles.
inline Mesh make_sphere(uint32_t around, uint32_t rings) {
  Mesh m;
  const uint32_t inner = rings - 1;  // rings of vertices between the poles
  m.vertex_count = 2 + inner * around;
  const uint32_t north = 0, south = 1;
  auto id = [&](uint32_t ring, uint32_t k) { return 2 + ring * around + (k % around); };
  for (uint32_t k = 0; k < around; ++k) m.add(north, id(0, k + 1), id(0, k));
  for (uint32_t r = 0; r + 1 < inner; ++r) {
    for (uint32_t k = 0; k < around; ++k) {
      m.add(id(r, k), id(r, k + 1), id(r + 1, k + 1));
      m.add(id(r, k), id(r + 1, k + 1), id(r + 1, k));
    }
  }
  for (uint32_t k = 0; k < around; ++k) m.add(south, id(inner - 1, k), id(inner - 1, k + 1));
  return m;
}

// Closed genus-0 surface of 12 n^2 triangles that is not regular: a cube with n x n quads per face,
// each split by a random diagonal, then random edge flips (about `flips_per_edge` tries per edge)
// that keep every valence in [4, 8], so valences spread over 4..8 like a remeshed scan. Vertices
// are numbered face by face, row by row (spatially coherent, like most real meshes).
inline Mesh make_irregular_sphere(uint32_t n, double flips_per_edge, std::mt19937& rng) {
  Mesh m;
  std::vector<uint32_t> id_of(size_t(n + 1) * (n + 1) * (n + 1), 0xFFFFFFFFu);
  auto vertex = [&](uint32_t x, uint32_t y, uint32_t z) {
    uint32_t& id = id_of[(size_t(z) * (n + 1) + y) * (n + 1) + x];
    if (id == 0xFFFFFFFFu) id = m.vertex_count++;
    return id;
  };
  // Each face as a map (u, v) -> cube point, with du x dv pointing outwards.
  auto point = [&](int face, uint32_t u, uint32_t v) {
    switch (face) {
      case 0: return vertex(n, u, v);
      case 1: return vertex(0, v, u);
      case 2: return vertex(v, n, u);
      case 3: return vertex(u, 0, v);
      case 4: return vertex(u, v, n);
      default: return vertex(v, u, 0);
    }
  };
  for (int face = 0; face < 6; ++face) {
    for (uint32_t v = 0; v < n; ++v) {
      for (uint32_t u = 0; u < n; ++u) {
        const uint32_t a = point(face, u, v), b = point(face, u + 1, v), c = point(face, u + 1, v + 1),
                       d = point(face, u, v + 1);
        if (rng() % 2) {
          m.add(a, b, c);
          m.add(a, c, d);
        } else {
          m.add(a, b, d);
          m.add(b, c, d);
        }
      }
    }
  }
  // Random flips over a directed-edge -> triangle map.
  std::unordered_map<uint64_t, uint32_t> triangle_of;
  auto key = [](uint32_t a, uint32_t b) { return uint64_t(a) << 32 | b; };
  std::vector<uint32_t> valence(m.vertex_count, 0);
  for (uint32_t t = 0; t < m.triangle_count(); ++t) {
    for (uint32_t k = 0; k < 3; ++k) {
      triangle_of[key(m.triangles[3 * t + k], m.triangles[3 * t + (k + 1) % 3])] = t;
      ++valence[m.triangles[3 * t + k]];
    }
  }
  const uint64_t tries = uint64_t(flips_per_edge * double(m.triangles.size()) / 2);
  for (uint64_t i = 0; i < tries; ++i) {
    const uint32_t t1 = uint32_t(rng() % m.triangle_count());
    const uint32_t k = uint32_t(rng() % 3);
    uint32_t* p = &m.triangles[3 * t1];
    const uint32_t a = p[k], b = p[(k + 1) % 3], c = p[(k + 2) % 3];
    auto other = triangle_of.find(key(b, a));
    if (other == triangle_of.end()) continue;
    const uint32_t t2 = other->second;
    uint32_t* q = &m.triangles[3 * t2];
    uint32_t d = q[0] + q[1] + q[2] - a - b;
    if (d == c || triangle_of.count(key(c, d)) || valence[a] <= 4 || valence[b] <= 4 || valence[c] >= 8 ||
        valence[d] >= 8) {
      continue;
    }
    // (a,b,c) + (b,a,d) -> (a,d,c) + (d,b,c).
    for (uint32_t j = 0; j < 3; ++j) {
      triangle_of.erase(key(p[j], p[(j + 1) % 3]));
      triangle_of.erase(key(q[j], q[(j + 1) % 3]));
    }
    p[0] = a, p[1] = d, p[2] = c;
    q[0] = d, q[1] = b, q[2] = c;
    for (uint32_t j = 0; j < 3; ++j) {
      triangle_of[key(p[j], p[(j + 1) % 3])] = t1;
      triangle_of[key(q[j], q[(j + 1) % 3])] = t2;
    }
    --valence[a], --valence[b], ++valence[c], ++valence[d];
  }
  return m;
}

// Cuts `count` holes: each removes the triangles within a random number (1..max_radius) of
// vertex rings around a random vertex (neighbouring holes may merge).
inline void cut_patch_holes(Mesh& m, uint32_t count, uint32_t max_radius, std::mt19937& rng) {
  for (uint32_t h = 0; h < count && m.triangle_count() > 0; ++h) {
    std::vector<uint8_t> inside(m.vertex_count, 0);
    inside[m.triangles[3 * (rng() % m.triangle_count())]] = 1;
    const uint32_t radius = 1 + uint32_t(rng() % max_radius);
    std::vector<uint8_t> removed(m.triangle_count(), 0);
    for (uint32_t r = 0; r < radius; ++r) {
      std::vector<uint8_t> grown = inside;
      for (uint32_t t = 0; t < m.triangle_count(); ++t) {
        const uint32_t* v = &m.triangles[3 * t];
        if (inside[v[0]] || inside[v[1]] || inside[v[2]]) {
          removed[t] = 1;
          if (r + 1 < radius) grown[v[0]] = grown[v[1]] = grown[v[2]] = 1;
        }
      }
      inside = std::move(grown);
    }
    std::vector<uint32_t> kept;
    kept.reserve(m.triangles.size());
    for (uint32_t t = 0; t < m.triangle_count(); ++t) {
      if (!removed[t]) kept.insert(kept.end(), m.triangles.begin() + 3 * t, m.triangles.begin() + 3 * t + 3);
    }
    m.triangles = std::move(kept);
  }
}

inline Mesh make_tetrahedron() {
  Mesh m;
  m.vertex_count = 4;
  m.add(0, 1, 2);
  m.add(0, 3, 1);
  m.add(1, 3, 2);
  m.add(2, 3, 0);
  return m;
}

// Appends `b` to `a` as a separate component.
inline void append_mesh(Mesh& a, const Mesh& b) {
  for (uint32_t i : b.triangles) a.triangles.push_back(i + a.vertex_count);
  a.vertex_count += b.vertex_count;
}

// --- surgery ------------------------------------------------------------------------------------

// Removes triangles t1 and t2 (vertex-disjoint, of one oriented closed surface) and joins the two
// holes with a tube of 6 triangles: one more handle.
inline void add_handle(Mesh& m, uint32_t t1, uint32_t t2) {
  const std::array<uint32_t, 3> p = {m.triangles[3 * t1], m.triangles[3 * t1 + 1], m.triangles[3 * t1 + 2]};
  const std::array<uint32_t, 3> q0 = {m.triangles[3 * t2], m.triangles[3 * t2 + 1], m.triangles[3 * t2 + 2]};
  const std::array<uint32_t, 3> q = {q0[0], q0[2], q0[1]};
  std::vector<uint32_t> kept;
  for (uint32_t t = 0; t < m.triangle_count(); ++t) {
    if (t == t1 || t == t2) continue;
    kept.insert(kept.end(), m.triangles.begin() + 3 * t, m.triangles.begin() + 3 * t + 3);
  }
  m.triangles = std::move(kept);
  for (uint32_t i = 0; i < 3; ++i) {
    const uint32_t j = (i + 1) % 3;
    m.add(p[i], p[j], q[j]);
    m.add(p[i], q[j], q[i]);
  }
}

// Adds `handles` handles to a closed oriented surface at random vertex-disjoint triangles.
inline void add_random_handles(Mesh& m, uint32_t handles, std::mt19937& rng) {
  std::vector<uint8_t> used(m.vertex_count, 0);
  for (uint32_t h = 0; h < handles; ++h) {
    uint32_t picked[2] = {0, 0};
    for (int k = 0; k < 2; ++k) {
      for (int attempt = 0;; ++attempt) {
        if (attempt > 10000) return;
        const uint32_t t = uint32_t(rng() % m.triangle_count());
        const uint32_t* v = &m.triangles[3 * t];
        if (used[v[0]] || used[v[1]] || used[v[2]]) continue;
        // The tube is only manifold if the two triangles are not neighbours of each other's
        // vertices: mark the vertices and their 1-ring.
        picked[k] = t;
        for (uint32_t s = 0; s < m.triangle_count(); ++s) {
          const uint32_t* w = &m.triangles[3 * s];
          if (w[0] == v[0] || w[0] == v[1] || w[0] == v[2] || w[1] == v[0] || w[1] == v[1] || w[1] == v[2] ||
              w[2] == v[0] || w[2] == v[1] || w[2] == v[2]) {
            used[w[0]] = used[w[1]] = used[w[2]] = 1;
          }
        }
        break;
      }
    }
    add_handle(m, picked[0], picked[1]);
  }
}

// Removes `count` random triangles (holes; neighbouring removals merge into longer holes).
inline void punch_holes(Mesh& m, uint32_t count, std::mt19937& rng) {
  for (uint32_t i = 0; i < count && m.triangle_count() > 1; ++i) {
    const uint32_t t = uint32_t(rng() % m.triangle_count());
    m.triangles.erase(m.triangles.begin() + 3 * t, m.triangles.begin() + 3 * t + 3);
  }
}

// Renumbers vertices at random, shuffles triangle order and rotates each triangle's corners.
inline void shuffle_mesh(Mesh& m, std::mt19937& rng) {
  std::vector<uint32_t> perm(m.vertex_count);
  std::iota(perm.begin(), perm.end(), 0u);
  std::shuffle(perm.begin(), perm.end(), rng);
  std::vector<uint32_t> order(m.triangle_count());
  std::iota(order.begin(), order.end(), 0u);
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<uint32_t> out;
  out.reserve(m.triangles.size());
  for (uint32_t t : order) {
    const uint32_t r = uint32_t(rng() % 3);
    for (uint32_t k = 0; k < 3; ++k) out.push_back(perm[m.triangles[3 * t + (k + r) % 3]]);
  }
  m.triangles = std::move(out);
}

// --- checks -------------------------------------------------------------------------------------

using Triangle = std::array<uint32_t, 3>;

// Rotates a triangle so that its smallest index comes first (orientation kept).
inline Triangle canonical(uint32_t a, uint32_t b, uint32_t c) {
  if (b < a && b <= c) return {b, c, a};
  if (c < a && c < b) return {c, a, b};
  return {a, b, c};
}

// The input triangles and the decoded ones (mapped to input vertices) are the same multiset of
// oriented triangles, each up to cyclic rotation.
inline ::testing::AssertionResult same_triangles_under_map(std::span<const uint32_t> input,
                                                           const DecodedConnectivity& decoded) {
  std::vector<Triangle> expected, actual;
  for (size_t i = 0; i + 2 < input.size(); i += 3) expected.push_back(canonical(input[i], input[i + 1], input[i + 2]));
  const size_t vertices = decoded.input_vertex.size();
  for (size_t i = 0; i + 2 < decoded.triangles.size(); i += 3) {
    const uint32_t a = decoded.triangles[i], b = decoded.triangles[i + 1], c = decoded.triangles[i + 2];
    if (a >= vertices || b >= vertices || c >= vertices) {
      return ::testing::AssertionFailure() << "decoded triangle " << i / 3 << " has a vertex out of range";
    }
    actual.push_back(canonical(decoded.input_vertex[a], decoded.input_vertex[b], decoded.input_vertex[c]));
  }
  if (decoded.triangles.size() % 3 != 0) return ::testing::AssertionFailure() << "partial triangle";
  std::sort(expected.begin(), expected.end());
  std::sort(actual.begin(), actual.end());
  if (expected.size() != actual.size()) {
    return ::testing::AssertionFailure() << expected.size() << " triangles in, " << actual.size() << " out";
  }
  for (size_t i = 0; i < expected.size(); ++i) {
    if (expected[i] != actual[i]) {
      return ::testing::AssertionFailure() << "triangle multisets differ at sorted position " << i << ": expected ("
                                           << expected[i][0] << "," << expected[i][1] << "," << expected[i][2]
                                           << ") got (" << actual[i][0] << "," << actual[i][1] << ","
                                           << actual[i][2] << ")";
    }
  }
  return ::testing::AssertionSuccess();
}

// Vertex numbering and map: decoded ids by first appearance, every input vertex present.
inline ::testing::AssertionResult well_formed(const DecodedConnectivity& decoded, uint32_t input_vertex_count) {
  if (decoded.input_vertex_count != input_vertex_count) {
    return ::testing::AssertionFailure() << "input vertex count " << decoded.input_vertex_count;
  }
  uint32_t next = 0;
  for (uint32_t v : decoded.triangles) {
    if (v > next) return ::testing::AssertionFailure() << "vertex " << v << " appears before " << next;
    if (v == next) ++next;
  }
  std::vector<uint8_t> seen(input_vertex_count, 0);
  for (uint32_t v : decoded.input_vertex) {
    if (v >= input_vertex_count) return ::testing::AssertionFailure() << "map entry " << v << " out of range";
    seen[v] = 1;
  }
  for (uint32_t i = 0; i < input_vertex_count; ++i) {
    if (!seen[i]) return ::testing::AssertionFailure() << "input vertex " << i << " lost";
  }
  // Isolated vertices come last, after every vertex used by a triangle.
  if (decoded.input_vertex.size() < next) return ::testing::AssertionFailure() << "map shorter than triangles";
  return ::testing::AssertionSuccess();
}

// Traversal order: every non-degenerate triangle that is edge-connected (over decoded vertices) to
// an earlier one shares an edge with some earlier triangle.
inline ::testing::AssertionResult every_triangle_touches_an_earlier_one(const DecodedConnectivity& decoded) {
  const uint32_t n = decoded.triangle_count();
  std::vector<uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  auto edge_key = [](uint32_t a, uint32_t b) { return uint64_t(std::min(a, b)) << 32 | std::max(a, b); };
  std::map<uint64_t, uint32_t> first_with_edge;
  auto degenerate = [&](uint32_t t) {
    const uint32_t* v = &decoded.triangles[3 * size_t(t)];
    return v[0] == v[1] || v[1] == v[2] || v[0] == v[2];
  };
  for (uint32_t t = 0; t < n; ++t) {
    if (degenerate(t)) continue;
    const uint32_t* v = &decoded.triangles[3 * size_t(t)];
    for (int k = 0; k < 3; ++k) {
      auto [it, inserted] = first_with_edge.emplace(edge_key(v[k], v[(k + 1) % 3]), t);
      if (!inserted) parent[find(t)] = find(it->second);
    }
  }
  std::vector<uint8_t> started(n, 0);
  std::set<uint64_t> seen_edges;
  for (uint32_t t = 0; t < n; ++t) {
    if (degenerate(t)) continue;
    const uint32_t* v = &decoded.triangles[3 * size_t(t)];
    bool touches = false;
    for (int k = 0; k < 3; ++k) touches = touches || seen_edges.count(edge_key(v[k], v[(k + 1) % 3])) > 0;
    const uint32_t component = find(t);
    if (started[component] && !touches) {
      return ::testing::AssertionFailure() << "triangle " << t << " shares no edge with earlier triangles of its component";
    }
    started[component] = 1;
    for (int k = 0; k < 3; ++k) seen_edges.insert(edge_key(v[k], v[(k + 1) % 3]));
  }
  return ::testing::AssertionSuccess();
}

// --- OBJ ----------------------------------------------------------------------------------------

// Reads the vertex count and the faces of an OBJ ("v" and "f" lines; polygons fanned; "a/b/c"
// corners take the position index; negative indices are relative). Empty mesh when unreadable.
inline Mesh read_obj_faces(const std::filesystem::path& path) {
  Mesh m;
  std::ifstream in(path);
  std::string line;
  std::vector<int64_t> face;
  while (std::getline(in, line)) {
    if (line.size() < 2) continue;
    if (line[0] == 'v' && (line[1] == ' ' || line[1] == '\t')) {
      ++m.vertex_count;
    } else if (line[0] == 'f' && (line[1] == ' ' || line[1] == '\t')) {
      face.clear();
      size_t i = 1;
      while (i < line.size()) {
        while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
        if (i >= line.size()) break;
        const size_t start = i;
        while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
        const int64_t index = std::stoll(line.substr(start, i - start));
        face.push_back(index < 0 ? int64_t(m.vertex_count) + index : index - 1);
      }
      for (size_t k = 2; k < face.size(); ++k) m.add(uint32_t(face[0]), uint32_t(face[k - 1]), uint32_t(face[k]));
    }
  }
  return m;
}

}  // namespace coddyac::test
