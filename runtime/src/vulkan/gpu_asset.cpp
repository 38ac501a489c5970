// GpuAsset: topology buffers, compute pipelines, uploaded segments and their deferred release.
#include <coddyac/vulkan.h>

#include "vulkan/gpu_internal.h"
#include "vulkan/half_float.h"
#include "vulkan/normal_adjacency.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "shaders/normals.comp.spv.h"
#include "shaders/reconstruct.comp.spv.h"
#include "shaders/reconstruct_fp16.comp.spv.h"

namespace coddyac::vk {
namespace {

constexpr uint32_t kPairSetsPerPool = 64;

Result<VkDescriptorSetLayout> create_storage_set_layout(VkDevice device, uint32_t binding_count) {
  std::vector<VkDescriptorSetLayoutBinding> bindings(binding_count);
  for (uint32_t i = 0; i < binding_count; ++i) {
    bindings[i].binding = i;
    bindings[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    bindings[i].descriptorCount = 1;
    bindings[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
  }
  auto info = vk_struct<VkDescriptorSetLayoutCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO);
  info.bindingCount = binding_count;
  info.pBindings = bindings.data();
  VkDescriptorSetLayout layout = VK_NULL_HANDLE;
  CODDYAC_VK(vkCreateDescriptorSetLayout(device, &info, nullptr, &layout));
  return layout;
}

Result<VkPipelineLayout> create_pipeline_layout(VkDevice device, VkDescriptorSetLayout set0, VkDescriptorSetLayout set1,
                                                uint32_t push_bytes) {
  const VkDescriptorSetLayout sets[2] = {set0, set1};
  VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes};
  auto info = vk_struct<VkPipelineLayoutCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO);
  info.setLayoutCount = 2;
  info.pSetLayouts = sets;
  info.pushConstantRangeCount = 1;
  info.pPushConstantRanges = &push;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  CODDYAC_VK(vkCreatePipelineLayout(device, &info, nullptr, &layout));
  return layout;
}

Result<VkPipeline> create_compute_pipeline(VkDevice device, VkPipelineLayout layout, const uint32_t* code,
                                           size_t code_bytes, uint32_t workgroup_size) {
  auto module_info = vk_struct<VkShaderModuleCreateInfo>(VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO);
  module_info.codeSize = code_bytes;
  module_info.pCode = code;
  VkShaderModule module = VK_NULL_HANDLE;
  CODDYAC_VK(vkCreateShaderModule(device, &module_info, nullptr, &module));

  const VkSpecializationMapEntry entry{0, 0, sizeof(uint32_t)};  // local_size_x_id = 0
  VkSpecializationInfo specialization{1, &entry, sizeof(uint32_t), &workgroup_size};
  auto info = vk_struct<VkComputePipelineCreateInfo>(VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO);
  info.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  info.stage.module = module;
  info.stage.pName = "main";
  info.stage.pSpecializationInfo = &specialization;
  info.layout = layout;
  VkPipeline pipeline = VK_NULL_HANDLE;
  const VkResult result = vkCreateComputePipelines(device, VK_NULL_HANDLE, 1, &info, nullptr, &pipeline);
  vkDestroyShaderModule(device, module, nullptr);
  if (result != VK_SUCCESS) return vulkan_error("vkCreateComputePipelines", result);
  return pipeline;
}

Result<VkDescriptorPool> create_pool(VkDevice device, uint32_t sets, uint32_t buffers, bool free_sets) {
  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, buffers};
  auto info = vk_struct<VkDescriptorPoolCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO);
  info.flags = free_sets ? VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT : 0;
  info.maxSets = sets;
  info.poolSizeCount = 1;
  info.pPoolSizes = &size;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  CODDYAC_VK(vkCreateDescriptorPool(device, &info, nullptr, &pool));
  return pool;
}

Result<Buffer> upload_array(const DeviceContext& context, const void* data, size_t bytes, VkBufferUsageFlags usage) {
  Result<Buffer> buffer = create_buffer(context.physical_device, context.device, std::max<size_t>(bytes, 4), usage,
                                        MemoryKind::host_visible);
  if (!buffer) return buffer.error();
  if (bytes) std::memcpy(buffer->mapped, data, bytes);
  return buffer;
}

}  // namespace

void write_storage_set(VkDevice device, VkDescriptorSet set, std::span<const VkDescriptorBufferInfo> buffers) {
  std::vector<VkWriteDescriptorSet> writes(buffers.size());
  for (uint32_t i = 0; i < buffers.size(); ++i) {
    writes[i] = vk_struct<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
    writes[i].dstSet = set;
    writes[i].dstBinding = i;
    writes[i].descriptorCount = 1;
    writes[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    writes[i].pBufferInfo = &buffers[i];
  }
  vkUpdateDescriptorSets(device, uint32_t(writes.size()), writes.data(), 0, nullptr);
}

Result<VkDescriptorSet> allocate_set(VkDevice device, VkDescriptorPool pool, VkDescriptorSetLayout layout) {
  auto info = vk_struct<VkDescriptorSetAllocateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO);
  info.descriptorPool = pool;
  info.descriptorSetCount = 1;
  info.pSetLayouts = &layout;
  VkDescriptorSet set = VK_NULL_HANDLE;
  CODDYAC_VK(vkAllocateDescriptorSets(device, &info, &set));
  return set;
}

GpuAsset::Impl::~Impl() {
  const VkDevice device = context.device;
  if (device == VK_NULL_HANDLE) return;
  destroy_pending(true);
  for (GpuSegment& segment : segments) segment.buffer.destroy(device);
  for (VkDescriptorPool pool : pair_pools) vkDestroyDescriptorPool(device, pool, nullptr);  // frees the pair sets
  if (topology_pool) vkDestroyDescriptorPool(device, topology_pool, nullptr);
  if (reconstruct_pipeline) vkDestroyPipeline(device, reconstruct_pipeline, nullptr);
  if (normals_pipeline) vkDestroyPipeline(device, normals_pipeline, nullptr);
  if (reconstruct_layout) vkDestroyPipelineLayout(device, reconstruct_layout, nullptr);
  if (normals_layout) vkDestroyPipelineLayout(device, normals_layout, nullptr);
  for (VkDescriptorSetLayout set_layout : {segment_set_layout, topology_set_layout, instance_set_layout})
    if (set_layout) vkDestroyDescriptorSetLayout(device, set_layout, nullptr);
  for (Buffer* buffer : {&index_buffer, &adjacency_offsets, &adjacency, &triangles, &render_to_vertex})
    buffer->destroy(device);
}

void GpuAsset::Impl::destroy_pending(bool all) {
  auto done = [&](Pending& p) {
    if (!all && p.release_at > frame_counter) return false;
    for (const PairSet& s : p.sets) vkFreeDescriptorSets(context.device, pair_pools[s.pool], 1, &s.set);
    p.buffer.destroy(context.device);
    return true;
  };
  pending.erase(std::remove_if(pending.begin(), pending.end(), done), pending.end());
}

Result<VkDescriptorSet> GpuAsset::Impl::pair_set(uint32_t segment0, uint32_t segment1) {
  const auto key = std::make_pair(segment0, segment1);
  if (auto it = pair_sets.find(key); it != pair_sets.end()) return it->second.set;
  PairSet pair;
  bool allocated = false;
  for (uint32_t p = 0; p < pair_pools.size() && !allocated; ++p) {
    Result<VkDescriptorSet> set = allocate_set(context.device, pair_pools[p], segment_set_layout);
    if (set) {
      pair = PairSet{set.value(), p};
      allocated = true;
    }
  }
  if (!allocated) {
    Result<VkDescriptorPool> pool = create_pool(context.device, kPairSetsPerPool, 6 * kPairSetsPerPool, true);
    if (!pool) return pool.error();
    pair_pools.push_back(pool.value());
    Result<VkDescriptorSet> set = allocate_set(context.device, pool.value(), segment_set_layout);
    if (!set) return set.error();
    pair = PairSet{set.value(), uint32_t(pair_pools.size() - 1)};
  }
  const GpuSegment& a = segments[segment0];
  const GpuSegment& b = segments[segment1];
  VkDescriptorBufferInfo infos[6];
  for (int i = 0; i < 3; ++i) {
    infos[i] = {a.buffer.buffer, a.offsets[i], a.ranges[i]};
    infos[3 + i] = {b.buffer.buffer, b.offsets[i], b.ranges[i]};
  }
  write_storage_set(context.device, pair.set, infos);
  pair_sets.emplace(key, pair);
  return pair.set;
}

GpuAsset::GpuAsset(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GpuAsset::~GpuAsset() = default;

Result<std::unique_ptr<GpuAsset>> GpuAsset::create(const DeviceContext& context, const Topology& topology,
                                                   const StreamLayout& layout, const GpuAssetOptions& options) {
  if (context.device == VK_NULL_HANDLE || context.physical_device == VK_NULL_HANDLE)
    return make_error(ErrorCode::invalid_argument, "GPU asset: the device context has no device");
  const uint32_t v_count = topology.vertex_count;
  if (layout.vertex_count != v_count)
    return make_error(ErrorCode::invalid_argument, "GPU asset: layout has " + std::to_string(layout.vertex_count) +
                                                       " vertices, topology " + std::to_string(v_count));
  if (topology.triangles.size() % 3 || topology.render_triangles.size() % 3)
    return make_error(ErrorCode::invalid_argument, "GPU asset: triangle lists must hold 3 indices per triangle");
  for (uint32_t index : topology.triangles)
    if (index >= v_count) return make_error(ErrorCode::invalid_argument, "GPU asset: triangle index out of range");
  for (uint32_t index : topology.render_to_vertex)
    if (index >= v_count) return make_error(ErrorCode::invalid_argument, "GPU asset: render_to_vertex out of range");
  const uint32_t r_count = topology.render_vertex_count();
  for (uint32_t index : topology.render_triangles)
    if (index >= r_count) return make_error(ErrorCode::invalid_argument, "GPU asset: render triangle index out of range");
  if (options.frames_in_flight == 0 || options.workgroup_size == 0)
    return make_error(ErrorCode::invalid_argument, "GPU asset: frames_in_flight and workgroup_size must be positive");

  auto impl = std::make_unique<Impl>();
  impl->context = context;
  impl->options = options;
  impl->layout = layout;
  impl->vertex_count = v_count;
  impl->render_vertex_count = r_count;
  impl->index_count = uint32_t(topology.render_triangles.size());
  impl->segments.resize(layout.segments.size());

  VkPhysicalDeviceProperties properties;
  vkGetPhysicalDeviceProperties(context.physical_device, &properties);
  impl->storage_alignment = std::max<VkDeviceSize>(4, properties.limits.minStorageBufferOffsetAlignment);
  impl->max_storage_range = properties.limits.maxStorageBufferRange;
  impl->max_group_count_x = std::max(1u, properties.limits.maxComputeWorkGroupCount[0]);  // >= 65535 by the spec
  // Rows of max_group_count_x groups (gpu_instance.cpp dispatch_items): the rows must fit too.
  const uint64_t groups = (uint64_t(std::max(v_count, r_count)) + options.workgroup_size - 1) / options.workgroup_size;
  if ((groups + impl->max_group_count_x - 1) / impl->max_group_count_x > properties.limits.maxComputeWorkGroupCount[1])
    return make_error(ErrorCode::limit_exceeded, "GPU asset: more vertices than the device's work group counts reach");
  if (options.workgroup_size > properties.limits.maxComputeWorkGroupSize[0] ||
      options.workgroup_size > properties.limits.maxComputeWorkGroupInvocations)
    return make_error(ErrorCode::invalid_argument, "GPU asset: workgroup size beyond the device's limit");
  uint32_t family_count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(context.physical_device, &family_count, nullptr);
  std::vector<VkQueueFamilyProperties> families(family_count);
  vkGetPhysicalDeviceQueueFamilyProperties(context.physical_device, &family_count, families.data());
  if (context.queue_family_index >= family_count ||
      !(families[context.queue_family_index].queueFlags & VK_QUEUE_COMPUTE_BIT))
    return make_error(ErrorCode::invalid_argument, "GPU asset: the queue family does not support compute");
  impl->graphics_queue = families[context.queue_family_index].queueFlags & VK_QUEUE_GRAPHICS_BIT;

  const uint64_t per_binding_limit = impl->max_storage_range;
  auto too_big = [&](uint64_t bytes) { return bytes > per_binding_limit; };
  if (too_big(uint64_t(r_count) * 24) || too_big(uint64_t(v_count) * 12) || too_big(topology.triangles.size() * 4ull))
    return make_error(ErrorCode::limit_exceeded, "GPU asset: mesh larger than the device's maxStorageBufferRange");

  // Topology buffers.
  const VertexTriangleAdjacency adjacency = build_vertex_triangle_adjacency(topology.triangles, v_count);
  const VkBufferUsageFlags storage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  struct Upload { Buffer* target; const std::vector<uint32_t>* data; VkBufferUsageFlags usage; };
  const Upload uploads[] = {
      {&impl->index_buffer, &topology.render_triangles, VK_BUFFER_USAGE_INDEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT},
      {&impl->adjacency_offsets, &adjacency.offsets, storage},
      {&impl->adjacency, &adjacency.triangles, storage},
      {&impl->triangles, &topology.triangles, storage},
      {&impl->render_to_vertex, &topology.render_to_vertex, storage},
  };
  for (const Upload& u : uploads) {
    Result<Buffer> buffer = upload_array(context, u.data->data(), u.data->size() * sizeof(uint32_t), u.usage);
    if (!buffer) return buffer.error();
    *u.target = buffer.value();
    impl->topology_bytes += u.target->allocated;
  }

  // Layouts and pipelines.
  const VkDevice device = context.device;
  auto layout_or = [](Result<VkDescriptorSetLayout> r, VkDescriptorSetLayout& out) -> Result<void> {
    if (!r) return r.error();
    out = r.value();
    return {};
  };
  CODDYAC_TRY(layout_or(create_storage_set_layout(device, 6), impl->segment_set_layout));
  CODDYAC_TRY(layout_or(create_storage_set_layout(device, 4), impl->topology_set_layout));
  CODDYAC_TRY(layout_or(create_storage_set_layout(device, 2), impl->instance_set_layout));
  Result<VkPipelineLayout> reconstruct_layout =
      create_pipeline_layout(device, impl->segment_set_layout, impl->instance_set_layout, sizeof(ReconstructPush));
  if (!reconstruct_layout) return reconstruct_layout.error();
  impl->reconstruct_layout = reconstruct_layout.value();
  Result<VkPipelineLayout> normals_layout =
      create_pipeline_layout(device, impl->topology_set_layout, impl->instance_set_layout, sizeof(uint32_t));
  if (!normals_layout) return normals_layout.error();
  impl->normals_layout = normals_layout.value();

  const bool fp16 = options.precision == StoragePrecision::fp16;
  Result<VkPipeline> reconstruct =
      fp16 ? create_compute_pipeline(device, impl->reconstruct_layout, reconstruct_fp16_comp_spv,
                                     sizeof(reconstruct_fp16_comp_spv), options.workgroup_size)
           : create_compute_pipeline(device, impl->reconstruct_layout, reconstruct_comp_spv, sizeof(reconstruct_comp_spv),
                                     options.workgroup_size);
  if (!reconstruct) return reconstruct.error();
  impl->reconstruct_pipeline = reconstruct.value();
  Result<VkPipeline> normals =
      create_compute_pipeline(device, impl->normals_layout, normals_comp_spv, sizeof(normals_comp_spv), options.workgroup_size);
  if (!normals) return normals.error();
  impl->normals_pipeline = normals.value();

  Result<VkDescriptorPool> pool = create_pool(device, 1, 4, false);
  if (!pool) return pool.error();
  impl->topology_pool = pool.value();
  Result<VkDescriptorSet> set = allocate_set(device, impl->topology_pool, impl->topology_set_layout);
  if (!set) return set.error();
  impl->topology_set = set.value();
  const VkDescriptorBufferInfo infos[4] = {
      {impl->adjacency_offsets.buffer, 0, VK_WHOLE_SIZE},
      {impl->adjacency.buffer, 0, VK_WHOLE_SIZE},
      {impl->triangles.buffer, 0, VK_WHOLE_SIZE},
      {impl->render_to_vertex.buffer, 0, VK_WHOLE_SIZE},
  };
  write_storage_set(device, impl->topology_set, infos);

  return std::unique_ptr<GpuAsset>(new GpuAsset(std::move(impl)));
}

Result<void> GpuAsset::upload_segment(uint32_t segment, const DecodedSegment& decoded) {
  Impl& s = *impl_;
  if (segment >= s.layout.segments.size())
    return make_error(ErrorCode::invalid_argument, "upload: segment " + std::to_string(segment) + " out of range");
  const SegmentInfo& info = s.layout.segments[segment];
  const uint64_t v = decoded.vertex_count, k = decoded.basis_count, f = decoded.frame_count;
  if (v != s.vertex_count || f != info.frame_count || k != info.basis_count || f == 0)
    return make_error(ErrorCode::invalid_argument, "upload: segment " + std::to_string(segment) + " shape differs from the layout");
  if (decoded.coefficients.size() != v * k || decoded.basis.size() != k * 3 * f || decoded.mean.size() != 3 * f)
    return make_error(ErrorCode::invalid_argument, "upload: segment " + std::to_string(segment) + " array sizes do not match its shape");

  const bool fp16 = s.options.precision == StoragePrecision::fp16;
  const uint64_t element = fp16 ? 2 : 4;
  const uint64_t counts[3] = {v * k, k * 3 * f, 3 * f};
  GpuSegment gpu;
  gpu.frame_count = uint32_t(f);
  gpu.basis_count = uint32_t(k);
  VkDeviceSize offset = 0;
  for (int i = 0; i < 3; ++i) {
    const uint64_t bytes = i == 2 ? counts[i] * 4 : align_up(counts[i] * element, 4);
    gpu.ranges[i] = std::max<uint64_t>(bytes, 4);
    if (gpu.ranges[i] > s.max_storage_range)
      return make_error(ErrorCode::limit_exceeded, "upload: segment " + std::to_string(segment) +
                                                       " has an array larger than maxStorageBufferRange");
    offset = align_up(offset, s.storage_alignment);
    gpu.offsets[i] = offset;
    offset += gpu.ranges[i];
  }
  Result<Buffer> buffer = create_buffer(s.context.physical_device, s.context.device, offset,
                                        VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, MemoryKind::host_visible);
  if (!buffer) return buffer.error();
  gpu.buffer = buffer.value();
  auto* bytes = static_cast<uint8_t*>(gpu.buffer.mapped);
  if (!fp16) {
    std::memcpy(bytes + gpu.offsets[0], decoded.coefficients.data(), counts[0] * 4);
    std::memcpy(bytes + gpu.offsets[1], decoded.basis.data(), counts[1] * 4);
  } else {
    // Both arrays normalised to a largest magnitude of 1, so that halves keep their full
    // precision (and never overflow or go subnormal early) whatever the model's units; the
    // shader multiplies the sum of the products by their two maxima, in fp32.
    double max_c = 0.0, max_b = 0.0;
    for (float c : decoded.coefficients) max_c = std::max(max_c, double(std::fabs(c)));
    for (float b : decoded.basis) max_b = std::max(max_b, double(std::fabs(b)));
    if (!(max_c > 0.0)) max_c = 1.0;
    if (!(max_b > 0.0)) max_b = 1.0;
    auto pack = [](uint8_t* out, const std::vector<float>& values, double factor) {
      std::vector<uint16_t> halves(values.size() + 1, 0);
      for (size_t i = 0; i < values.size(); ++i) halves[i] = float_to_half(float(double(values[i]) * factor));
      std::memcpy(out, halves.data(), align_up(values.size() * 2, 4));
    };
    pack(bytes + gpu.offsets[0], decoded.coefficients, 1.0 / max_c);
    pack(bytes + gpu.offsets[1], decoded.basis, 1.0 / max_b);
    gpu.product_scale = float(max_c * max_b);
  }
  std::memcpy(bytes + gpu.offsets[2], decoded.mean.data(), counts[2] * 4);

  release_segment(segment);
  s.segment_bytes += gpu.buffer.allocated;
  s.resident_segments += 1;
  s.segments[segment] = gpu;
  return {};
}

bool GpuAsset::is_resident(uint32_t segment) const {
  return segment < impl_->segments.size() && impl_->segments[segment].buffer.buffer != VK_NULL_HANDLE;
}

void GpuAsset::release_segment(uint32_t segment) {
  Impl& s = *impl_;
  if (!is_resident(segment)) return;
  Impl::Pending pending;
  pending.release_at = s.frame_counter + s.options.frames_in_flight;
  pending.buffer = s.segments[segment].buffer;
  for (auto it = s.pair_sets.begin(); it != s.pair_sets.end();) {
    if (it->first.first == segment || it->first.second == segment) {
      pending.sets.push_back(it->second);
      it = s.pair_sets.erase(it);
    } else {
      ++it;
    }
  }
  s.segment_bytes -= pending.buffer.allocated;
  s.resident_segments -= 1;
  s.segments[segment] = GpuSegment{};
  s.pending.push_back(std::move(pending));
}

void GpuAsset::next_frame() {
  impl_->frame_counter += 1;
  impl_->destroy_pending(false);
}

GpuMemoryStats GpuAsset::memory() const {
  GpuMemoryStats stats;
  stats.topology_bytes = impl_->topology_bytes;
  stats.segment_bytes = impl_->segment_bytes;
  stats.resident_segments = impl_->resident_segments;
  for (const Impl::Pending& p : impl_->pending) stats.pending_release_bytes += p.buffer.allocated;
  return stats;
}

const StreamLayout& GpuAsset::layout() const { return impl_->layout; }
const GpuAssetOptions& GpuAsset::options() const { return impl_->options; }
uint32_t GpuAsset::vertex_count() const { return impl_->vertex_count; }
uint32_t GpuAsset::render_vertex_count() const { return impl_->render_vertex_count; }
uint32_t GpuAsset::index_count() const { return impl_->index_count; }
VkBuffer GpuAsset::index_buffer() const { return impl_->index_buffer.buffer; }

}  // namespace coddyac::vk
