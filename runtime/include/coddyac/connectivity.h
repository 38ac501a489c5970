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

// The counts a connectivity stream declares, read from its header without decoding anything
// (a container can compare them with its own counts before paying for a decode).
struct ConnectivityHeader {
  uint32_t input_vertex_count = 0;     // = DecodedConnectivity::input_vertex_count
  uint32_t traversal_triangles = 0;    // real triangles + hole-closing triangles (not decoded)
  uint32_t degenerate_triangles = 0;   // triangles with a repeated index
  // Upper bound of DecodedConnectivity::triangle_count(): the exact count is known only after
  // decoding, since the hole-closing triangles are dropped.
  uint64_t max_triangle_count() const { return uint64_t(traversal_triangles) + degenerate_triangles; }
};

// Reads and checks the header: magic, version, and that the declared counts are within `limits`
// and can be held by the bytes present (the same checks decode_connectivity makes before it
// allocates). Safe for untrusted input; allocates nothing.
Result<ConnectivityHeader> read_connectivity_header(std::span<const uint8_t> bytes,
                                                    const ConnectivityLimits& limits = {});

// Decodes a connectivity bitstream produced by coddyac::cooker::encode_connectivity.
// Safe for untrusted input: never reads outside `bytes`, checks every count against the bytes
// present and the limits before allocating, and returns an error (never crashes) on bad data.
// Allocation is bounded by the payload: every vertex is in a triangle or costs at least one bit
// (isolated vertices), and every triangle costs at least one adaptive decision (> 1/7,600 byte).
// Thread safety: reentrant, no shared state.
Result<DecodedConnectivity> decode_connectivity(std::span<const uint8_t> bytes,
                                                const ConnectivityLimits& limits = {});

}  // namespace coddyac
