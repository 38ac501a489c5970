#include "mesh_renderer.h"

#include "shaders/mesh.frag.spv.h"
#include "shaders/mesh.vert.spv.h"

#include <algorithm>
#include <cstring>

namespace coddyac::player {

namespace {

struct PushConstants {
  glm::mat4 view_proj;
  glm::vec4 light_dir;
  glm::vec4 base_color;
  glm::vec4 params;
};
static_assert(sizeof(PushConstants) <= 128, "push constants beyond the guaranteed 128 bytes");

constexpr uint32_t kCoarsestPointStride = 16;

// All vertex ids ordered so that the first ceil(n / s) of them are exactly the multiples of s,
// for every power of two s up to kCoarsestPointStride: one buffer serves every subsampling.
std::vector<uint32_t> coarse_to_fine_order(uint32_t n) {
  std::vector<uint32_t> order;
  order.reserve(n);
  for (uint32_t i = 0; i < n; i += kCoarsestPointStride) order.push_back(i);
  for (uint32_t s = kCoarsestPointStride / 2; s >= 1; s /= 2)
    for (uint32_t i = s; i < n; i += 2 * s) order.push_back(i);
  return order;
}

VkShaderModule make_module(VkDevice device, std::span<const uint32_t> code) {
  VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  info.codeSize = code.size_bytes();
  info.pCode = code.data();
  VkShaderModule module = VK_NULL_HANDLE;
  if (vkCreateShaderModule(device, &info, nullptr, &module) != VK_SUCCESS) return VK_NULL_HANDLE;
  return module;
}

}  // namespace

Result<VkPipeline> create_graphics_pipeline(VkDevice device, const PipelineDesc& desc) {
  VkShaderModule vert = make_module(device, desc.vertex_spirv);
  VkShaderModule frag = make_module(device, desc.fragment_spirv);
  if (!vert || !frag) {
    if (vert) vkDestroyShaderModule(device, vert, nullptr);
    if (frag) vkDestroyShaderModule(device, frag, nullptr);
    return make_error(ErrorCode::vulkan, "vkCreateShaderModule failed");
  }
  VkPipelineShaderStageCreateInfo stages[2]{};
  stages[0] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_VERTEX_BIT, vert, "main", nullptr};
  stages[1] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_FRAGMENT_BIT, frag, "main", nullptr};

  VkPipelineVertexInputStateCreateInfo vertex_input{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  vertex_input.vertexBindingDescriptionCount = uint32_t(desc.bindings.size());
  vertex_input.pVertexBindingDescriptions = desc.bindings.data();
  vertex_input.vertexAttributeDescriptionCount = uint32_t(desc.attributes.size());
  vertex_input.pVertexAttributeDescriptions = desc.attributes.data();
  VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  assembly.topology = desc.topology;
  VkPipelineViewportStateCreateInfo viewport{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  viewport.viewportCount = 1;
  viewport.scissorCount = 1;
  VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  raster.polygonMode = VK_POLYGON_MODE_FILL;
  raster.cullMode = VK_CULL_MODE_NONE;
  raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  raster.lineWidth = 1.0f;
  VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
  VkPipelineDepthStencilStateCreateInfo depth{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
  depth.depthTestEnable = desc.depth_test && desc.depth_format != VK_FORMAT_UNDEFINED;
  depth.depthWriteEnable = depth.depthTestEnable;
  depth.depthCompareOp = VK_COMPARE_OP_LESS;
  VkPipelineColorBlendAttachmentState attachment{};
  attachment.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT |
                              VK_COLOR_COMPONENT_A_BIT;
  if (desc.blend) {
    attachment.blendEnable = VK_TRUE;
    attachment.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
    attachment.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    attachment.colorBlendOp = VK_BLEND_OP_ADD;
    attachment.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
    attachment.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    attachment.alphaBlendOp = VK_BLEND_OP_ADD;
  }
  VkPipelineColorBlendStateCreateInfo blend{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
  blend.attachmentCount = 1;
  blend.pAttachments = &attachment;
  VkDynamicState dynamic_states[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo dynamic{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
  dynamic.dynamicStateCount = 2;
  dynamic.pDynamicStates = dynamic_states;
  VkPipelineRenderingCreateInfo rendering{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
  rendering.colorAttachmentCount = 1;
  rendering.pColorAttachmentFormats = &desc.color_format;
  rendering.depthAttachmentFormat = desc.depth_format;

  VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
  info.pNext = &rendering;
  info.stageCount = 2;
  info.pStages = stages;
  info.pVertexInputState = &vertex_input;
  info.pInputAssemblyState = &assembly;
  info.pViewportState = &viewport;
  info.pRasterizationState = &raster;
  info.pMultisampleState = &multisample;
  info.pDepthStencilState = &depth;
  info.pColorBlendState = &blend;
  info.pDynamicState = &dynamic;
  info.layout = desc.layout;
  VkPipeline pipeline = VK_NULL_HANDLE;
  VkResult r = vkCreateGraphicsPipelines(device, VK_NULL_HANDLE, 1, &info, nullptr, &pipeline);
  vkDestroyShaderModule(device, vert, nullptr);
  vkDestroyShaderModule(device, frag, nullptr);
  if (r != VK_SUCCESS) return vk_error("vkCreateGraphicsPipelines", r);
  return pipeline;
}

Result<std::unique_ptr<MeshRenderer>> MeshRenderer::create(const VulkanContext& context, VkFormat color_format,
                                                           const VertexLayout& layout) {
  std::unique_ptr<MeshRenderer> renderer(new MeshRenderer(context));
  if (Result<void> r = renderer->init(color_format, layout); !r) return r.error();
  return renderer;
}

Result<void> MeshRenderer::init(VkFormat color_format, const VertexLayout& layout) {
  VkDevice device = context_.device();
  VkSamplerCreateInfo sampler{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  sampler.magFilter = VK_FILTER_LINEAR;
  sampler.minFilter = VK_FILTER_LINEAR;
  sampler.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
  sampler.addressModeU = VK_SAMPLER_ADDRESS_MODE_REPEAT;
  sampler.addressModeV = VK_SAMPLER_ADDRESS_MODE_REPEAT;
  sampler.addressModeW = VK_SAMPLER_ADDRESS_MODE_REPEAT;
  sampler.maxLod = 0.0f;
  PLAYER_VK(vkCreateSampler(device, &sampler, nullptr, &sampler_));

  VkDescriptorSetLayoutBinding binding{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  VkDescriptorSetLayoutCreateInfo set_info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  set_info.bindingCount = 1;
  set_info.pBindings = &binding;
  PLAYER_VK(vkCreateDescriptorSetLayout(device, &set_info, nullptr, &set_layout_));

  VkPushConstantRange push{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(PushConstants)};
  VkPipelineLayoutCreateInfo layout_info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  layout_info.setLayoutCount = 1;
  layout_info.pSetLayouts = &set_layout_;
  layout_info.pushConstantRangeCount = 1;
  layout_info.pPushConstantRanges = &push;
  PLAYER_VK(vkCreatePipelineLayout(device, &layout_info, nullptr, &pipeline_layout_));

  PipelineDesc desc;
  desc.vertex_spirv = mesh_vert_spv;
  desc.fragment_spirv = mesh_frag_spv;
  desc.bindings = {{0, layout.stride, VK_VERTEX_INPUT_RATE_VERTEX}, {1, 8, VK_VERTEX_INPUT_RATE_VERTEX}};
  desc.attributes = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, layout.position_offset},
                     {1, 0, VK_FORMAT_R32G32B32_SFLOAT, layout.normal_offset},
                     {2, 1, VK_FORMAT_R32G32_SFLOAT, 0}};
  desc.color_format = color_format;
  desc.depth_format = context_.depth_format();
  desc.layout = pipeline_layout_;
  Result<VkPipeline> triangles = create_graphics_pipeline(device, desc);
  if (!triangles) return triangles.error();
  triangles_ = *triangles;
  desc.topology = VK_PRIMITIVE_TOPOLOGY_POINT_LIST;
  Result<VkPipeline> points = create_graphics_pipeline(device, desc);
  if (!points) return points.error();
  points_ = *points;
  return {};
}

MeshRenderer::~MeshRenderer() {
  VkDevice device = context_.device();
  if (points_) vkDestroyPipeline(device, points_, nullptr);
  if (triangles_) vkDestroyPipeline(device, triangles_, nullptr);
  if (pipeline_layout_) vkDestroyPipelineLayout(device, pipeline_layout_, nullptr);
  if (set_layout_) vkDestroyDescriptorSetLayout(device, set_layout_, nullptr);
  if (sampler_) vkDestroySampler(device, sampler_, nullptr);
}

Result<Image> MeshRenderer::upload_texture(const RgbaImage& image) {
  Result<Buffer> staging = context_.create_buffer(image.pixels.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
  if (!staging) return staging.error();
  std::memcpy(staging->mapped, image.pixels.data(), image.pixels.size());
  Result<Image> texture = context_.create_image({image.width, image.height}, VK_FORMAT_R8G8B8A8_UNORM,
                                                VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                                VK_IMAGE_ASPECT_COLOR_BIT);
  if (!texture) {
    context_.destroy(*staging);
    return texture.error();
  }
  Result<void> copied = context_.submit_and_wait([&](VkCommandBuffer cmd) {
    image_barrier(cmd, texture->image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                  VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE,
                  VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {image.width, image.height, 1};
    vkCmdCopyBufferToImage(cmd, staging->buffer, texture->image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    image_barrier(cmd, texture->image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                  VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT,
                  VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
                  VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
  });
  context_.destroy(*staging);
  if (!copied) {
    context_.destroy(*texture);
    return copied.error();
  }
  return texture;
}

Result<std::unique_ptr<GpuMesh>> MeshRenderer::upload(const MeshData& mesh) {
  if (mesh.indices.size() % 3 != 0) return make_error(ErrorCode::invalid_argument, "mesh: index count not a multiple of 3");
  for (uint32_t index : mesh.indices)
    if (index >= mesh.vertex_count) return make_error(ErrorCode::invalid_argument, "mesh: index out of range");
  if (!mesh.texcoords.empty() && mesh.texcoords.size() != size_t(mesh.vertex_count) * 2)
    return make_error(ErrorCode::invalid_argument, "mesh: texcoord count does not match the vertices");

  std::unique_ptr<GpuMesh> gpu(new GpuMesh(context_));
  gpu->vertex_count_ = mesh.vertex_count;
  gpu->triangle_count_ = uint32_t(mesh.indices.size() / 3);
  const VkBufferUsageFlags index_usage = VK_BUFFER_USAGE_INDEX_BUFFER_BIT;
  Result<Buffer> indices = context_.upload_buffer(mesh.indices.data(), mesh.indices.size() * 4, index_usage);
  if (!indices) return indices.error();
  gpu->indices_ = *indices;
  std::vector<uint32_t> order = coarse_to_fine_order(mesh.vertex_count);
  Result<Buffer> points = context_.upload_buffer(order.data(), order.size() * 4, index_usage);
  if (!points) return points.error();
  gpu->point_indices_ = *points;
  // Untextured meshes still bind a texcoord stream (zeros) so one pipeline serves both.
  std::vector<float> zeros;
  const std::vector<float>* texcoords = &mesh.texcoords;
  if (mesh.texcoords.empty()) {
    zeros.assign(size_t(mesh.vertex_count) * 2, 0.0f);
    texcoords = &zeros;
  }
  Result<Buffer> uv = context_.upload_buffer(texcoords->data(), texcoords->size() * 4, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  if (!uv) return uv.error();
  gpu->texcoords_ = *uv;

  RgbaImage white;
  white.width = white.height = 1;
  white.pixels = {255, 255, 255, 255};
  Result<Image> white_texture = upload_texture(white);
  if (!white_texture) return white_texture.error();
  gpu->textures_.push_back(*white_texture);

  const uint32_t set_count = uint32_t(std::max<size_t>(mesh.materials.size(), 1));
  VkDescriptorPoolSize pool_size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, set_count};
  VkDescriptorPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pool_info.maxSets = set_count;
  pool_info.poolSizeCount = 1;
  pool_info.pPoolSizes = &pool_size;
  PLAYER_VK(vkCreateDescriptorPool(context_.device(), &pool_info, nullptr, &gpu->descriptor_pool_));

  std::vector<MeshMaterialData> materials = mesh.materials;
  if (materials.empty()) materials.push_back({{1, 1, 1, 1}, std::nullopt, 0, gpu->triangle_count_});
  for (const MeshMaterialData& source : materials) {
    if (uint64_t(source.first_triangle) + source.triangle_count > gpu->triangle_count_)
      return make_error(ErrorCode::invalid_argument, "mesh: material range beyond the triangles");
    GpuMesh::Material material;
    material.base_color = source.base_color;
    material.first_index = source.first_triangle * 3;
    material.index_count = source.triangle_count * 3;
    VkImageView view = gpu->textures_[0].view;
    if (source.base_color_image) {
      Result<Image> texture = upload_texture(*source.base_color_image);
      if (!texture) return texture.error();
      gpu->textures_.push_back(*texture);
      view = texture->view;
      material.textured = true;
    }
    VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    alloc.descriptorPool = gpu->descriptor_pool_;
    alloc.descriptorSetCount = 1;
    alloc.pSetLayouts = &set_layout_;
    PLAYER_VK(vkAllocateDescriptorSets(context_.device(), &alloc, &material.descriptor));
    VkDescriptorImageInfo image_info{sampler_, view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    VkWriteDescriptorSet write{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    write.dstSet = material.descriptor;
    write.descriptorCount = 1;
    write.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    write.pImageInfo = &image_info;
    vkUpdateDescriptorSets(context_.device(), 1, &write, 0, nullptr);
    gpu->materials_.push_back(material);
  }
  return gpu;
}

GpuMesh::~GpuMesh() {
  context_.destroy(indices_);
  context_.destroy(point_indices_);
  context_.destroy(texcoords_);
  for (Image& texture : textures_) context_.destroy(texture);
  if (descriptor_pool_) vkDestroyDescriptorPool(context_.device(), descriptor_pool_, nullptr);
}

void MeshRenderer::draw(VkCommandBuffer cmd, const GpuMesh& mesh, VkBuffer vertex_buffer, VkDeviceSize vertex_offset,
                        const DrawParams& params) const {
  VkViewport viewport{float(params.area.offset.x), float(params.area.offset.y), float(params.area.extent.width),
                      float(params.area.extent.height), 0.0f, 1.0f};
  vkCmdSetViewport(cmd, 0, 1, &viewport);
  vkCmdSetScissor(cmd, 0, 1, &params.area);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, params.points ? points_ : triangles_);
  VkBuffer buffers[2] = {vertex_buffer, mesh.texcoords_.buffer};
  VkDeviceSize offsets[2] = {vertex_offset, 0};
  vkCmdBindVertexBuffers(cmd, 0, 2, buffers, offsets);

  PushConstants push{};
  push.view_proj = params.view_proj;
  push.light_dir = glm::vec4(params.light_dir, params.ambient);
  const float point_size = std::clamp(params.point_size, 1.0f, context_.max_point_size());
  if (params.points) {
    // Points take the first material's colour; they show the vertices, not the surface.
    const GpuMesh::Material& material = mesh.materials_.front();
    push.base_color = glm::vec4(material.base_color[0], material.base_color[1], material.base_color[2], 1.0f);
    push.params = glm::vec4(point_size, material.textured ? 1.0f : 0.0f, 0, 0);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_layout_, 0, 1, &material.descriptor, 0, nullptr);
    vkCmdPushConstants(cmd, pipeline_layout_, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                       sizeof(push), &push);
    const uint32_t stride = std::clamp<uint32_t>(params.point_stride, 1, kCoarsestPointStride);
    const uint32_t count = (mesh.vertex_count_ + stride - 1) / stride;
    vkCmdBindIndexBuffer(cmd, mesh.point_indices_.buffer, 0, VK_INDEX_TYPE_UINT32);
    if (count > 0) vkCmdDrawIndexed(cmd, count, 1, 0, 0, 0);
    return;
  }
  vkCmdBindIndexBuffer(cmd, mesh.indices_.buffer, 0, VK_INDEX_TYPE_UINT32);
  for (const GpuMesh::Material& material : mesh.materials_) {
    if (material.index_count == 0) continue;
    push.base_color = glm::vec4(material.base_color[0], material.base_color[1], material.base_color[2],
                                material.base_color[3]);
    push.params = glm::vec4(point_size, material.textured ? 1.0f : 0.0f, 0, 0);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_layout_, 0, 1, &material.descriptor, 0, nullptr);
    vkCmdPushConstants(cmd, pipeline_layout_, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                       sizeof(push), &push);
    vkCmdDrawIndexed(cmd, material.index_count, 1, material.first_index, 0, 0);
  }
}

}  // namespace coddyac::player
