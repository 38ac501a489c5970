// What the player plays: an animated mesh whose vertex buffer (position + normal per render
// vertex, the runtime's 24-byte layout) is brought to a playback time by commands recorded each
// frame. RuntimeAnimation plays a .cmp through the runtime's Vulkan player (background decode,
// GPU reconstruction); DemoAnimation is a procedural mesh computed on the CPU (`--demo`), which
// needs no asset.
#pragma once

#include "camera.h"
#include "mesh_renderer.h"
#include "vk_context.h"

#include <memory>
#include <string>
#include <vector>

namespace coddyac::player {

struct ClipDesc {
  std::string name;
  float frames_per_second = 30.0f;
  uint32_t frame_count = 0;
  Bounds bounds;
  uint32_t max_bases = 0;  // the largest K among the clip's segments
};

struct AnimationInfo {
  std::string name;            // file name, for the playlist and labels
  uint32_t vertices = 0;       // render vertices
  uint32_t welded_vertices = 0;
  uint32_t triangles = 0;
  uint64_t raw_bytes = 0;      // float positions of every frame of every clip (source vertices)
  uint64_t file_bytes = 0;     // the compressed file
};

struct AnimationTimings {
  double decode_ms = 0.0;  // CPU time of the last segment decode (background thread)
  uint64_t segments_decoded = 0;
  uint64_t frames_stale = 0;  // frames shown with an older reconstruction (segment not ready)
};

class Animation {
 public:
  virtual ~Animation() = default;
  virtual const AnimationInfo& info() const = 0;
  virtual const std::vector<ClipDesc>& clips() const = 0;
  virtual const MeshData& mesh() const = 0;

  // Where to play next (clip, seconds), and the quality knob (bases used; ~0u: all).
  virtual Result<void> set_position(uint32_t clip, double time_seconds, float speed) = 0;
  virtual void set_basis_limit(uint32_t basis_limit) = 0;
  // Once per frame after the frame slot's fence. `wait`: block until the position's data is
  // ready (headless rendering of exact frames); otherwise never blocks.
  virtual Result<void> update(bool wait) = 0;
  // Records (outside rendering) what brings the vertex buffer to the position.
  virtual Result<void> record(VkCommandBuffer cmd, uint32_t slot) = 0;
  // Whether the vertex buffer holds a frame yet.
  virtual bool has_frame() const = 0;
  virtual VkBuffer vertex_buffer() const = 0;
  virtual AnimationTimings timings() const = 0;
};

// Opens a .cmp through the runtime's Vulkan player.
Result<std::unique_ptr<Animation>> open_runtime_animation(const VulkanContext& context, const std::string& path);
// A procedural animated mesh (a rippling, textured sphere), computed on the CPU.
Result<std::unique_ptr<Animation>> create_demo_animation(const VulkanContext& context, uint32_t frame_slots);

}  // namespace coddyac::player
