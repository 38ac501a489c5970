#include "overlay.h"

#include "mesh_renderer.h"
#include "shaders/overlay.frag.spv.h"
#include "shaders/overlay.vert.spv.h"

#include <cstring>

namespace coddyac::player {

namespace {
struct OverlayVertex {
  float x, y;
  uint8_t color[4];
};
}  // namespace

Result<std::unique_ptr<Overlay>> Overlay::create(const VulkanContext& context, VkFormat color_format,
                                                 uint32_t frame_slots) {
  std::unique_ptr<Overlay> overlay(new Overlay(context));
  if (Result<void> r = overlay->init(color_format, frame_slots); !r) return r.error();
  return overlay;
}

Result<void> Overlay::init(VkFormat color_format, uint32_t frame_slots) {
  VkPushConstantRange push{VK_SHADER_STAGE_VERTEX_BIT, 0, 2 * sizeof(float)};
  VkPipelineLayoutCreateInfo layout_info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  layout_info.pushConstantRangeCount = 1;
  layout_info.pPushConstantRanges = &push;
  PLAYER_VK(vkCreatePipelineLayout(context_.device(), &layout_info, nullptr, &layout_));
  PipelineDesc desc;
  desc.vertex_spirv = overlay_vert_spv;
  desc.fragment_spirv = overlay_frag_spv;
  desc.bindings = {{0, sizeof(OverlayVertex), VK_VERTEX_INPUT_RATE_VERTEX}};
  desc.attributes = {{0, 0, VK_FORMAT_R32G32_SFLOAT, 0}, {1, 0, VK_FORMAT_R8G8B8A8_UNORM, 8}};
  desc.color_format = color_format;
  // Drawn in the scene's pass, which has a depth attachment: the pipeline declares the format
  // and leaves depth test and writes off.
  desc.depth_format = context_.depth_format();
  desc.depth_test = false;
  desc.blend = true;
  desc.layout = layout_;
  Result<VkPipeline> pipeline = create_graphics_pipeline(context_.device(), desc);
  if (!pipeline) return pipeline.error();
  pipeline_ = *pipeline;
  buffers_.resize(frame_slots);
  return {};
}

Overlay::~Overlay() {
  for (Buffer& b : buffers_) context_.destroy(b);
  if (pipeline_) vkDestroyPipeline(context_.device(), pipeline_, nullptr);
  if (layout_) vkDestroyPipelineLayout(context_.device(), layout_, nullptr);
}

Result<void> Overlay::draw(VkCommandBuffer cmd, uint32_t slot, VkExtent2D viewport) {
  if (rects_.empty() || slot >= buffers_.size()) return {};
  const VkDeviceSize bytes = rects_.size() * 6 * sizeof(OverlayVertex);
  Buffer& buffer = buffers_[slot];
  if (buffer.size < bytes) {
    context_.destroy(buffer);
    Result<Buffer> grown = context_.create_buffer(bytes * 2, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, true);
    if (!grown) return grown.error();
    buffer = *grown;
  }
  auto* out = static_cast<OverlayVertex*>(buffer.mapped);
  for (const Rect& r : rects_) {
    const float xs[6] = {r.x0, r.x1, r.x1, r.x0, r.x1, r.x0};
    const float ys[6] = {r.y0, r.y0, r.y1, r.y0, r.y1, r.y1};
    for (int i = 0; i < 6; ++i) *out++ = {xs[i], ys[i], {r.color[0], r.color[1], r.color[2], r.color[3]}};
  }
  VkViewport vp{0, 0, float(viewport.width), float(viewport.height), 0, 1};
  VkRect2D scissor{{0, 0}, viewport};
  vkCmdSetViewport(cmd, 0, 1, &vp);
  vkCmdSetScissor(cmd, 0, 1, &scissor);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_);
  const float size[2] = {float(viewport.width), float(viewport.height)};
  vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(size), size);
  VkDeviceSize offset = 0;
  vkCmdBindVertexBuffers(cmd, 0, 1, &buffer.buffer, &offset);
  vkCmdDraw(cmd, uint32_t(rects_.size() * 6), 1, 0, 0);
  return {};
}

}  // namespace coddyac::player
