#include "weld.h"

#include <cstring>
#include <unordered_map>

namespace coddyac::bench {

WeldedFrames weld_trajectories(std::span<const float> positions, std::span<const uint32_t> triangles,
                               uint32_t vertex_count, uint32_t frame_count) {
  const size_t S = vertex_count, F = frame_count;
  // Hash of each trajectory (bit patterns, FNV-1a), then exact comparison among equal hashes.
  auto same = [&](size_t a, size_t b) {
    for (size_t f = 0; f < F; ++f) {
      if (std::memcmp(&positions[(f * S + a) * 3], &positions[(f * S + b) * 3], 3 * sizeof(float)) != 0) return false;
    }
    return true;
  };
  std::unordered_multimap<uint64_t, uint32_t> first_with_hash;  // hash -> source vertex of a coded vertex
  WeldedFrames out;
  out.source_to_coded.resize(S);
  std::vector<uint32_t> coded_source;  // coded vertex -> its first source vertex
  for (size_t s = 0; s < S; ++s) {
    uint64_t hash = 1469598103934665603ull;
    for (size_t f = 0; f < F; ++f) {
      uint32_t bits[3];
      std::memcpy(bits, &positions[(f * S + s) * 3], sizeof bits);
      for (uint32_t b : bits) hash = (hash ^ b) * 1099511628211ull;
    }
    uint32_t coded = ~0u;
    auto [begin, end] = first_with_hash.equal_range(hash);
    for (auto it = begin; it != end; ++it) {
      if (same(it->second, s)) {
        coded = out.source_to_coded[it->second];
        break;
      }
    }
    if (coded == ~0u) {
      coded = uint32_t(coded_source.size());
      coded_source.push_back(uint32_t(s));
      first_with_hash.emplace(hash, uint32_t(s));
    }
    out.source_to_coded[s] = coded;
  }
  out.vertex_count = uint32_t(coded_source.size());
  out.positions.resize(F * out.vertex_count * 3);
  for (size_t f = 0; f < F; ++f) {
    for (size_t v = 0; v < out.vertex_count; ++v) {
      std::memcpy(&out.positions[(f * out.vertex_count + v) * 3], &positions[(f * S + coded_source[v]) * 3],
                  3 * sizeof(float));
    }
  }
  out.triangles.reserve(triangles.size());
  for (uint32_t index : triangles) out.triangles.push_back(out.source_to_coded[index]);
  return out;
}

}  // namespace coddyac::bench
