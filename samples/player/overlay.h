// The 2D overlay: rectangles and text in pixel coordinates, drawn alpha-blended over the scene
// with a small pipeline. Geometry is rebuilt every frame into a host-visible buffer per frame slot.
#pragma once

#include "text.h"
#include "vk_context.h"

#include <memory>
#include <vector>

namespace coddyac::player {

class Overlay {
 public:
  static Result<std::unique_ptr<Overlay>> create(const VulkanContext& context, VkFormat color_format,
                                                 uint32_t frame_slots);
  ~Overlay();
  Overlay(const Overlay&) = delete;
  Overlay& operator=(const Overlay&) = delete;

  void clear() { rects_.clear(); }
  void rect(float x, float y, float w, float h, Rgba color) { rects_.push_back({x, y, x + w, y + h, color}); }
  void text(float x, float y, const std::string& s, Rgba color, float scale = 2.0f) {
    text_rects(x, y, scale, s, color, rects_);
  }
  const std::vector<Rect>& rects() const { return rects_; }

  // Writes this frame's rectangles into the slot's buffer (grown when needed; the slot's previous
  // frame must be finished) and records the draw inside an active rendering pass.
  Result<void> draw(VkCommandBuffer cmd, uint32_t slot, VkExtent2D viewport);

 private:
  explicit Overlay(const VulkanContext& context) : context_(context) {}
  Result<void> init(VkFormat color_format, uint32_t frame_slots);

  const VulkanContext& context_;
  std::vector<Rect> rects_;
  std::vector<Buffer> buffers_;  // one per frame slot
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
};

}  // namespace coddyac::player
