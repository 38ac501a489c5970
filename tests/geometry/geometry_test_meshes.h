// Generated meshes, connectivities and animations for the geometry codec tests. Until the
// Edgebreaker codec is available everywhere, connectivities are built the way its decoder returns
// them: triangles in a traversal-like order (row by row over a grid, each triangle sharing an edge
// with an earlier one), decoded vertices numbered by first appearance, isolated vertices last.
#pragma once

#include <coddyac/connectivity.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace coddyac::test {

struct GridMesh {
  uint32_t width = 0, height = 0;
  std::vector<uint32_t> triangles;  // over input vertices
  uint32_t vertex_count = 0;        // grid vertices + isolated ones
};

// A width x height grid of vertices (input ids row-major), two triangles per cell, plus
// `isolated` vertices in no triangle (ids after the grid's).
inline GridMesh make_grid(uint32_t width, uint32_t height, uint32_t isolated = 0) {
  GridMesh mesh;
  mesh.width = width;
  mesh.height = height;
  mesh.vertex_count = width * height + isolated;
  for (uint32_t y = 0; y + 1 < height; ++y)
    for (uint32_t x = 0; x + 1 < width; ++x) {
      uint32_t a = y * width + x, b = a + 1, c = a + width, d = c + 1;
      mesh.triangles.insert(mesh.triangles.end(), {a, b, c, b, d, c});
    }
  return mesh;
}

// Decoded connectivity of `triangles` (already in traversal order): decoded ids by first
// appearance; every triangle index in `cut_triangles` gets a fresh decoded vertex for its first
// corner, standing for the same input vertex (what cutting non-manifold input produces). Input
// vertices in no triangle come last.
inline DecodedConnectivity make_connectivity(const std::vector<uint32_t>& triangles, uint32_t vertex_count,
                                             const std::vector<uint32_t>& cut_triangles = {}) {
  DecodedConnectivity c;
  c.input_vertex_count = vertex_count;
  std::vector<uint32_t> decoded_of(vertex_count, ~0u);
  for (size_t t = 0; t < triangles.size() / 3; ++t) {
    bool cut = false;
    for (uint32_t ct : cut_triangles) cut = cut || ct == t;
    for (int i = 0; i < 3; ++i) {
      uint32_t v = triangles[3 * t + size_t(i)];
      if (cut && i == 0 && decoded_of[v] != ~0u) {
        c.triangles.push_back(uint32_t(c.input_vertex.size()));
        c.input_vertex.push_back(v);
        continue;
      }
      if (decoded_of[v] == ~0u) {
        decoded_of[v] = uint32_t(c.input_vertex.size());
        c.input_vertex.push_back(v);
      }
      c.triangles.push_back(decoded_of[v]);
    }
  }
  for (uint32_t v = 0; v < vertex_count; ++v)
    if (decoded_of[v] == ~0u) c.input_vertex.push_back(v);
  return c;
}

// A waving, bending, drifting sheet (frame-major F x V x 3) with a little noise, so that the
// trajectories have a decaying spectrum like real animation. Isolated vertices orbit.
inline std::vector<float> animate_grid(const GridMesh& mesh, uint32_t frames, float noise = 1e-3f,
                                       uint32_t seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> gauss(0.0f, noise);
  std::vector<float> p(size_t(frames) * mesh.vertex_count * 3);
  const uint32_t grid = mesh.width * mesh.height;
  for (uint32_t f = 0; f < frames; ++f) {
    float t = 0.07f * float(f);
    for (uint32_t v = 0; v < mesh.vertex_count; ++v) {
      float* q = &p[(size_t(f) * mesh.vertex_count + v) * 3];
      if (v < grid) {
        float u = float(v % mesh.width) / float(std::max(1u, mesh.width - 1));
        float w = float(v / mesh.width) / float(std::max(1u, mesh.height - 1));
        float bend = 0.3f * std::sin(t) * u * u;
        q[0] = u + 0.2f * t + 0.05f * std::sin(3.0f * w + t);
        q[1] = w + 0.1f * std::cos(2.0f * u + 0.5f * t);
        q[2] = 0.2f * std::sin(4.0f * u + 2.0f * t) * std::cos(3.0f * w - t) + bend + 0.02f * std::sin(7 * t);
      } else {
        float phase = float(v - grid);
        q[0] = 0.5f + 0.3f * std::cos(t + phase);
        q[1] = 0.5f + 0.3f * std::sin(t + phase);
        q[2] = 1.0f;
      }
      for (int a = 0; a < 3; ++a) q[a] += gauss(rng);
    }
  }
  return p;
}

}  // namespace coddyac::test
