// The player's own Vulkan objects: instance (with the validation layer on request), the physical
// device, one device with one graphics+compute queue, and small helpers for buffers, images and
// one-off submissions. The runtime's Vulkan module plugs into these; it owns none of them.
//
// Validation messages (warnings and errors) are counted; the player exits non-zero when any
// arrived, which is how tests catch misuse of the API.
#pragma once

#include <coddyac/result.h>
#include <vulkan/vulkan.h>

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace coddyac::player {

std::string vk_result_name(VkResult result);
inline Error vk_error(const char* what, VkResult result) {
  return make_error(ErrorCode::vulkan, std::string(what) + " failed: " + vk_result_name(result));
}

// Returns the error of a failed Vulkan call from the enclosing function (which returns Result).
#define PLAYER_VK(call)                                                                    \
  do {                                                                                     \
    VkResult _player_vk_result = (call);                                                   \
    if (_player_vk_result != VK_SUCCESS) return ::coddyac::player::vk_error(#call, _player_vk_result); \
  } while (0)

struct Buffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize size = 0;
  void* mapped = nullptr;  // host-visible buffers stay mapped
};

struct Image {
  VkImage image = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
  VkFormat format = VK_FORMAT_UNDEFINED;
  VkExtent2D extent{};
};

struct ContextOptions {
  bool validate = false;                          // enable VK_LAYER_KHRONOS_validation
  std::vector<std::string> instance_extensions;   // e.g. what GLFW needs for a surface
  bool presentation = false;                      // enable VK_KHR_swapchain, require present support
  // Creates the window surface once the instance exists (presentation only).
  std::function<VkResult(VkInstance, VkSurfaceKHR*)> create_surface;
};

class VulkanContext {
 public:
  static Result<std::unique_ptr<VulkanContext>> create(const ContextOptions& options);
  ~VulkanContext();
  VulkanContext(const VulkanContext&) = delete;
  VulkanContext& operator=(const VulkanContext&) = delete;

  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physical_device() const { return physical_device_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  uint32_t queue_family() const { return queue_family_; }
  VkSurfaceKHR surface() const { return surface_; }
  VkCommandPool command_pool() const { return command_pool_; }
  const VkPhysicalDeviceProperties& properties() const { return properties_; }
  VkFormat depth_format() const { return depth_format_; }
  bool large_points() const { return large_points_; }
  float max_point_size() const { return max_point_size_; }
  // Nanoseconds per timestamp tick, or 0 when the queue has no timestamps.
  double timestamp_period_ns() const { return timestamp_period_ns_; }


  Result<uint32_t> memory_type(uint32_t type_bits, VkMemoryPropertyFlags flags) const;
  Result<Buffer> create_buffer(VkDeviceSize size, VkBufferUsageFlags usage, bool host_visible) const;
  void destroy(Buffer& buffer) const;
  Result<Image> create_image(VkExtent2D extent, VkFormat format, VkImageUsageFlags usage,
                             VkImageAspectFlags aspect) const;
  void destroy(Image& image) const;
  // Records with `record` into a fresh command buffer, submits it and waits for it to finish.
  Result<void> submit_and_wait(const std::function<void(VkCommandBuffer)>& record) const;
  // Copies bytes into a new device-local buffer (through a staging buffer).
  Result<Buffer> upload_buffer(const void* data, VkDeviceSize size, VkBufferUsageFlags usage) const;

 private:
  VulkanContext() = default;
  Result<void> init(const ContextOptions& options);
  static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                   VkDebugUtilsMessageTypeFlagsEXT types,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                   void* user);

  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkSurfaceKHR surface_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_device_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t queue_family_ = 0;
  VkCommandPool command_pool_ = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties properties_{};
  VkPhysicalDeviceMemoryProperties memory_properties_{};
  VkFormat depth_format_ = VK_FORMAT_UNDEFINED;
  bool large_points_ = false;
  float max_point_size_ = 1.0f;
  double timestamp_period_ns_ = 0.0;
};

// Validation messages (warning or error severity) received so far by any context of this
// process, including those reported while a context is destroyed.
uint32_t validation_message_count();

// Transitions an image's layout with a full pipeline barrier on the given stages.
void image_barrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, VkImageLayout from,
                   VkImageLayout to, VkPipelineStageFlags2 src_stage, VkAccessFlags2 src_access,
                   VkPipelineStageFlags2 dst_stage, VkAccessFlags2 dst_access);

}  // namespace coddyac::player
