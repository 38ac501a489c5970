// The player's state and frame logic, shared by the window and headless modes: the playlist and
// the loaded entry, playback (clip, time, speed, play/pause), the camera, quality and point mode,
// the overlay, and the recording of one frame (reconstruction, then the mesh and the overlay).
// Window input and scripted commands both arrive as Commands.
#pragma once

#include "animation.h"
#include "camera.h"
#include "mesh_renderer.h"
#include "options.h"
#include "overlay.h"
#include "script.h"
#include "vk_context.h"

#include <memory>
#include <string>

namespace coddyac::player {

struct FrameTimings {
  double reconstruct_ms = 0.0;  // GPU time of the compute pass (or CPU time of recording it)
  double draw_ms = 0.0;         // GPU time of the draw (or CPU time of recording it)
  bool gpu = false;             // measured with timestamps
};

class App {
 public:
  static constexpr uint32_t kQualityLevels = 4;

  App(const VulkanContext& context, const Options& options, uint32_t frame_slots);
  ~App();
  App(const App&) = delete;
  App& operator=(const App&) = delete;

  // Creates the pipelines for targets of this colour format and loads the first entry.
  Result<void> init(VkFormat color_format);

  // Loads entry `index` of the playlist (waits for the device to be idle first).
  Result<void> load_entry(size_t index);
  size_t entry_index() const { return entry_; }
  size_t entry_count() const { return options_.entries.size(); }
  const Animation& animation() const { return *animation_; }

  // Applies a command (from a key or a script). `resize` and `quit` are the window's: they set
  // requests read by the loop.
  Result<void> execute(const Command& command);
  bool quit_requested() const { return quit_; }
  bool take_resize_request(uint32_t& width, uint32_t& height);

  // Playback.
  void advance(double dt_seconds);  // while playing: by dt * speed (or one frame per call, fixed step)
  void seek_frame(int64_t frame);   // pauses nothing; wraps into the clip
  void set_clip(uint32_t clip);
  uint32_t clip() const { return clip_; }
  uint32_t current_frame() const;
  double time_seconds() const { return time_; }
  bool playing() const { return playing_; }

  OrbitCamera& camera() { return camera_; }

  // Mouse: a click on the timeline seeks, on a playlist line loads it. Returns true when the
  // click was taken by the overlay (so it starts no drag).
  Result<bool> click(float x, float y, VkExtent2D extent);
  // A drag on the timeline keeps seeking.
  bool timeline_hit(float x, float y, VkExtent2D extent) const;

  // Once per frame after the slot's fence: reads the slot's timestamps, sends the position and
  // quality to the animation and lets it update (`wait`: until the frame's data is there).
  Result<void> prepare(uint32_t slot, bool wait);
  // Before rendering: resets the slot's queries and records the reconstruction.
  Result<void> record_compute(VkCommandBuffer cmd, uint32_t slot);
  // Inside rendering: the mesh (and the overlay when shown) into `area` of a target of `extent`.
  Result<void> record_draw(VkCommandBuffer cmd, uint32_t slot, VkExtent2D extent, VkRect2D area, bool overlay);
  // Builds the overlay for this frame (call before record_draw with overlay = true).
  void build_overlay(VkExtent2D extent, double frames_per_second);

  static constexpr float kClearColor[4] = {0.12f, 0.13f, 0.16f, 1.0f};

 private:
  void frame_camera();
  uint32_t basis_limit() const;
  uint32_t point_stride() const { return 1u << quality_; }
  const ClipDesc& clip_desc() const { return animation_->clips()[clip_]; }
  struct Layout;  // where the overlay's parts sit
  Layout layout(VkExtent2D extent) const;

  const VulkanContext& context_;
  Options options_;
  uint32_t frame_slots_;
  std::unique_ptr<MeshRenderer> renderer_;
  std::unique_ptr<Overlay> overlay_;
  std::unique_ptr<Animation> animation_;
  std::unique_ptr<GpuMesh> mesh_;
  size_t entry_ = 0;

  uint32_t clip_ = 0;
  double time_ = 0.0;
  bool playing_ = false;
  float speed_ = 1.0f;
  uint32_t quality_ = 0;
  bool points_ = false;
  bool show_help_ = false;
  bool show_overlay_ = true;
  bool quit_ = false;
  bool resize_requested_ = false;
  uint32_t resize_width_ = 0, resize_height_ = 0;
  OrbitCamera camera_;
  VkExtent2D last_extent_{};  // of the last overlay built (for scripted clicks)

  VkQueryPool queries_ = VK_NULL_HANDLE;  // 4 per slot: compute begin/end, draw begin/end
  std::vector<bool> slot_has_queries_;
  FrameTimings timings_;
  double cpu_compute_ms_ = 0.0, cpu_draw_ms_ = 0.0;
};

}  // namespace coddyac::player
