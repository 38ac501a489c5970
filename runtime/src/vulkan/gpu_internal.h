// Internals shared by the GPU asset, instances and the player (not part of the public API).
#pragma once

#include <coddyac/vulkan.h>

#include "vulkan/vulkan_util.h"

#include <cstdint>
#include <map>
#include <span>
#include <utility>
#include <vector>

namespace coddyac::vk {

// Push constants of reconstruct*.comp (must match the shader's block).
struct ReconstructPush {
  uint32_t vertex_count;
  uint32_t basis_count_a, basis_count_b;
  uint32_t basis_used_a, basis_used_b;
  uint32_t row_a, row_b;
  uint32_t frame_a, frame_b;
  float weight;
  float scale_a, scale_b;  // fp16 storage: the factor the normalised products are multiplied by
};

// One uploaded segment: one buffer holding three aligned regions (coefficients, basis, mean).
struct GpuSegment {
  Buffer buffer;
  VkDeviceSize offsets[3] = {};
  VkDeviceSize ranges[3] = {};
  uint32_t frame_count = 0;
  uint32_t basis_count = 0;
  float product_scale = 1.0f;  // fp16: largest |coefficient| x largest |basis value|
};

struct GpuAsset::Impl {
  DeviceContext context;
  GpuAssetOptions options;
  StreamLayout layout;
  uint32_t vertex_count = 0;
  uint32_t render_vertex_count = 0;
  uint32_t index_count = 0;
  VkDeviceSize storage_alignment = 4;
  VkDeviceSize max_storage_range = 0;
  uint32_t max_group_count_x = 65535;  // maxComputeWorkGroupCount[0]
  bool graphics_queue = false;  // whether vertex stages may appear in barriers

  Buffer index_buffer, adjacency_offsets, adjacency, triangles, render_to_vertex;
  uint64_t topology_bytes = 0;

  VkDescriptorSetLayout segment_set_layout = VK_NULL_HANDLE;   // 6 storage buffers
  VkDescriptorSetLayout topology_set_layout = VK_NULL_HANDLE;  // 4 storage buffers
  VkDescriptorSetLayout instance_set_layout = VK_NULL_HANDLE;  // 2 storage buffers
  VkPipelineLayout reconstruct_layout = VK_NULL_HANDLE;
  VkPipelineLayout normals_layout = VK_NULL_HANDLE;
  VkPipeline reconstruct_pipeline = VK_NULL_HANDLE;
  VkPipeline normals_pipeline = VK_NULL_HANDLE;
  VkDescriptorPool topology_pool = VK_NULL_HANDLE;
  VkDescriptorSet topology_set = VK_NULL_HANDLE;

  // Descriptor sets of segment pairs (segment0, segment1), written once, freed with the segments.
  struct PairSet {
    VkDescriptorSet set = VK_NULL_HANDLE;
    uint32_t pool = 0;
  };
  std::vector<VkDescriptorPool> pair_pools;
  std::map<std::pair<uint32_t, uint32_t>, PairSet> pair_sets;

  std::vector<GpuSegment> segments;  // by segment index; buffer == null when not resident
  uint64_t segment_bytes = 0;
  uint32_t resident_segments = 0;

  struct Pending {
    uint64_t release_at = 0;
    Buffer buffer;
    std::vector<PairSet> sets;
  };
  std::vector<Pending> pending;
  uint64_t frame_counter = 0;

  ~Impl();
  // The set binding the two segments (allocated and written on first use). Both resident.
  Result<VkDescriptorSet> pair_set(uint32_t segment0, uint32_t segment1);
  void destroy_pending(bool all);
};

struct GpuInstance::Impl {
  GpuAsset::Impl* asset = nullptr;
  Buffer welded_positions;  // 3 floats per welded vertex
  Buffer vertices;          // 6 floats per render vertex
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VkDescriptorSet set = VK_NULL_HANDLE;
  ~Impl();
};

Result<VkDescriptorSet> allocate_set(VkDevice device, VkDescriptorPool pool, VkDescriptorSetLayout layout);
// Writes buffers[i] to binding i (storage buffers).
void write_storage_set(VkDevice device, VkDescriptorSet set, std::span<const VkDescriptorBufferInfo> buffers);

// Checks that `frame` can be recorded for `asset` and fills the push constants.
Result<ReconstructPush> prepare_frame(const GpuAsset::Impl& asset, const InstanceFrame& frame);

}  // namespace coddyac::vk
