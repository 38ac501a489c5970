// Welding for the peers: source vertices whose positions are equal in every frame (glTF seams)
// become one coded vertex, as Coddyac's mesh preparation does, so that no codec pays for them.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace coddyac::bench {

struct WeldedFrames {
  uint32_t vertex_count = 0;
  std::vector<float> positions;          // frame_count x vertex_count x 3
  std::vector<uint32_t> triangles;       // over coded vertices
  std::vector<uint32_t> source_to_coded;  // source vertex -> coded vertex (first occurrence order)
};

WeldedFrames weld_trajectories(std::span<const float> positions, std::span<const uint32_t> triangles,
                               uint32_t vertex_count, uint32_t frame_count);

}  // namespace coddyac::bench
