// Connectivity encoding: any indexed triangle list to an Edgebreaker bitstream that
// coddyac::decode_connectivity turns back into the same oriented triangles.
#pragma once

#include <coddyac/connectivity.h>
#include <coddyac/result.h>

#include <cstdint>
#include <span>
#include <vector>

namespace coddyac::cooker {

struct ConnectivityStats {
  uint32_t components = 0;
  uint32_t handles = 0;           // edge pairs recorded explicitly (one or more per handle)
  uint32_t holes = 0;             // boundary loops
  uint32_t cut_vertices = 0;      // extra vertices made when cutting non-manifold input
  uint32_t isolated_vertices = 0;
  uint32_t clers_counts[5] = {};  // C, L, E, R, S
  uint64_t bytes = 0;  // the whole stream, header included
  // Breakdown of `bytes`: the traversal (the Edgebreaker connectivity: CLERS symbols, hole dummy
  // vertices, zip and skip decisions, explicit edge gluings for handles) and the vertex map (the
  // input vertex order, cut copies) with the degenerate and isolated vertices; the rest is the
  // 16-byte header. The split point is measured in the range coder's output, exact to a few bytes.
  uint64_t traversal_bytes = 0;
  uint64_t vertex_map_bytes = 0;
  double bits_per_triangle = 0.0;           // traversal_bytes per input triangle
  double vertex_map_bits_per_vertex = 0.0;  // vertex_map_bytes per input vertex
  double total_bits_per_triangle = 0.0;     // all bytes per input triangle
  uint32_t zip_vetoes = 0;        // zips the encoder had to refuse (meshes with handles)
  uint32_t explicit_gluings = 0;  // edges glued explicitly after the traversal (= handles)
};

// Encodes `triangles` (3 indices each, all < vertex_count). Any input is accepted: non-manifold
// edges and vertices, inconsistent orientation, degenerate and duplicate triangles are cut into
// manifold pieces and the cut is recorded, so nothing is lost. Fails only on indices out of range
// or counts beyond ConnectivityLimits.
Result<std::vector<uint8_t>> encode_connectivity(std::span<const uint32_t> triangles, uint32_t vertex_count,
                                                 ConnectivityStats* stats = nullptr);

}  // namespace coddyac::cooker
