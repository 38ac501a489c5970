// GpuInstance: the output buffers of one playing instance, and the recording of the compute
// passes (reconstruction of the welded positions, then normals + render vertices).
#include <coddyac/vulkan.h>

#include "vulkan/gpu_internal.h"

#include <algorithm>
#include <cmath>

namespace coddyac::vk {
namespace {

// A dispatch of `items` invocations, one per item, in rows of at most max_x work groups (the
// shaders number them gl_GlobalInvocationID.y * row + x): maxComputeWorkGroupCount[0] may be as
// small as 65535, 4.2 M vertices at 64 per group.
void dispatch_items(VkCommandBuffer cmd, uint32_t items, uint32_t workgroup_size, uint32_t max_x) {
  const uint32_t groups = uint32_t((uint64_t(items) + workgroup_size - 1) / workgroup_size);
  if (groups == 0) return;
  const uint32_t x = std::min(groups, max_x);
  vkCmdDispatch(cmd, x, (groups + x - 1) / x, 1);
}

void memory_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src_stages, VkAccessFlags src_access,
                    VkPipelineStageFlags dst_stages, VkAccessFlags dst_access) {
  auto barrier = vk_struct<VkMemoryBarrier>(VK_STRUCTURE_TYPE_MEMORY_BARRIER);
  barrier.srcAccessMask = src_access;
  barrier.dstAccessMask = dst_access;
  vkCmdPipelineBarrier(cmd, src_stages, dst_stages, 0, 1, &barrier, 0, nullptr, 0, nullptr);
}

// Stages that read the output after the pass (and that an earlier frame's reads happened in).
VkPipelineStageFlags consumer_stages(const GpuAsset::Impl& asset) {
  VkPipelineStageFlags stages = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
  if (asset.graphics_queue) stages |= VK_PIPELINE_STAGE_VERTEX_INPUT_BIT | VK_PIPELINE_STAGE_VERTEX_SHADER_BIT;
  return stages;
}

VkAccessFlags consumer_access(const GpuAsset::Impl& asset) {
  VkAccessFlags access = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT;
  if (asset.graphics_queue) access |= VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT;
  return access;
}

}  // namespace

Result<ReconstructPush> prepare_frame(const GpuAsset::Impl& asset, const InstanceFrame& frame) {
  const FrameSample& s = frame.sample;
  for (uint32_t segment : {s.segment0, s.segment1})
    if (segment >= asset.segments.size() || asset.segments[segment].buffer.buffer == VK_NULL_HANDLE)
      return make_error(ErrorCode::invalid_argument, "record: segment " + std::to_string(segment) + " is not resident");
  const GpuSegment& a = asset.segments[s.segment0];
  const GpuSegment& b = asset.segments[s.segment1];
  if (s.frame0 >= a.frame_count || s.frame1 >= b.frame_count)
    return make_error(ErrorCode::invalid_argument, "record: frame out of its segment's range");
  if (!(s.weight >= 0.0f && s.weight <= 1.0f))
    return make_error(ErrorCode::invalid_argument, "record: blend weight must be in [0, 1]");
  ReconstructPush push{};
  push.vertex_count = asset.vertex_count;
  push.basis_count_a = a.basis_count;
  push.basis_count_b = b.basis_count;
  push.basis_used_a = std::min(frame.basis_limit, a.basis_count);
  push.basis_used_b = std::min(frame.basis_limit, b.basis_count);
  push.row_a = 3 * a.frame_count;
  push.row_b = 3 * b.frame_count;
  push.frame_a = s.frame0;
  push.frame_b = s.frame1;
  push.weight = s.weight;
  push.scale_a = a.product_scale;
  push.scale_b = b.product_scale;
  return push;
}

GpuInstance::Impl::~Impl() {
  if (!asset) return;
  const VkDevice device = asset->context.device;
  if (pool) vkDestroyDescriptorPool(device, pool, nullptr);
  welded_positions.destroy(device);
  vertices.destroy(device);
}

GpuInstance::GpuInstance(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GpuInstance::~GpuInstance() = default;

Result<std::unique_ptr<GpuInstance>> GpuInstance::create(GpuAsset& asset) {
  GpuAsset::Impl& a = asset.impl();
  auto impl = std::make_unique<Impl>();
  impl->asset = &a;
  const VkDevice device = a.context.device;
  Result<Buffer> welded = create_buffer(a.context.physical_device, device, uint64_t(a.vertex_count) * 12,
                                        VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                        MemoryKind::device_local);
  if (!welded) return welded.error();
  impl->welded_positions = welded.value();
  Result<Buffer> vertices = create_buffer(a.context.physical_device, device, uint64_t(a.render_vertex_count) * 24,
                                          VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT |
                                              VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                          MemoryKind::device_local);
  if (!vertices) return vertices.error();
  impl->vertices = vertices.value();

  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2};
  auto pool_info = vk_struct<VkDescriptorPoolCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO);
  pool_info.maxSets = 1;
  pool_info.poolSizeCount = 1;
  pool_info.pPoolSizes = &size;
  CODDYAC_VK(vkCreateDescriptorPool(device, &pool_info, nullptr, &impl->pool));
  Result<VkDescriptorSet> set = allocate_set(device, impl->pool, a.instance_set_layout);
  if (!set) return set.error();
  impl->set = set.value();
  const VkDescriptorBufferInfo infos[2] = {{impl->welded_positions.buffer, 0, VK_WHOLE_SIZE},
                                           {impl->vertices.buffer, 0, VK_WHOLE_SIZE}};
  write_storage_set(device, impl->set, infos);
  return std::unique_ptr<GpuInstance>(new GpuInstance(std::move(impl)));
}

Result<void> GpuInstance::record(VkCommandBuffer command_buffer, const InstanceFrame& frame) {
  GpuInstance* self = this;
  return record_instances(command_buffer, std::span<GpuInstance* const>(&self, 1), std::span<const InstanceFrame>(&frame, 1));
}

VkBuffer GpuInstance::vertex_buffer() const { return impl_->vertices.buffer; }
VkBuffer GpuInstance::welded_position_buffer() const { return impl_->welded_positions.buffer; }
uint64_t GpuInstance::memory_bytes() const { return impl_->vertices.allocated + impl_->welded_positions.allocated; }

Result<void> record_instances(VkCommandBuffer cmd, std::span<GpuInstance* const> instances,
                              std::span<const InstanceFrame> frames) {
  if (instances.size() != frames.size())
    return make_error(ErrorCode::invalid_argument, "record: one frame per instance is needed");
  if (instances.empty()) return {};
  if (!instances[0]) return make_error(ErrorCode::invalid_argument, "record: null instance");
  GpuAsset::Impl* asset = instances[0]->impl().asset;
  // Validate everything (and allocate descriptor sets) before recording anything.
  std::vector<ReconstructPush> pushes;
  std::vector<VkDescriptorSet> pair_sets;
  for (size_t i = 0; i < instances.size(); ++i) {
    if (!instances[i] || instances[i]->impl().asset != asset)
      return make_error(ErrorCode::invalid_argument, "record: instances must belong to one GPU asset");
    // Two dispatches of one call writing the same buffers would race (no barrier between them).
    if (std::find(instances.begin(), instances.begin() + std::ptrdiff_t(i), instances[i]) != instances.begin() + std::ptrdiff_t(i))
      return make_error(ErrorCode::invalid_argument, "record: an instance appears twice in one call");
    Result<ReconstructPush> push = prepare_frame(*asset, frames[i]);
    if (!push) return push.error();
    Result<VkDescriptorSet> set = asset->pair_set(frames[i].sample.segment0, frames[i].sample.segment1);
    if (!set) return set.error();
    pushes.push_back(push.value());
    pair_sets.push_back(set.value());
  }
  const uint32_t workgroup = asset->options.workgroup_size;
  const VkPipelineStageFlags consumers = consumer_stages(*asset);

  // Earlier reads (vertex input of a previous frame, copies) and writes of these buffers come first.
  memory_barrier(cmd, consumers, VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                 VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);

  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, asset->reconstruct_pipeline);
  for (size_t i = 0; i < instances.size(); ++i) {
    const VkDescriptorSet sets[2] = {pair_sets[i], instances[i]->impl().set};
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, asset->reconstruct_layout, 0, 2, sets, 0, nullptr);
    vkCmdPushConstants(cmd, asset->reconstruct_layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(ReconstructPush), &pushes[i]);
    dispatch_items(cmd, asset->vertex_count, workgroup, asset->max_group_count_x);
  }

  memory_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                 VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);

  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, asset->normals_pipeline);
  const uint32_t render_count = asset->render_vertex_count;
  for (size_t i = 0; i < instances.size(); ++i) {
    const VkDescriptorSet sets[2] = {asset->topology_set, instances[i]->impl().set};
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, asset->normals_layout, 0, 2, sets, 0, nullptr);
    vkCmdPushConstants(cmd, asset->normals_layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(uint32_t), &render_count);
    dispatch_items(cmd, render_count, workgroup, asset->max_group_count_x);
  }

  memory_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT, consumers,
                 consumer_access(*asset));
  return {};
}

}  // namespace coddyac::vk
