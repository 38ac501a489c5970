#include "render_target.h"

#include <algorithm>
#include <cstring>

namespace coddyac::player {

void begin_rendering(VkCommandBuffer cmd, VkImageView color, VkImageView depth, VkExtent2D extent,
                     const float clear_color[4]) {
  VkRenderingAttachmentInfo color_attachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
  color_attachment.imageView = color;
  color_attachment.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  color_attachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  color_attachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  std::memcpy(color_attachment.clearValue.color.float32, clear_color, 4 * sizeof(float));
  VkRenderingAttachmentInfo depth_attachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
  depth_attachment.imageView = depth;
  depth_attachment.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
  depth_attachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  depth_attachment.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  depth_attachment.clearValue.depthStencil = {1.0f, 0};
  VkRenderingInfo info{VK_STRUCTURE_TYPE_RENDERING_INFO};
  info.renderArea = {{0, 0}, extent};
  info.layerCount = 1;
  info.colorAttachmentCount = 1;
  info.pColorAttachments = &color_attachment;
  info.pDepthAttachment = &depth_attachment;
  vkCmdBeginRendering(cmd, &info);
}

static void depth_to_attachment(VkCommandBuffer cmd, VkImage depth) {
  // The depth buffer's previous contents are never needed: UNDEFINED discards them, and the
  // barrier orders this frame's clear after the previous frame's depth tests.
  image_barrier(cmd, depth, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
                VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT,
                VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
                VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT,
                VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT);
}

Result<std::unique_ptr<OffscreenTarget>> OffscreenTarget::create(const VulkanContext& context, VkExtent2D extent) {
  if (extent.width == 0 || extent.height == 0 || extent.width > 16384 || extent.height > 16384)
    return make_error(ErrorCode::invalid_argument, "offscreen size must be 1..16384 on each side");
  std::unique_ptr<OffscreenTarget> target(new OffscreenTarget(context));
  Result<Image> color = context.create_image(extent, kOffscreenFormat,
                                             VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                             VK_IMAGE_ASPECT_COLOR_BIT);
  if (!color) return color.error();
  target->color_ = *color;
  Result<Image> depth = context.create_image(extent, context.depth_format(), VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                                             VK_IMAGE_ASPECT_DEPTH_BIT);
  if (!depth) return depth.error();
  target->depth_ = *depth;
  Result<Buffer> readback = context.create_buffer(VkDeviceSize(extent.width) * extent.height * 4,
                                                  VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
  if (!readback) return readback.error();
  target->readback_ = *readback;
  return target;
}

OffscreenTarget::~OffscreenTarget() {
  context_.destroy(color_);
  context_.destroy(depth_);
  context_.destroy(readback_);
}

void OffscreenTarget::begin(VkCommandBuffer cmd, const float clear_color[4]) {
  image_barrier(cmd, color_.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT,
                VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
  depth_to_attachment(cmd, depth_.image);
  begin_rendering(cmd, color_.view, depth_.view, color_.extent, clear_color);
}

void OffscreenTarget::end_and_copy(VkCommandBuffer cmd) {
  vkCmdEndRendering(cmd);
  image_barrier(cmd, color_.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
  VkBufferImageCopy region{};
  region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  region.imageExtent = {color_.extent.width, color_.extent.height, 1};
  vkCmdCopyImageToBuffer(cmd, color_.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback_.buffer, 1, &region);
  VkBufferMemoryBarrier2 to_host{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER_2};
  to_host.srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
  to_host.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
  to_host.dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT;
  to_host.dstAccessMask = VK_ACCESS_2_HOST_READ_BIT;
  to_host.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  to_host.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  to_host.buffer = readback_.buffer;
  to_host.size = VK_WHOLE_SIZE;
  VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
  dep.bufferMemoryBarrierCount = 1;
  dep.pBufferMemoryBarriers = &to_host;
  vkCmdPipelineBarrier2(cmd, &dep);
}

RgbaImage OffscreenTarget::read() const {
  RgbaImage image;
  image.width = color_.extent.width;
  image.height = color_.extent.height;
  const auto* bytes = static_cast<const uint8_t*>(readback_.mapped);
  image.pixels.assign(bytes, bytes + size_t(image.width) * image.height * 4);
  for (size_t i = 3; i < image.pixels.size(); i += 4) image.pixels[i] = 255;  // opaque PNGs
  return image;
}

Result<VkFormat> Swapchain::choose_format(const VulkanContext& context) {
  uint32_t count = 0;
  PLAYER_VK(vkGetPhysicalDeviceSurfaceFormatsKHR(context.physical_device(), context.surface(), &count, nullptr));
  std::vector<VkSurfaceFormatKHR> formats(count);
  PLAYER_VK(vkGetPhysicalDeviceSurfaceFormatsKHR(context.physical_device(), context.surface(), &count, formats.data()));
  if (formats.empty()) return make_error(ErrorCode::unsupported, "the surface offers no format");
  // UNORM like the offscreen target, so windowed and headless frames look the same.
  for (VkFormat wanted : {VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_R8G8B8A8_UNORM})
    for (const VkSurfaceFormatKHR& f : formats)
      if (f.format == wanted && f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) return wanted;
  return formats[0].format;
}

Result<std::unique_ptr<Swapchain>> Swapchain::create(const VulkanContext& context, VkExtent2D wanted) {
  std::unique_ptr<Swapchain> swapchain(new Swapchain(context));
  if (Result<void> r = swapchain->recreate(wanted); !r) return r.error();
  return swapchain;
}

void Swapchain::destroy_images() {
  VkDevice device = context_.device();
  for (VkImageView view : views_) vkDestroyImageView(device, view, nullptr);
  for (VkSemaphore s : render_finished_) vkDestroySemaphore(device, s, nullptr);
  views_.clear();
  render_finished_.clear();
  images_.clear();
  context_.destroy(depth_);
}

Result<void> Swapchain::recreate(VkExtent2D wanted) {
  VkDevice device = context_.device();
  VkSurfaceCapabilitiesKHR caps;
  PLAYER_VK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(context_.physical_device(), context_.surface(), &caps));
  Result<VkFormat> format = choose_format(context_);
  if (!format) return format.error();
  format_ = *format;
  VkExtent2D extent = caps.currentExtent;
  if (extent.width == 0xFFFFFFFFu) {
    extent.width = std::clamp(wanted.width, caps.minImageExtent.width, caps.maxImageExtent.width);
    extent.height = std::clamp(wanted.height, caps.minImageExtent.height, caps.maxImageExtent.height);
  }
  if (extent.width == 0 || extent.height == 0) return make_error(ErrorCode::invalid_argument, "window is minimised");
  uint32_t image_count = caps.minImageCount + 1;
  if (caps.maxImageCount > 0) image_count = std::min(image_count, caps.maxImageCount);

  VkSwapchainCreateInfoKHR info{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
  info.surface = context_.surface();
  info.minImageCount = image_count;
  info.imageFormat = format_;
  info.imageColorSpace = VK_COLOR_SPACE_SRGB_NONLINEAR_KHR;
  info.imageExtent = extent;
  info.imageArrayLayers = 1;
  info.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
  info.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  info.preTransform = caps.currentTransform;
  info.compositeAlpha = (caps.supportedCompositeAlpha & VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR)
                            ? VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR
                            : VkCompositeAlphaFlagBitsKHR(caps.supportedCompositeAlpha & -caps.supportedCompositeAlpha);
  info.presentMode = VK_PRESENT_MODE_FIFO_KHR;  // always supported
  info.clipped = VK_TRUE;
  info.oldSwapchain = swapchain_;
  VkSwapchainKHR created = VK_NULL_HANDLE;
  PLAYER_VK(vkCreateSwapchainKHR(device, &info, nullptr, &created));
  destroy_images();
  if (swapchain_) vkDestroySwapchainKHR(device, swapchain_, nullptr);
  swapchain_ = created;
  extent_ = extent;

  uint32_t count = 0;
  PLAYER_VK(vkGetSwapchainImagesKHR(device, swapchain_, &count, nullptr));
  images_.resize(count);
  PLAYER_VK(vkGetSwapchainImagesKHR(device, swapchain_, &count, images_.data()));
  for (VkImage image : images_) {
    VkImageViewCreateInfo view_info{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    view_info.image = image;
    view_info.viewType = VK_IMAGE_VIEW_TYPE_2D;
    view_info.format = format_;
    view_info.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    VkImageView view = VK_NULL_HANDLE;
    PLAYER_VK(vkCreateImageView(device, &view_info, nullptr, &view));
    views_.push_back(view);
    VkSemaphoreCreateInfo semaphore_info{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    VkSemaphore semaphore = VK_NULL_HANDLE;
    PLAYER_VK(vkCreateSemaphore(device, &semaphore_info, nullptr, &semaphore));
    render_finished_.push_back(semaphore);
  }
  Result<Image> depth = context_.create_image(extent_, context_.depth_format(), VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                                              VK_IMAGE_ASPECT_DEPTH_BIT);
  if (!depth) return depth.error();
  depth_ = *depth;
  return {};
}

Swapchain::~Swapchain() {
  destroy_images();
  if (swapchain_) vkDestroySwapchainKHR(context_.device(), swapchain_, nullptr);
}

// Exposed for the window loop (the same barrier as the offscreen target's).
void record_depth_to_attachment(VkCommandBuffer cmd, VkImage depth) { depth_to_attachment(cmd, depth); }

}  // namespace coddyac::player
