// Connectivity decoding: the triangles of a mesh from an Edgebreaker bitstream.
//
// The cooker encodes any indexed triangle list (non-manifold, with holes, handles, many
// components, isolated vertices); decoding gives back exactly the same set of oriented triangles
// under the vertex map below (each triangle may start at any of its corners).
#pragma once

#include <coddyac/result.h>

#include <cstdint>
#include <span>
#include <vector>

namespace coddyac {

struct DecodedConnectivity {
  // Triangles over decoded vertices, 3 indices each, in Edgebreaker traversal order: every
  // triangle but the first of a component shares an edge with an earlier triangle whenever the
  // input had one there. Decoded vertex ids are numbered in order of first appearance in
  // `triangles`; isolated vertices (in no triangle) come last.
  std::vector<uint32_t> triangles;

  // For each decoded vertex, the input vertex it stands for. Several decoded vertices can stand
  // for one input vertex: that is where non-manifold input was cut into manifold pieces. Every
  // input vertex appears at least once (isolated vertices are kept).
  std::vector<uint32_t> input_vertex;

  // Number of vertices of the mesh given to the encoder.
  uint32_t input_vertex_count = 0;

  uint32_t decoded_vertex_count() const { return uint32_t(input_vertex.size()); }
  uint32_t triangle_count() const { return uint32_t(triangles.size() / 3); }
};

// Limits that the decoder enforces before allocating (hostile input cannot make it allocate more).
struct ConnectivityLimits {
  uint32_t max_vertices = 1u << 26;
  uint32_t max_triangles = 1u << 27;
};

// Decodes a connectivity bitstream produced by coddyac::cooker::encode_connectivity.
// Safe for untrusted input: never reads outside `bytes`, checks every count against the bytes
// present and the limits before allocating, and returns an error (never crashes) on bad data.
Result<DecodedConnectivity> decode_connectivity(std::span<const uint8_t> bytes,
                                                const ConnectivityLimits& limits = {});

}  // namespace coddyac
