// The windowed player: GLFW window, swapchain (recreated when the size changes or presentation
// says it is out of date), two frames in flight, keyboard / mouse / script input.
#include "app.h"
#include "modes.h"
#include "render_target.h"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>

namespace coddyac::player {

namespace {

constexpr uint32_t kFramesInFlight = 2;

// What the GLFW callbacks leave for the frame loop (they cannot return errors).
struct InputQueue {
  std::deque<Command> commands;
  std::deque<std::pair<float, float>> clicks;
  bool dragging = false;
  bool seeking = false;  // a drag that started on the timeline
  double last_x = 0, last_y = 0;
  bool framebuffer_resized = false;
  App* app = nullptr;
  VkExtent2D extent{};
};

InputQueue& queue_of(GLFWwindow* window) { return *static_cast<InputQueue*>(glfwGetWindowUserPointer(window)); }

void on_key(GLFWwindow* window, int key, int, int action, int mods) {
  if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
  InputQueue& q = queue_of(window);
  auto push = [&](std::string name, std::vector<std::string> args = {}) {
    q.commands.push_back({std::move(name), std::move(args)});
  };
  const bool shift = (mods & GLFW_MOD_SHIFT) != 0;
  switch (key) {
    case GLFW_KEY_SPACE: push("toggle-play"); break;
    case GLFW_KEY_RIGHT: push("step", {"+1"}); break;
    case GLFW_KEY_LEFT: push("step", {"-1"}); break;
    case GLFW_KEY_R: push("reset-view"); break;
    case GLFW_KEY_C: push(shift ? "prev-clip" : "next-clip"); break;
    case GLFW_KEY_EQUAL:
    case GLFW_KEY_KP_ADD: push("faster"); break;
    case GLFW_KEY_MINUS:
    case GLFW_KEY_KP_SUBTRACT: push("slower"); break;
    case GLFW_KEY_Q: push("quality"); break;
    case GLFW_KEY_P: push("points"); break;
    case GLFW_KEY_H:
    case GLFW_KEY_F1: push("help"); break;
    case GLFW_KEY_O: push("overlay"); break;
    case GLFW_KEY_PAGE_DOWN: push("next-entry"); break;
    case GLFW_KEY_PAGE_UP: push("prev-entry"); break;
    case GLFW_KEY_ESCAPE: push("quit"); break;
    default:
      if (key >= GLFW_KEY_1 && key <= GLFW_KEY_9 && q.app &&
          size_t(key - GLFW_KEY_1) < q.app->entry_count())
        push("entry", {std::to_string(key - GLFW_KEY_1 + 1)});
      break;
  }
}

void on_mouse_button(GLFWwindow* window, int button, int action, int) {
  InputQueue& q = queue_of(window);
  if (button != GLFW_MOUSE_BUTTON_LEFT) return;
  if (action == GLFW_PRESS) {
    glfwGetCursorPos(window, &q.last_x, &q.last_y);
    q.clicks.emplace_back(float(q.last_x), float(q.last_y));
    q.dragging = true;
    q.seeking = q.app && q.app->timeline_hit(float(q.last_x), float(q.last_y), q.extent);
  } else if (action == GLFW_RELEASE) {
    q.dragging = q.seeking = false;
  }
}

void on_cursor(GLFWwindow* window, double x, double y) {
  InputQueue& q = queue_of(window);
  if (!q.dragging) return;
  if (q.seeking) {
    q.clicks.emplace_back(float(x), float(y));
  } else {
    q.commands.push_back({"rotate", {std::to_string(x - q.last_x), std::to_string(y - q.last_y)}});
  }
  q.last_x = x;
  q.last_y = y;
}

void on_scroll(GLFWwindow* window, double, double dy) {
  queue_of(window).commands.push_back({"zoom", {std::to_string(std::pow(0.9, dy))}});
}

void on_resize(GLFWwindow* window, int, int) { queue_of(window).framebuffer_resized = true; }

struct Glfw {
  bool ok = glfwInit() == GLFW_TRUE;
  ~Glfw() {
    if (ok) glfwTerminate();
  }
};

struct FrameSlot {
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;
  VkSemaphore image_available = VK_NULL_HANDLE;
};

}  // namespace

Result<void> run_window(const Options& options, const std::vector<TimedCommand>& script) {
  Glfw glfw;
  if (!glfw.ok) return make_error(ErrorCode::unsupported, "GLFW could not start (no display? try --headless)");
  if (!glfwVulkanSupported()) return make_error(ErrorCode::unsupported, "GLFW finds no Vulkan loader");
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  GLFWwindow* window = glfwCreateWindow(int(options.width), int(options.height), "coddyac-player", nullptr, nullptr);
  if (!window) return make_error(ErrorCode::unsupported, "could not create the window");
  struct WindowGuard {
    GLFWwindow* w;
    ~WindowGuard() { glfwDestroyWindow(w); }
  } window_guard{window};

  ContextOptions context_options;
  context_options.validate = options.validate;
  context_options.presentation = true;
  uint32_t extension_count = 0;
  const char** extensions = glfwGetRequiredInstanceExtensions(&extension_count);
  for (uint32_t i = 0; i < extension_count; ++i) context_options.instance_extensions.push_back(extensions[i]);
  context_options.create_surface = [window](VkInstance instance, VkSurfaceKHR* surface) {
    return glfwCreateWindowSurface(instance, window, nullptr, surface);
  };
  Result<std::unique_ptr<VulkanContext>> context_result = VulkanContext::create(context_options);
  if (!context_result) return context_result.error();
  const VulkanContext& context = **context_result;
  VkDevice device = context.device();

  Result<VkFormat> format = Swapchain::choose_format(context);
  if (!format) return format.error();
  auto app = std::make_unique<App>(context, options, kFramesInFlight);
  CODDYAC_TRY(app->init(*format));

  int fb_w = 0, fb_h = 0;
  glfwGetFramebufferSize(window, &fb_w, &fb_h);
  Result<std::unique_ptr<Swapchain>> swapchain_result = Swapchain::create(context, {uint32_t(fb_w), uint32_t(fb_h)});
  if (!swapchain_result) return swapchain_result.error();
  std::unique_ptr<Swapchain> swapchain = std::move(*swapchain_result);
  if (swapchain->format() != *format) return make_error(ErrorCode::internal, "swapchain format changed");

  FrameSlot slots[kFramesInFlight];
  auto destroy_slots = [&] {
    vkDeviceWaitIdle(device);
    for (FrameSlot& s : slots) {
      if (s.fence) vkDestroyFence(device, s.fence, nullptr);
      if (s.image_available) vkDestroySemaphore(device, s.image_available, nullptr);
      if (s.cmd) vkFreeCommandBuffers(device, context.command_pool(), 1, &s.cmd);
      s = FrameSlot{};
    }
  };
  struct SlotGuard {
    std::function<void()> f;
    ~SlotGuard() { f(); }
  } slot_guard{destroy_slots};
  for (FrameSlot& s : slots) {
    VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    alloc.commandPool = context.command_pool();
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = 1;
    PLAYER_VK(vkAllocateCommandBuffers(device, &alloc, &s.cmd));
    VkFenceCreateInfo fence{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    fence.flags = VK_FENCE_CREATE_SIGNALED_BIT;
    PLAYER_VK(vkCreateFence(device, &fence, nullptr, &s.fence));
    VkSemaphoreCreateInfo semaphore{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    PLAYER_VK(vkCreateSemaphore(device, &semaphore, nullptr, &s.image_available));
  }

  InputQueue input;
  input.app = app.get();
  input.extent = swapchain->extent();
  glfwSetWindowUserPointer(window, &input);
  glfwSetKeyCallback(window, on_key);
  glfwSetMouseButtonCallback(window, on_mouse_button);
  glfwSetCursorPosCallback(window, on_cursor);
  glfwSetScrollCallback(window, on_scroll);
  glfwSetFramebufferSizeCallback(window, on_resize);

  auto recreate = [&]() -> Result<void> {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window, &w, &h);
    while ((w == 0 || h == 0) && !glfwWindowShouldClose(window)) {  // minimised: wait
      glfwWaitEvents();
      glfwGetFramebufferSize(window, &w, &h);
    }
    vkDeviceWaitIdle(device);
    CODDYAC_TRY(swapchain->recreate({uint32_t(w), uint32_t(h)}));
    input.extent = swapchain->extent();
    input.framebuffer_resized = false;
    return {};
  };

  using Clock = std::chrono::steady_clock;
  Clock::time_point last = Clock::now();
  double fps = 0.0;
  uint64_t frame = 0;
  size_t next_command = 0;
  uint32_t slot_index = 0;
  while (!glfwWindowShouldClose(window)) {
    if (options.max_frames >= 0 && frame >= uint64_t(options.max_frames)) break;  // before rendering: 0 renders none
    glfwPollEvents();
    while (next_command < script.size() && script[next_command].frame <= frame)
      input.commands.push_back(script[next_command++].command);
    while (!input.commands.empty()) {
      Command command = std::move(input.commands.front());
      input.commands.pop_front();
      CODDYAC_TRY(app->execute(command));
    }
    while (!input.clicks.empty()) {
      auto [x, y] = input.clicks.front();
      input.clicks.pop_front();
      Result<bool> taken = app->click(x, y, swapchain->extent());
      if (!taken) return taken.error();
      if (*taken && !input.seeking) input.dragging = false;  // a click on the playlist is no drag
    }
    if (app->quit_requested()) break;
    uint32_t want_w = 0, want_h = 0;
    if (app->take_resize_request(want_w, want_h)) glfwSetWindowSize(window, int(want_w), int(want_h));
    if (input.framebuffer_resized) CODDYAC_TRY(recreate());

    const Clock::time_point now = Clock::now();
    const double dt = std::chrono::duration<double>(now - last).count();
    last = now;
    if (frame > 0 && dt > 0) fps = fps == 0.0 ? 1.0 / dt : 0.9 * fps + 0.1 / dt;
    app->advance(frame == 0 ? 0.0 : dt);

    FrameSlot& slot = slots[slot_index];
    PLAYER_VK(vkWaitForFences(device, 1, &slot.fence, VK_TRUE, UINT64_MAX));
    CODDYAC_TRY(app->prepare(slot_index, false));
    uint32_t image_index = 0;
    VkResult acquired = vkAcquireNextImageKHR(device, swapchain->handle(), UINT64_MAX, slot.image_available,
                                              VK_NULL_HANDLE, &image_index);
    if (acquired == VK_ERROR_OUT_OF_DATE_KHR) {
      CODDYAC_TRY(recreate());
      continue;
    }
    if (acquired != VK_SUCCESS && acquired != VK_SUBOPTIMAL_KHR) return vk_error("vkAcquireNextImageKHR", acquired);
    PLAYER_VK(vkResetFences(device, 1, &slot.fence));

    const VkExtent2D extent = swapchain->extent();
    app->build_overlay(extent, fps);
    VkCommandBuffer cmd = slot.cmd;
    PLAYER_VK(vkResetCommandBuffer(cmd, 0));
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    PLAYER_VK(vkBeginCommandBuffer(cmd, &begin));
    Result<void> recorded = app->record_compute(cmd, slot_index);
    image_barrier(cmd, swapchain->image(image_index), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                  VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                  VK_ACCESS_2_NONE, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                  VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
    record_depth_to_attachment(cmd, swapchain->depth().image);
    begin_rendering(cmd, swapchain->view(image_index), swapchain->depth().view, extent, App::kClearColor);
    if (recorded) recorded = app->record_draw(cmd, slot_index, extent, {{0, 0}, extent}, true);
    vkCmdEndRendering(cmd);
    image_barrier(cmd, swapchain->image(image_index), VK_IMAGE_ASPECT_COLOR_BIT,
                  VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
                  VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT,
                  VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE);
    PLAYER_VK(vkEndCommandBuffer(cmd));
    CODDYAC_TRY(recorded);

    VkSemaphore render_finished = swapchain->render_finished(image_index);
    VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.waitSemaphoreCount = 1;
    submit.pWaitSemaphores = &slot.image_available;
    submit.pWaitDstStageMask = &wait_stage;
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &cmd;
    submit.signalSemaphoreCount = 1;
    submit.pSignalSemaphores = &render_finished;
    PLAYER_VK(vkQueueSubmit(context.queue(), 1, &submit, slot.fence));
    VkSwapchainKHR handle = swapchain->handle();
    VkPresentInfoKHR present{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    present.waitSemaphoreCount = 1;
    present.pWaitSemaphores = &render_finished;
    present.swapchainCount = 1;
    present.pSwapchains = &handle;
    present.pImageIndices = &image_index;
    VkResult presented = vkQueuePresentKHR(context.queue(), &present);
    if (presented == VK_ERROR_OUT_OF_DATE_KHR || presented == VK_SUBOPTIMAL_KHR) input.framebuffer_resized = true;
    else if (presented != VK_SUCCESS) return vk_error("vkQueuePresentKHR", presented);

    slot_index = (slot_index + 1) % kFramesInFlight;
    ++frame;
  }
  std::printf("coddyac-player: %llu frames\n", static_cast<unsigned long long>(frame));
  vkDeviceWaitIdle(device);
  destroy_slots();
  app.reset();
  swapchain.reset();
  return {};
}

}  // namespace coddyac::player
