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
  uint32_t handles = 0;           // S-triangle pairs recorded
  uint32_t holes = 0;             // boundary loops
  uint32_t cut_vertices = 0;      // extra vertices made when cutting non-manifold input
  uint32_t isolated_vertices = 0;
  uint32_t clers_counts[5] = {};  // C, L, E, R, S
  uint64_t bytes = 0;
  double bits_per_triangle = 0.0;
};

// Encodes `triangles` (3 indices each, all < vertex_count). Any input is accepted: non-manifold
// edges and vertices, inconsistent orientation, degenerate and duplicate triangles are cut into
// manifold pieces and the cut is recorded, so nothing is lost. Fails only on indices out of range
// or counts beyond ConnectivityLimits.
Result<std::vector<uint8_t>> encode_connectivity(std::span<const uint32_t> triangles, uint32_t vertex_count,
                                                 ConnectivityStats* stats = nullptr);

}  // namespace coddyac::cooker
