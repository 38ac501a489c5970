// HeadlessContext: a Vulkan instance, device and graphics+compute queue without a window, with
// the validation layer and a counting debug messenger when asked.
#include <coddyac/vulkan.h>

#include "vulkan/vulkan_util.h"

#include <cstring>
#include <mutex>

namespace coddyac::vk {

struct HeadlessContext::Impl {
  HeadlessOptions options;
  DeviceContext context;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  VkCommandPool command_pool = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;
  std::string device_name;

  mutable std::mutex messages_mutex;  // the callback may run on driver threads
  std::vector<std::string> messages;

  ~Impl() {
    if (context.device) {
      vkDeviceWaitIdle(context.device);
      if (fence) vkDestroyFence(context.device, fence, nullptr);
      if (command_pool) vkDestroyCommandPool(context.device, command_pool, nullptr);
      vkDestroyDevice(context.device, nullptr);
    }
    if (messenger) {
      auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(context.instance, "vkDestroyDebugUtilsMessengerEXT"));
      if (destroy) destroy(context.instance, messenger, nullptr);
    }
    if (context.instance) vkDestroyInstance(context.instance, nullptr);
  }

  static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                   VkDebugUtilsMessageTypeFlagsEXT,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
    auto* self = static_cast<Impl*>(user);
    const bool counted = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ||
                         (self->options.count_warnings && (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT));
    if (counted) {
      std::lock_guard lock(self->messages_mutex);
      self->messages.emplace_back(data && data->pMessage ? data->pMessage : "(no message)");
    }
    return VK_FALSE;
  }
};

namespace {

bool has_layer(const char* name) {
  uint32_t count = 0;
  vkEnumerateInstanceLayerProperties(&count, nullptr);
  std::vector<VkLayerProperties> layers(count);
  vkEnumerateInstanceLayerProperties(&count, layers.data());
  for (const VkLayerProperties& layer : layers)
    if (std::strcmp(layer.layerName, name) == 0) return true;
  return false;
}

}  // namespace

HeadlessContext::HeadlessContext(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
HeadlessContext::~HeadlessContext() = default;

Result<std::unique_ptr<HeadlessContext>> HeadlessContext::create(const HeadlessOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  static const char* kValidation = "VK_LAYER_KHRONOS_validation";
  if (options.validation && !has_layer(kValidation))
    return make_error(ErrorCode::unsupported, "Vulkan validation layer VK_LAYER_KHRONOS_validation is not installed");

  auto app = vk_struct<VkApplicationInfo>(VK_STRUCTURE_TYPE_APPLICATION_INFO);
  app.pApplicationName = "coddyac";
  app.pEngineName = "coddyac";
  app.apiVersion = VK_API_VERSION_1_1;
  auto messenger_info = vk_struct<VkDebugUtilsMessengerCreateInfoEXT>(VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT);
  messenger_info.messageSeverity =
      VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  messenger_info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                               VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  messenger_info.pfnUserCallback = &Impl::on_message;
  messenger_info.pUserData = impl.get();

  const char* extensions[] = {VK_EXT_DEBUG_UTILS_EXTENSION_NAME};
  auto instance_info = vk_struct<VkInstanceCreateInfo>(VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO);
  instance_info.pApplicationInfo = &app;
  if (options.validation) {
    instance_info.enabledLayerCount = 1;
    instance_info.ppEnabledLayerNames = &kValidation;
    instance_info.enabledExtensionCount = 1;
    instance_info.ppEnabledExtensionNames = extensions;
    instance_info.pNext = &messenger_info;  // also reports problems of vkCreateInstance itself
  }
  CODDYAC_VK(vkCreateInstance(&instance_info, nullptr, &impl->context.instance));
  if (options.validation) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(impl->context.instance, "vkCreateDebugUtilsMessengerEXT"));
    if (!create) return make_error(ErrorCode::unsupported, "VK_EXT_debug_utils is not available");
    CODDYAC_VK(create(impl->context.instance, &messenger_info, nullptr, &impl->messenger));
  }

  uint32_t device_count = 0;
  CODDYAC_VK(vkEnumeratePhysicalDevices(impl->context.instance, &device_count, nullptr));
  std::vector<VkPhysicalDevice> devices(device_count);
  CODDYAC_VK(vkEnumeratePhysicalDevices(impl->context.instance, &device_count, devices.data()));
  for (VkPhysicalDevice device : devices) {
    VkPhysicalDeviceProperties properties;
    vkGetPhysicalDeviceProperties(device, &properties);
    if (properties.apiVersion < VK_API_VERSION_1_1) continue;
    if (!options.device_name_contains.empty() &&
        std::string(properties.deviceName).find(options.device_name_contains) == std::string::npos)
      continue;
    uint32_t family_count = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(device, &family_count, nullptr);
    std::vector<VkQueueFamilyProperties> families(family_count);
    vkGetPhysicalDeviceQueueFamilyProperties(device, &family_count, families.data());
    for (uint32_t f = 0; f < family_count; ++f) {
      const VkQueueFlags needed = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
      if ((families[f].queueFlags & needed) == needed && families[f].queueCount > 0) {
        impl->context.physical_device = device;
        impl->context.queue_family_index = f;
        impl->device_name = properties.deviceName;
        break;
      }
    }
    if (impl->context.physical_device) break;
  }
  if (!impl->context.physical_device)
    return make_error(ErrorCode::unsupported, "no Vulkan 1.1 device with a graphics+compute queue" +
                                                  (options.device_name_contains.empty()
                                                       ? std::string()
                                                       : " named like '" + options.device_name_contains + "'"));

  const float priority = 1.0f;
  auto queue_info = vk_struct<VkDeviceQueueCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO);
  queue_info.queueFamilyIndex = impl->context.queue_family_index;
  queue_info.queueCount = 1;
  queue_info.pQueuePriorities = &priority;
  auto device_info = vk_struct<VkDeviceCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO);
  device_info.queueCreateInfoCount = 1;
  device_info.pQueueCreateInfos = &queue_info;
  CODDYAC_VK(vkCreateDevice(impl->context.physical_device, &device_info, nullptr, &impl->context.device));
  vkGetDeviceQueue(impl->context.device, impl->context.queue_family_index, 0, &impl->context.queue);

  auto pool_info = vk_struct<VkCommandPoolCreateInfo>(VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO);
  pool_info.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
  pool_info.queueFamilyIndex = impl->context.queue_family_index;
  CODDYAC_VK(vkCreateCommandPool(impl->context.device, &pool_info, nullptr, &impl->command_pool));
  auto fence_info = vk_struct<VkFenceCreateInfo>(VK_STRUCTURE_TYPE_FENCE_CREATE_INFO);
  CODDYAC_VK(vkCreateFence(impl->context.device, &fence_info, nullptr, &impl->fence));
  return std::unique_ptr<HeadlessContext>(new HeadlessContext(std::move(impl)));
}

const DeviceContext& HeadlessContext::context() const { return impl_->context; }
std::string HeadlessContext::device_name() const { return impl_->device_name; }

Result<void> HeadlessContext::submit_and_wait(const std::function<void(VkCommandBuffer)>& record) {
  Impl& s = *impl_;
  auto allocate = vk_struct<VkCommandBufferAllocateInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO);
  allocate.commandPool = s.command_pool;
  allocate.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  allocate.commandBufferCount = 1;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  CODDYAC_VK(vkAllocateCommandBuffers(s.context.device, &allocate, &cmd));
  struct Release {
    Impl& s;
    VkCommandBuffer cmd;
    ~Release() { vkFreeCommandBuffers(s.context.device, s.command_pool, 1, &cmd); }
  } release{s, cmd};

  auto begin = vk_struct<VkCommandBufferBeginInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO);
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  CODDYAC_VK(vkBeginCommandBuffer(cmd, &begin));
  record(cmd);
  CODDYAC_VK(vkEndCommandBuffer(cmd));
  auto submit = vk_struct<VkSubmitInfo>(VK_STRUCTURE_TYPE_SUBMIT_INFO);
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cmd;
  CODDYAC_VK(vkResetFences(s.context.device, 1, &s.fence));
  CODDYAC_VK(vkQueueSubmit(s.context.queue, 1, &submit, s.fence));
  CODDYAC_VK(vkWaitForFences(s.context.device, 1, &s.fence, VK_TRUE, UINT64_MAX));
  return {};
}

Result<std::vector<uint8_t>> HeadlessContext::download(VkBuffer buffer, VkDeviceSize offset, VkDeviceSize size) {
  Impl& s = *impl_;
  Result<Buffer> staging = create_buffer(s.context.physical_device, s.context.device, size,
                                         VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryKind::host_readback);
  if (!staging) return staging.error();
  Buffer host = staging.value();
  Result<void> done = submit_and_wait([&](VkCommandBuffer cmd) {
    if (size == 0) return;
    VkBufferCopy region{offset, 0, size};
    vkCmdCopyBuffer(cmd, buffer, host.buffer, 1, &region);
    auto barrier = vk_struct<VkMemoryBarrier>(VK_STRUCTURE_TYPE_MEMORY_BARRIER);
    barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &barrier, 0, nullptr, 0,
                         nullptr);
  });
  std::vector<uint8_t> out;
  if (done) {
    out.resize(size);
    if (size) std::memcpy(out.data(), host.mapped, size);
  }
  host.destroy(s.context.device);
  if (!done) return done.error();
  return out;
}

uint32_t HeadlessContext::validation_message_count() const {
  std::lock_guard lock(impl_->messages_mutex);
  return uint32_t(impl_->messages.size());
}

std::vector<std::string> HeadlessContext::validation_messages() const {
  std::lock_guard lock(impl_->messages_mutex);
  return impl_->messages;
}

}  // namespace coddyac::vk
