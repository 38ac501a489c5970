#include "vulkan/vulkan_util.h"

#include <vector>

namespace coddyac::vk {

Error vulkan_error(const char* what, VkResult result) {
  const ErrorCode code = (result == VK_ERROR_OUT_OF_HOST_MEMORY || result == VK_ERROR_OUT_OF_DEVICE_MEMORY)
                             ? ErrorCode::out_of_memory
                             : ErrorCode::vulkan;
  return make_error(code, std::string(what) + " failed with VkResult " + std::to_string(int(result)));
}

void Buffer::destroy(VkDevice device) {
  if (buffer != VK_NULL_HANDLE) vkDestroyBuffer(device, buffer, nullptr);
  if (memory != VK_NULL_HANDLE) vkFreeMemory(device, memory, nullptr);  // unmaps implicitly
  *this = Buffer{};
}

namespace {

// The memory types a buffer may use, best first: those with every preferred flag, then those with
// the required ones only (each group in the driver's order, which lists faster types first).
std::vector<uint32_t> memory_type_candidates(const VkPhysicalDeviceMemoryProperties& properties, uint32_t allowed,
                                             VkMemoryPropertyFlags required, VkMemoryPropertyFlags preferred) {
  std::vector<uint32_t> best, rest;
  for (uint32_t i = 0; i < properties.memoryTypeCount && i < 32; ++i) {
    if (!(allowed & (1u << i))) continue;
    const VkMemoryPropertyFlags flags = properties.memoryTypes[i].propertyFlags;
    if ((flags & required) != required) continue;
    ((flags & preferred) == preferred ? best : rest).push_back(i);
  }
  best.insert(best.end(), rest.begin(), rest.end());
  return best;
}

}  // namespace

Result<Buffer> create_buffer(VkPhysicalDevice physical_device, VkDevice device, VkDeviceSize size,
                             VkBufferUsageFlags usage, MemoryKind kind) {
  Buffer out;
  out.size = size;
  auto info = vk_struct<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);
  info.size = size == 0 ? 4 : size;
  info.usage = usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  CODDYAC_VK(vkCreateBuffer(device, &info, nullptr, &out.buffer));

  VkMemoryRequirements requirements;
  vkGetBufferMemoryRequirements(device, out.buffer, &requirements);
  VkPhysicalDeviceMemoryProperties properties;
  vkGetPhysicalDeviceMemoryProperties(physical_device, &properties);
  VkMemoryPropertyFlags required = 0, preferred = 0;
  switch (kind) {
    case MemoryKind::device_local: preferred = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT; break;
    case MemoryKind::host_visible:
      required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
      preferred = required | VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
      break;
    case MemoryKind::host_readback:
      required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
      preferred = required | VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
      break;
  }
  const std::vector<uint32_t> types = memory_type_candidates(properties, requirements.memoryTypeBits, required, preferred);
  if (types.empty()) {
    out.destroy(device);
    return make_error(ErrorCode::unsupported, "no Vulkan memory type fits a buffer of " + std::to_string(size) + " bytes");
  }
  // A full heap (the small device-local, host-visible window of a GPU without resizable BAR) is
  // not the end: the next type that fits is tried, down to plain host memory.
  auto allocate = vk_struct<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
  allocate.allocationSize = requirements.size;
  VkResult allocated = VK_ERROR_OUT_OF_DEVICE_MEMORY;
  for (uint32_t type : types) {
    allocate.memoryTypeIndex = type;
    allocated = vkAllocateMemory(device, &allocate, nullptr, &out.memory);
    if (allocated != VK_ERROR_OUT_OF_DEVICE_MEMORY && allocated != VK_ERROR_OUT_OF_HOST_MEMORY) break;
  }
  if (allocated != VK_SUCCESS) {
    out.memory = VK_NULL_HANDLE;
    out.destroy(device);
    return vulkan_error("vkAllocateMemory", allocated);
  }
  out.allocated = requirements.size;
  if (VkResult r = vkBindBufferMemory(device, out.buffer, out.memory, 0); r != VK_SUCCESS) {
    out.destroy(device);
    return vulkan_error("vkBindBufferMemory", r);
  }
  if (kind != MemoryKind::device_local) {
    if (VkResult r = vkMapMemory(device, out.memory, 0, VK_WHOLE_SIZE, 0, &out.mapped); r != VK_SUCCESS) {
      out.destroy(device);
      return vulkan_error("vkMapMemory", r);
    }
  }
  return out;
}

}  // namespace coddyac::vk
