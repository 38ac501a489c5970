// Where a frame is drawn: the offscreen target (headless: colour + depth images and a readback
// buffer) or the window's swapchain (recreated on resize). Both render with dynamic rendering
// into a colour view + a depth view of the same extent.
#pragma once

#include "image_codec.h"
#include "vk_context.h"

#include <memory>
#include <vector>

namespace coddyac::player {

// Colour format of offscreen frames (and of the PNGs read back from them).
constexpr VkFormat kOffscreenFormat = VK_FORMAT_R8G8B8A8_UNORM;

// Makes the depth image ready to be cleared and tested (contents discarded).
void record_depth_to_attachment(VkCommandBuffer cmd, VkImage depth);

// Begins dynamic rendering on (colour, depth), clearing both; the colour image must be in
// COLOR_ATTACHMENT_OPTIMAL and the depth image in DEPTH_ATTACHMENT_OPTIMAL.
void begin_rendering(VkCommandBuffer cmd, VkImageView color, VkImageView depth, VkExtent2D extent,
                     const float clear_color[4]);

class OffscreenTarget {
 public:
  static Result<std::unique_ptr<OffscreenTarget>> create(const VulkanContext& context, VkExtent2D extent);
  ~OffscreenTarget();
  OffscreenTarget(const OffscreenTarget&) = delete;
  OffscreenTarget& operator=(const OffscreenTarget&) = delete;

  VkExtent2D extent() const { return color_.extent; }
  // Transitions the images and begins rendering (clearing).
  void begin(VkCommandBuffer cmd, const float clear_color[4]);
  // Ends rendering and records the copy of the colour image into the readback buffer.
  void end_and_copy(VkCommandBuffer cmd);
  // The pixels copied by the last end_and_copy() (after its submission finished).
  RgbaImage read() const;

 private:
  explicit OffscreenTarget(const VulkanContext& context) : context_(context) {}
  const VulkanContext& context_;
  Image color_;
  Image depth_;
  Buffer readback_;
};

class Swapchain {
 public:
  static Result<std::unique_ptr<Swapchain>> create(const VulkanContext& context, VkExtent2D wanted);
  ~Swapchain();
  Swapchain(const Swapchain&) = delete;
  Swapchain& operator=(const Swapchain&) = delete;

  // Rebuilds for a new window size (the device must be idle).
  Result<void> recreate(VkExtent2D wanted);
  VkSwapchainKHR handle() const { return swapchain_; }
  VkFormat format() const { return format_; }
  VkExtent2D extent() const { return extent_; }
  uint32_t image_count() const { return uint32_t(images_.size()); }
  VkImage image(uint32_t i) const { return images_[i]; }
  VkImageView view(uint32_t i) const { return views_[i]; }
  const Image& depth() const { return depth_; }
  // Semaphore signalled when image i may be presented (one per image, as the spec advises).
  VkSemaphore render_finished(uint32_t i) const { return render_finished_[i]; }

  // The format the swapchain will use for this surface (known before creating it, for pipelines).
  static Result<VkFormat> choose_format(const VulkanContext& context);

 private:
  explicit Swapchain(const VulkanContext& context) : context_(context) {}
  void destroy_images();
  const VulkanContext& context_;
  VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
  VkFormat format_ = VK_FORMAT_UNDEFINED;
  VkExtent2D extent_{};
  std::vector<VkImage> images_;
  std::vector<VkImageView> views_;
  std::vector<VkSemaphore> render_finished_;
  Image depth_;
};

}  // namespace coddyac::player
