// Small Vulkan helpers shared by the module: VkResult -> Error, buffers with their own memory.
#pragma once

#include <coddyac/result.h>
#include <vulkan/vulkan.h>

#include <cstdint>
#include <string>

namespace coddyac::vk {

// An Error naming the call that failed and its VkResult.
Error vulkan_error(const char* what, VkResult result);

#define CODDYAC_VK(call)                                              \
  do {                                                                \
    const VkResult _coddyac_vk = (call);                              \
    if (_coddyac_vk != VK_SUCCESS) return vulkan_error(#call, _coddyac_vk); \
  } while (0)

enum class MemoryKind {
  device_local,  // GPU only (falls back to anything the buffer accepts)
  host_visible,  // mapped, coherent; device-local too where the device offers it
  host_readback, // mapped, coherent; preferably cached (for downloads)
};

// A buffer with a dedicated allocation. Movable; destroy() frees it (the owner calls it).
struct Buffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize size = 0;           // as requested
  VkDeviceSize allocated = 0;      // as allocated (what memory reports count)
  void* mapped = nullptr;          // for host-visible kinds

  void destroy(VkDevice device);
};

Result<Buffer> create_buffer(VkPhysicalDevice physical_device, VkDevice device, VkDeviceSize size,
                             VkBufferUsageFlags usage, MemoryKind kind);

// A Vulkan info struct with its sType set and everything else zero.
template <class T>
T vk_struct(VkStructureType type) {
  T value{};
  value.sType = type;
  return value;
}

inline VkDeviceSize align_up(VkDeviceSize value, VkDeviceSize alignment) {
  return alignment <= 1 ? value : (value + alignment - 1) / alignment * alignment;
}

}  // namespace coddyac::vk
