#include "cook/triangle_matching.h"

#include <algorithm>
#include <array>

namespace coddyac::cooker {

namespace {

// The rotation of (a, b, c) that is smallest lexicographically, and how far it was rotated.
struct Canonical {
  std::array<uint32_t, 3> key;
  int rotation;  // key[k] == triangle[(k + rotation) % 3]
};

Canonical canonical(const uint32_t* t) {
  Canonical best{{t[0], t[1], t[2]}, 0};
  for (int r = 1; r < 3; ++r) {
    std::array<uint32_t, 3> key{t[r], t[(r + 1) % 3], t[(r + 2) % 3]};
    if (key < best.key) best = {key, r};
  }
  return best;
}

}  // namespace

Result<TriangleMatch> match_decoded_triangles(std::span<const uint32_t> triangles, const DecodedConnectivity& decoded) {
  const size_t count = triangles.size() / 3;
  if (decoded.triangle_count() != count) {
    return make_error(ErrorCode::internal, "connectivity decoder returned " + std::to_string(decoded.triangle_count()) +
                                               " triangles for " + std::to_string(count));
  }
  struct Entry {
    std::array<uint32_t, 3> key;
    uint32_t triangle;
    int rotation;
  };
  std::vector<Entry> source;
  source.reserve(count);
  for (size_t t = 0; t < count; ++t) {
    Canonical c = canonical(&triangles[t * 3]);
    source.push_back(Entry{c.key, uint32_t(t), c.rotation});
  }
  std::sort(source.begin(), source.end(), [](const Entry& a, const Entry& b) {
    return a.key != b.key ? a.key < b.key : a.triangle < b.triangle;
  });
  // Equal triangles are consumed in source order: per group (indexed by its first entry), how
  // many have been matched so far.
  std::vector<uint32_t> consumed(count, 0);

  TriangleMatch match;
  match.source_triangle.assign(count, 0u);
  match.source_corner.assign(count * 3, 0u);
  for (size_t t = 0; t < count; ++t) {
    uint32_t welded[3];
    for (int k = 0; k < 3; ++k) {
      uint32_t d = decoded.triangles[t * 3 + k];
      if (d >= decoded.input_vertex.size()) return make_error(ErrorCode::internal, "decoded triangle index out of range");
      welded[k] = decoded.input_vertex[d];
    }
    Canonical c = canonical(welded);
    auto it = std::lower_bound(source.begin(), source.end(), c.key,
                               [](const Entry& e, const std::array<uint32_t, 3>& key) { return e.key < key; });
    size_t group = size_t(it - source.begin());
    size_t i = group + consumed[group < count ? group : 0];
    if (group == count || i >= count || source[i].key != c.key) {
      return make_error(ErrorCode::internal, "decoded triangle " + std::to_string(t) + " is not one of the input's");
    }
    ++consumed[group];
    const Entry& e = source[i];
    match.source_triangle[t] = e.triangle;
    // Decoded corner (k + c.rotation) % 3 and source corner (k + e.rotation) % 3 hold key[k].
    for (int k = 0; k < 3; ++k) {
      match.source_corner[t * 3 + size_t((k + c.rotation) % 3)] = e.triangle * 3 + uint32_t((k + e.rotation) % 3);
    }
  }
  return match;
}

}  // namespace coddyac::cooker
