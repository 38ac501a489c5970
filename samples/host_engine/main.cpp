// coddyac-host-engine: how Coddyac plugs into an engine that owns its Vulkan objects.
//
// The first half of this file is a minimal "engine": its own instance, device, queue, command
// pool, two frames in flight, an offscreen colour + depth target and a graphics pipeline that
// draws an indexed vertex buffer. Nothing in it knows about Coddyac. main() then adds Coddyac
// in the lines marked `// [coddyac]` (the lines docs/integration.md quotes): open the cooked
// asset, create a Player on the engine's device, and each frame advance/update/record the
// compute pass and draw the player's vertex buffer with the engine's pipeline.
//
// Headless (no window), so it runs on lavapipe in CI. After the last frame it reads the image
// back and fails (exit 1) when nothing but background was drawn, or, with --validate, when the
// validation layer reported any warning or error.
#include <coddyac/asset.h>
#include <coddyac/vulkan.h>  // [coddyac] the runtime's Vulkan module (links coddyac::vulkan)

#include "host_engine.frag.spv.h"
#include "host_engine.vert.spv.h"

#include <vulkan/vulkan.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace {

constexpr const char* kUsage =
    "usage: coddyac-host-engine ASSET.cmp [--frames N] [--clip NAME] [--validate] [--output IMAGE.ppm]\n"
    "  Plays clip 0 (or NAME) of ASSET.cmp for N frames (default 60) at 60 Hz into an offscreen image\n"
    "  and checks that the mesh was drawn. --validate enables VK_LAYER_KHRONOS_validation and fails\n"
    "  on any warning or error it reports.\n";

constexpr uint32_t kWidth = 256;
constexpr uint32_t kHeight = 256;
constexpr uint32_t kFramesInFlight = 2;
constexpr VkFormat kColorFormat = VK_FORMAT_R8G8B8A8_UNORM;
constexpr VkFormat kDepthFormat = VK_FORMAT_D16_UNORM;  // the one depth format every device supports
constexpr std::array<float, 4> kBackground{0.1f, 0.1f, 0.12f, 1.0f};

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "coddyac-host-engine: %s\n", what.c_str());
  std::exit(1);
}

int usage_error(const std::string& what) {
  std::fprintf(stderr, "coddyac-host-engine: %s\n%s", what.c_str(), kUsage);
  return 2;
}

void check(VkResult result, const char* call) {
  if (result != VK_SUCCESS) fail(std::string(call) + " failed (VkResult " + std::to_string(int(result)) + ")");
}

std::atomic<uint32_t> g_validation_messages{0};

VKAPI_ATTR VkBool32 VKAPI_CALL on_validation_message(VkDebugUtilsMessageSeverityFlagBitsEXT /*severity*/,
                                                     VkDebugUtilsMessageTypeFlagsEXT /*types*/,
                                                     const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                     void* /*user*/) {
  g_validation_messages.fetch_add(1);
  std::fprintf(stderr, "coddyac-host-engine: validation: %s\n", data->pMessage);
  return VK_FALSE;
}

// Column-major 4x4 matrix, as GLSL reads a mat4 push constant.
using Mat4 = std::array<float, 16>;

// An orthographic camera that frames an axis-aligned box, seen from a little above and to the side.
Mat4 framing_camera(const std::array<float, 3>& lo, const std::array<float, 3>& hi) {
  const float yaw = 0.5f, pitch = 0.35f;
  const float cy = std::cos(yaw), sy = std::sin(yaw), cp = std::cos(pitch), sp = std::sin(pitch);
  // Rows of R = Rx(pitch) * Ry(yaw).
  const float r[3][3] = {{cy, 0, sy}, {sp * sy, cp, -sp * cy}, {-cp * sy, sp, cp * cy}};
  float center[3], radius_sq = 0;
  for (int i = 0; i < 3; ++i) {
    center[i] = 0.5f * (lo[size_t(i)] + hi[size_t(i)]);
    const float half = 0.5f * (hi[size_t(i)] - lo[size_t(i)]);
    radius_sq += half * half;
  }
  const float radius = std::max(std::sqrt(radius_sq), 1e-6f) * 1.05f;
  // x right, y down (Vulkan clip space), depth 0.5 -/+ half a radius: nearer is smaller.
  const float scale[3] = {1 / radius, -1 / radius, -0.5f / radius};
  const float offset[3] = {0, 0, 0.5f};
  Mat4 m{};
  for (int row = 0; row < 3; ++row) {
    float dot_center = 0;
    for (int col = 0; col < 3; ++col) {
      m[size_t(col * 4 + row)] = scale[row] * r[row][col];
      dot_center += r[row][col] * center[col];
    }
    m[size_t(12 + row)] = offset[row] - scale[row] * dot_center;
  }
  m[15] = 1;
  return m;
}

// ----------------------------------------------------------------------------------------------
// The engine. Everything a Vulkan renderer has before it hears of Coddyac.

struct Image {
  VkImage image = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
};

struct Frame {  // one frame in flight
  VkCommandBuffer commands = VK_NULL_HANDLE;
  VkFence done = VK_NULL_HANDLE;
};

class Engine {
 public:
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physical_device = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  uint32_t queue_family = 0;

  void init(bool validate) {
    create_instance(validate);
    pick_device();
    create_device();
    create_targets();
    create_pipeline();
    create_frames();
  }

  // Waits until the slot's previous submission finished, then starts recording its commands.
  VkCommandBuffer begin_frame(uint32_t slot) {
    Frame& frame = frames_[slot];
    check(vkWaitForFences(device, 1, &frame.done, VK_TRUE, UINT64_MAX), "vkWaitForFences");
    check(vkResetFences(device, 1, &frame.done), "vkResetFences");
    check(vkResetCommandBuffer(frame.commands, 0), "vkResetCommandBuffer");
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    check(vkBeginCommandBuffer(frame.commands, &begin), "vkBeginCommandBuffer");
    return frame.commands;
  }

  // Starts the render pass and binds the mesh pipeline with a camera framing [lo, hi].
  void begin_scene(VkCommandBuffer commands, const Mat4& view_projection) {
    VkClearValue clear[2];
    clear[0].color = {{kBackground[0], kBackground[1], kBackground[2], kBackground[3]}};
    clear[1].depthStencil = {1.0f, 0};
    VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    begin.renderPass = render_pass_;
    begin.framebuffer = framebuffer_;
    begin.renderArea = {{0, 0}, {kWidth, kHeight}};
    begin.clearValueCount = 2;
    begin.pClearValues = clear;
    vkCmdBeginRenderPass(commands, &begin, VK_SUBPASS_CONTENTS_INLINE);
    vkCmdBindPipeline(commands, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_);
    vkCmdPushConstants(commands, pipeline_layout_, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(Mat4),
                       view_projection.data());
  }

  // The engine's ordinary mesh draw: a vertex buffer (position, normal) and 32-bit indices.
  void draw_mesh(VkCommandBuffer commands, VkBuffer vertices, VkBuffer indices, uint32_t index_count) {
    const VkDeviceSize offset = 0;
    vkCmdBindVertexBuffers(commands, 0, 1, &vertices, &offset);
    vkCmdBindIndexBuffer(commands, indices, 0, VK_INDEX_TYPE_UINT32);
    vkCmdDrawIndexed(commands, index_count, 1, 0, 0, 0);
  }

  // Ends the render pass; with `read_back`, also copies the image to the host-visible buffer.
  void end_frame(uint32_t slot, bool read_back) {
    Frame& frame = frames_[slot];
    vkCmdEndRenderPass(frame.commands);
    if (read_back) {
      VkBufferImageCopy region{};
      region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      region.imageExtent = {kWidth, kHeight, 1};
      vkCmdCopyImageToBuffer(frame.commands, color_.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback_, 1,
                             &region);
      VkMemoryBarrier to_host{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
      to_host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
      to_host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
      vkCmdPipelineBarrier(frame.commands, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1,
                           &to_host, 0, nullptr, 0, nullptr);
    }
    check(vkEndCommandBuffer(frame.commands), "vkEndCommandBuffer");
    VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &frame.commands;
    check(vkQueueSubmit(queue, 1, &submit, frame.done), "vkQueueSubmit");
  }

  void wait_idle() { check(vkDeviceWaitIdle(device), "vkDeviceWaitIdle"); }

  // RGBA8 pixels of the last read back frame (valid after wait_idle()).
  const uint8_t* pixels() const { return static_cast<const uint8_t*>(readback_mapped_); }

  void destroy() {
    if (!device) return;
    vkDeviceWaitIdle(device);
    for (Frame& frame : frames_) vkDestroyFence(device, frame.done, nullptr);
    vkDestroyCommandPool(device, command_pool_, nullptr);
    vkDestroyPipeline(device, pipeline_, nullptr);
    vkDestroyPipelineLayout(device, pipeline_layout_, nullptr);
    vkDestroyFramebuffer(device, framebuffer_, nullptr);
    vkDestroyRenderPass(device, render_pass_, nullptr);
    for (Image* image : {&color_, &depth_}) {
      vkDestroyImageView(device, image->view, nullptr);
      vkDestroyImage(device, image->image, nullptr);
      vkFreeMemory(device, image->memory, nullptr);
    }
    vkDestroyBuffer(device, readback_, nullptr);
    vkFreeMemory(device, readback_memory_, nullptr);
    vkDestroyDevice(device, nullptr);
    if (messenger_) {
      auto destroy_messenger = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
      if (destroy_messenger) destroy_messenger(instance, messenger_, nullptr);
    }
    vkDestroyInstance(instance, nullptr);
    device = VK_NULL_HANDLE;
  }

 private:
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDeviceMemoryProperties memory_properties_{};
  Image color_, depth_;
  VkBuffer readback_ = VK_NULL_HANDLE;
  VkDeviceMemory readback_memory_ = VK_NULL_HANDLE;
  void* readback_mapped_ = nullptr;
  VkRenderPass render_pass_ = VK_NULL_HANDLE;
  VkFramebuffer framebuffer_ = VK_NULL_HANDLE;
  VkPipelineLayout pipeline_layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  VkCommandPool command_pool_ = VK_NULL_HANDLE;
  std::array<Frame, kFramesInFlight> frames_{};

  void create_instance(bool validate) {
    VkDebugUtilsMessengerCreateInfoEXT messenger_info{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messenger_info.messageSeverity =
        VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messenger_info.messageType =
        VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT;
    messenger_info.pfnUserCallback = &on_validation_message;
    const char* layer = "VK_LAYER_KHRONOS_validation";
    const char* extension = VK_EXT_DEBUG_UTILS_EXTENSION_NAME;

    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "coddyac-host-engine";
    app.apiVersion = VK_API_VERSION_1_1;  // what Coddyac needs
    VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    info.pApplicationInfo = &app;
    if (validate) {
      info.pNext = &messenger_info;  // also reports vkCreateInstance / vkDestroyInstance
      info.enabledLayerCount = 1;
      info.ppEnabledLayerNames = &layer;
      info.enabledExtensionCount = 1;
      info.ppEnabledExtensionNames = &extension;
    }
    check(vkCreateInstance(&info, nullptr, &instance), "vkCreateInstance");
    if (validate) {
      auto create_messenger = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT"));
      if (!create_messenger) fail("vkCreateDebugUtilsMessengerEXT is missing");
      check(create_messenger(instance, &messenger_info, nullptr, &messenger_), "vkCreateDebugUtilsMessengerEXT");
    }
  }

  // The first Vulkan 1.1 device with a queue family that does graphics and compute.
  void pick_device() {
    uint32_t count = 0;
    check(vkEnumeratePhysicalDevices(instance, &count, nullptr), "vkEnumeratePhysicalDevices");
    std::vector<VkPhysicalDevice> devices(count);
    check(vkEnumeratePhysicalDevices(instance, &count, devices.data()), "vkEnumeratePhysicalDevices");
    for (VkPhysicalDevice candidate : devices) {
      VkPhysicalDeviceProperties properties;
      vkGetPhysicalDeviceProperties(candidate, &properties);
      if (properties.apiVersion < VK_API_VERSION_1_1) continue;
      uint32_t family_count = 0;
      vkGetPhysicalDeviceQueueFamilyProperties(candidate, &family_count, nullptr);
      std::vector<VkQueueFamilyProperties> families(family_count);
      vkGetPhysicalDeviceQueueFamilyProperties(candidate, &family_count, families.data());
      for (uint32_t i = 0; i < family_count; ++i) {
        const VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
        if ((families[i].queueFlags & need) == need) {
          physical_device = candidate;
          queue_family = i;
          std::printf("device: %s\n", properties.deviceName);
          vkGetPhysicalDeviceMemoryProperties(physical_device, &memory_properties_);
          return;
        }
      }
    }
    fail("no Vulkan 1.1 device with a graphics + compute queue");
  }

  void create_device() {
    const float priority = 1.0f;
    VkDeviceQueueCreateInfo queue_info{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    queue_info.queueFamilyIndex = queue_family;
    queue_info.queueCount = 1;
    queue_info.pQueuePriorities = &priority;
    VkDeviceCreateInfo info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    info.queueCreateInfoCount = 1;
    info.pQueueCreateInfos = &queue_info;
    check(vkCreateDevice(physical_device, &info, nullptr, &device), "vkCreateDevice");
    vkGetDeviceQueue(device, queue_family, 0, &queue);
  }

  uint32_t memory_type(uint32_t type_bits, VkMemoryPropertyFlags wanted) const {
    for (uint32_t i = 0; i < memory_properties_.memoryTypeCount; ++i)
      if ((type_bits & (1u << i)) && (memory_properties_.memoryTypes[i].propertyFlags & wanted) == wanted) return i;
    fail("no memory type with properties " + std::to_string(wanted));
  }

  VkDeviceMemory allocate(const VkMemoryRequirements& requirements, VkMemoryPropertyFlags wanted) {
    VkMemoryAllocateInfo info{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    info.allocationSize = requirements.size;
    info.memoryTypeIndex = memory_type(requirements.memoryTypeBits, wanted);
    VkDeviceMemory memory = VK_NULL_HANDLE;
    check(vkAllocateMemory(device, &info, nullptr, &memory), "vkAllocateMemory");
    return memory;
  }

  Image create_image(VkFormat format, VkImageUsageFlags usage, VkImageAspectFlags aspect) {
    Image image;
    VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    info.imageType = VK_IMAGE_TYPE_2D;
    info.format = format;
    info.extent = {kWidth, kHeight, 1};
    info.mipLevels = 1;
    info.arrayLayers = 1;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.tiling = VK_IMAGE_TILING_OPTIMAL;
    info.usage = usage;
    info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    check(vkCreateImage(device, &info, nullptr, &image.image), "vkCreateImage");
    VkMemoryRequirements requirements;
    vkGetImageMemoryRequirements(device, image.image, &requirements);
    image.memory = allocate(requirements, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    check(vkBindImageMemory(device, image.image, image.memory, 0), "vkBindImageMemory");
    VkImageViewCreateInfo view{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    view.image = image.image;
    view.viewType = VK_IMAGE_VIEW_TYPE_2D;
    view.format = format;
    view.subresourceRange = {aspect, 0, 1, 0, 1};
    check(vkCreateImageView(device, &view, nullptr, &image.view), "vkCreateImageView");
    return image;
  }

  // Colour + depth images, the render pass and framebuffer, and the read-back buffer.
  void create_targets() {
    color_ = create_image(kColorFormat, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                          VK_IMAGE_ASPECT_COLOR_BIT);
    depth_ = create_image(kDepthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_ASPECT_DEPTH_BIT);

    VkAttachmentDescription attachments[2]{};
    attachments[0].format = kColorFormat;
    attachments[0].samples = VK_SAMPLE_COUNT_1_BIT;
    attachments[0].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    attachments[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    attachments[0].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    attachments[0].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    attachments[0].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    attachments[0].finalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    attachments[1] = attachments[0];
    attachments[1].format = kDepthFormat;
    attachments[1].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    attachments[1].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    VkAttachmentReference color_ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkAttachmentReference depth_ref{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    VkSubpassDescription subpass{};
    subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    subpass.colorAttachmentCount = 1;
    subpass.pColorAttachments = &color_ref;
    subpass.pDepthStencilAttachment = &depth_ref;
    // Both frames in flight render into the same images: order each frame's writes after the
    // previous frame's writes and its read-back copy, and make the last write visible to the copy.
    VkSubpassDependency dependencies[2]{};
    dependencies[0].srcSubpass = VK_SUBPASS_EXTERNAL;
    dependencies[0].dstSubpass = 0;
    dependencies[0].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT |
                                   VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
    dependencies[0].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    dependencies[0].dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT |
                                   VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT |
                                   VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
    dependencies[0].dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT |
                                    VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT |
                                    VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    dependencies[1].srcSubpass = 0;
    dependencies[1].dstSubpass = VK_SUBPASS_EXTERNAL;
    dependencies[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    dependencies[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    dependencies[1].dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
    dependencies[1].dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
    VkRenderPassCreateInfo pass{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    pass.attachmentCount = 2;
    pass.pAttachments = attachments;
    pass.subpassCount = 1;
    pass.pSubpasses = &subpass;
    pass.dependencyCount = 2;
    pass.pDependencies = dependencies;
    check(vkCreateRenderPass(device, &pass, nullptr, &render_pass_), "vkCreateRenderPass");

    VkImageView views[2] = {color_.view, depth_.view};
    VkFramebufferCreateInfo framebuffer{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    framebuffer.renderPass = render_pass_;
    framebuffer.attachmentCount = 2;
    framebuffer.pAttachments = views;
    framebuffer.width = kWidth;
    framebuffer.height = kHeight;
    framebuffer.layers = 1;
    check(vkCreateFramebuffer(device, &framebuffer, nullptr, &framebuffer_), "vkCreateFramebuffer");

    VkBufferCreateInfo buffer{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    buffer.size = VkDeviceSize(kWidth) * kHeight * 4;
    buffer.usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    check(vkCreateBuffer(device, &buffer, nullptr, &readback_), "vkCreateBuffer");
    VkMemoryRequirements requirements;
    vkGetBufferMemoryRequirements(device, readback_, &requirements);
    readback_memory_ =
        allocate(requirements, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    check(vkBindBufferMemory(device, readback_, readback_memory_, 0), "vkBindBufferMemory");
    check(vkMapMemory(device, readback_memory_, 0, VK_WHOLE_SIZE, 0, &readback_mapped_), "vkMapMemory");
  }

  VkShaderModule shader_module(const uint32_t* code, size_t bytes) {
    VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    info.codeSize = bytes;
    info.pCode = code;
    VkShaderModule module = VK_NULL_HANDLE;
    check(vkCreateShaderModule(device, &info, nullptr, &module), "vkCreateShaderModule");
    return module;
  }

  // A mesh pipeline for vertices of (vec3 position, vec3 normal), depth tested, no culling.
  void create_pipeline() {
    VkPushConstantRange push{VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(Mat4)};
    VkPipelineLayoutCreateInfo layout{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    layout.pushConstantRangeCount = 1;
    layout.pPushConstantRanges = &push;
    check(vkCreatePipelineLayout(device, &layout, nullptr, &pipeline_layout_), "vkCreatePipelineLayout");

    VkShaderModule vert = shader_module(host_engine_vert_spv, sizeof host_engine_vert_spv);
    VkShaderModule frag = shader_module(host_engine_frag_spv, sizeof host_engine_frag_spv);
    VkPipelineShaderStageCreateInfo stages[2]{};
    stages[0].sType = stages[1].sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
    stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
    stages[0].module = vert;
    stages[0].pName = "main";
    stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
    stages[1].module = frag;
    stages[1].pName = "main";

    VkVertexInputBindingDescription binding{0, 24, VK_VERTEX_INPUT_RATE_VERTEX};
    VkVertexInputAttributeDescription attributes[2] = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
                                                       {1, 0, VK_FORMAT_R32G32B32_SFLOAT, 12}};
    VkPipelineVertexInputStateCreateInfo vertex_input{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    vertex_input.vertexBindingDescriptionCount = 1;
    vertex_input.pVertexBindingDescriptions = &binding;
    vertex_input.vertexAttributeDescriptionCount = 2;
    vertex_input.pVertexAttributeDescriptions = attributes;
    VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkViewport viewport{0, 0, float(kWidth), float(kHeight), 0, 1};
    VkRect2D scissor{{0, 0}, {kWidth, kHeight}};
    VkPipelineViewportStateCreateInfo viewport_state{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    viewport_state.viewportCount = 1;
    viewport_state.pViewports = &viewport;
    viewport_state.scissorCount = 1;
    viewport_state.pScissors = &scissor;
    VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    raster.polygonMode = VK_POLYGON_MODE_FILL;
    raster.cullMode = VK_CULL_MODE_NONE;
    raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    raster.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo depth{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    depth.depthTestEnable = VK_TRUE;
    depth.depthWriteEnable = VK_TRUE;
    depth.depthCompareOp = VK_COMPARE_OP_LESS;
    VkPipelineColorBlendAttachmentState blend_attachment{};
    blend_attachment.colorWriteMask =
        VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
    VkPipelineColorBlendStateCreateInfo blend{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    blend.attachmentCount = 1;
    blend.pAttachments = &blend_attachment;

    VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    info.stageCount = 2;
    info.pStages = stages;
    info.pVertexInputState = &vertex_input;
    info.pInputAssemblyState = &assembly;
    info.pViewportState = &viewport_state;
    info.pRasterizationState = &raster;
    info.pMultisampleState = &multisample;
    info.pDepthStencilState = &depth;
    info.pColorBlendState = &blend;
    info.layout = pipeline_layout_;
    info.renderPass = render_pass_;
    check(vkCreateGraphicsPipelines(device, VK_NULL_HANDLE, 1, &info, nullptr, &pipeline_), "vkCreateGraphicsPipelines");
    vkDestroyShaderModule(device, vert, nullptr);
    vkDestroyShaderModule(device, frag, nullptr);
  }

  void create_frames() {
    VkCommandPoolCreateInfo pool{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pool.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pool.queueFamilyIndex = queue_family;
    check(vkCreateCommandPool(device, &pool, nullptr, &command_pool_), "vkCreateCommandPool");
    for (Frame& frame : frames_) {
      VkCommandBufferAllocateInfo allocate{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
      allocate.commandPool = command_pool_;
      allocate.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
      allocate.commandBufferCount = 1;
      check(vkAllocateCommandBuffers(device, &allocate, &frame.commands), "vkAllocateCommandBuffers");
      VkFenceCreateInfo fence{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
      fence.flags = VK_FENCE_CREATE_SIGNALED_BIT;  // the first wait on each slot returns at once
      check(vkCreateFence(device, &fence, nullptr, &frame.done), "vkCreateFence");
    }
  }
};

// Pixels that differ from the clear colour (more than rounding).
uint32_t count_drawn_pixels(const uint8_t* rgba) {
  uint32_t drawn = 0;
  for (uint32_t i = 0; i < kWidth * kHeight; ++i) {
    for (int c = 0; c < 3; ++c) {
      if (std::abs(int(rgba[4 * i + uint32_t(c)]) - int(std::lround(kBackground[size_t(c)] * 255))) > 2) {
        ++drawn;
        break;
      }
    }
  }
  return drawn;
}

bool write_ppm(const std::string& path, const uint8_t* rgba) {
  FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) return false;
  std::fprintf(file, "P6\n%u %u\n255\n", kWidth, kHeight);
  for (uint32_t i = 0; i < kWidth * kHeight; ++i) std::fwrite(rgba + 4 * i, 1, 3, file);
  return std::fclose(file) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string asset_path, clip_name, output;
  uint32_t frame_count = 60;
  bool validate = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--frames" && i + 1 < argc) {
      char* end = nullptr;
      const unsigned long n = std::strtoul(argv[++i], &end, 10);
      if (*end || n == 0 || n > 100000) return usage_error("--frames needs a count in 1..100000");
      frame_count = uint32_t(n);
    } else if (arg == "--clip" && i + 1 < argc) {
      clip_name = argv[++i];
    } else if (arg == "--output" && i + 1 < argc) {
      output = argv[++i];
    } else if (arg == "--validate") {
      validate = true;
    } else if (arg == "-h" || arg == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (!arg.empty() && arg[0] != '-' && asset_path.empty()) {
      asset_path = arg;
    } else {
      return usage_error("unexpected argument '" + arg + "'");
    }
  }
  if (asset_path.empty()) return usage_error("no asset");

  Engine engine;
  engine.init(validate);

  // [coddyac] Open the cooked asset (memory-mapped; checks every chunk) and pick a clip.
  coddyac::Result<coddyac::Asset> asset = coddyac::Asset::open_file(asset_path);
  if (!asset) fail(asset_path + ": " + asset.error().describe());
  const int32_t clip = clip_name.empty() ? 0 : asset->find_clip(clip_name);
  if (clip < 0 || uint32_t(clip) >= asset->clips().size()) fail(asset_path + ": no clip '" + clip_name + "'");

  // [coddyac] A Player on the engine's own device: Coddyac creates only buffers, pipelines and
  // [coddyac] descriptor sets on it, and frees released segments after the engine's frames in flight.
  const coddyac::vk::DeviceContext device{engine.instance, engine.physical_device, engine.device, engine.queue,
                                          engine.queue_family};
  coddyac::vk::PlayerOptions options;
  options.gpu.frames_in_flight = kFramesInFlight;
  auto opened = coddyac::vk::Player::open(device, std::move(*asset), options);
  if (!opened) fail("Player::open: " + opened.error().describe());
  std::unique_ptr<coddyac::vk::Player> player = std::move(*opened);
  auto character = player->add_instance({.clip = uint32_t(clip), .time_seconds = 0.0, .speed = 1.0f, .loop = true});
  if (!character) fail("add_instance: " + character.error().describe());

  // [coddyac] Optional: decode the first segment now (blocking) so the first frame is not empty;
  // [coddyac] later segments are decoded ahead of time on the streamer's thread.
  if (auto first = coddyac::sample_clip(player->layout(), uint32_t(clip), 0.0, true)) {
    if (auto decoded = player->streamer().decode_now(first->segment0); !decoded)
      fail("decode: " + decoded.error().describe());
  }

  const coddyac::ClipInfo& clip_info = player->layout().clips[size_t(clip)];
  const Mat4 camera = framing_camera(clip_info.bounds_min, clip_info.bounds_max);
  const double dt = 1.0 / 60.0;
  for (uint32_t frame = 0; frame < frame_count; ++frame) {
    const uint32_t slot = frame % kFramesInFlight;
    VkCommandBuffer commands = engine.begin_frame(slot);  // waited for this slot's fence

    if (frame > 0) player->advance(dt);                   // [coddyac] move every instance's clock
    if (auto updated = player->update(); !updated)        // [coddyac] after the fence: upload/release segments
      fail("update: " + updated.error().describe());
    player->record(commands);                             // [coddyac] compute pass, outside the render pass

    engine.begin_scene(commands, camera);
    if (player->has_frame(*character))                    // [coddyac] draw its vertex buffer like any mesh
      engine.draw_mesh(commands, player->vertex_buffer(*character), player->index_buffer(), player->index_count());
    engine.end_frame(slot, frame + 1 == frame_count);
  }
  engine.wait_idle();

  const coddyac::vk::Player::Stats stats = player->stats();
  std::printf("frames: %u, shown %llu, stale %llu, partial %llu; segments uploaded %llu, released %llu; "
              "GPU memory %llu bytes\n",
              frame_count, (unsigned long long)stats.frames_shown, (unsigned long long)stats.frames_stale,
              (unsigned long long)stats.frames_partial, (unsigned long long)stats.segments_uploaded,
              (unsigned long long)stats.segments_released, (unsigned long long)stats.gpu.total());
  const uint32_t drawn = count_drawn_pixels(engine.pixels());
  std::printf("drawn pixels: %u of %u\n", drawn, kWidth * kHeight);
  if (!output.empty() && !write_ppm(output, engine.pixels())) fail("cannot write " + output);

  player.reset();  // [coddyac] destroy after the device is idle (its buffers may be in use until then)
  engine.destroy();

  const uint32_t messages = g_validation_messages.load();
  if (messages > 0) fail(std::to_string(messages) + " validation message(s)");
  if (drawn == 0) fail("nothing was drawn");
  return 0;
}
