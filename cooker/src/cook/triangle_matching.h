// Pairs the decoded connectivity's triangles with the source triangles they came from, so that
// per-triangle and per-corner data (material, render vertex) can follow the decoder's order.
#pragma once

#include <coddyac/connectivity.h>
#include <coddyac/result.h>

#include <cstdint>
#include <span>
#include <vector>

namespace coddyac::cooker {

struct TriangleMatch {
  std::vector<uint32_t> source_triangle;  // per decoded triangle
  std::vector<uint32_t> source_corner;    // per decoded corner: the source corner (3t + k)
};

// `triangles`: the triangles given to the encoder (over welded vertices). Each decoded triangle
// is matched, as an oriented triangle up to rotation, with an unmatched source triangle (equal
// triangles in source order). Fails (internal) if the decoded set differs from the source set.
Result<TriangleMatch> match_decoded_triangles(std::span<const uint32_t> triangles, const DecodedConnectivity& decoded);

}  // namespace coddyac::cooker
