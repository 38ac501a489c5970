// Draws an animated mesh: a vertex buffer of (position, normal) per render vertex written each
// frame by the runtime's reconstruction, plus static per-mesh data uploaded once (indices,
// texcoords, materials with their base colour textures). Triangles are shaded with lambert +
// ambient; point mode draws the vertices as points, optionally a uniform subsample of them.
//
// Pipelines use dynamic rendering, so one renderer serves any target with its colour format.
#pragma once

#include "image_codec.h"
#include "vk_context.h"

#include <array>
#include <glm/glm.hpp>
#include <memory>
#include <optional>
#include <vector>

namespace coddyac::player {

// How positions and normals sit in the runtime's vertex buffer (both 3 floats).
struct VertexLayout {
  uint32_t stride = 24;
  uint32_t position_offset = 0;
  uint32_t normal_offset = 12;
};

struct MeshMaterialData {
  std::array<float, 4> base_color{1, 1, 1, 1};
  std::optional<RgbaImage> base_color_image;
  uint32_t first_triangle = 0;
  uint32_t triangle_count = 0;
};

// The static part of a mesh, on the CPU.
struct MeshData {
  uint32_t vertex_count = 0;       // render vertices
  std::vector<uint32_t> indices;   // 3 per triangle, over render vertices
  std::vector<float> texcoords;    // 2 per render vertex, or empty
  std::vector<MeshMaterialData> materials;  // ranges cover `indices`
};

class GpuMesh {
 public:
  ~GpuMesh();
  GpuMesh(const GpuMesh&) = delete;
  GpuMesh& operator=(const GpuMesh&) = delete;
  uint32_t vertex_count() const { return vertex_count_; }
  uint32_t triangle_count() const { return triangle_count_; }

 private:
  friend class MeshRenderer;
  explicit GpuMesh(const VulkanContext& context) : context_(context) {}
  struct Material {
    std::array<float, 4> base_color{};
    bool textured = false;
    VkDescriptorSet descriptor = VK_NULL_HANDLE;
    uint32_t first_index = 0;
    uint32_t index_count = 0;
  };
  const VulkanContext& context_;
  uint32_t vertex_count_ = 0;
  uint32_t triangle_count_ = 0;
  Buffer indices_;
  Buffer point_indices_;  // every vertex, coarse-to-fine order (see draw)
  Buffer texcoords_;
  std::vector<Image> textures_;  // textures_[0]: 1x1 white for untextured materials
  VkDescriptorPool descriptor_pool_ = VK_NULL_HANDLE;
  std::vector<Material> materials_;
};

struct DrawParams {
  glm::mat4 view_proj{1.0f};
  glm::vec3 light_dir{0, 0, 1};  // towards the light
  float ambient = 0.25f;
  bool points = false;
  float point_size = 2.0f;
  uint32_t point_stride = 1;  // draw one vertex in point_stride (a power of two)
  VkRect2D area{};            // viewport and scissor
};

class MeshRenderer {
 public:
  static Result<std::unique_ptr<MeshRenderer>> create(const VulkanContext& context, VkFormat color_format,
                                                      const VertexLayout& layout);
  ~MeshRenderer();
  MeshRenderer(const MeshRenderer&) = delete;
  MeshRenderer& operator=(const MeshRenderer&) = delete;

  Result<std::unique_ptr<GpuMesh>> upload(const MeshData& mesh);
  // Records the draw inside an active dynamic rendering pass.
  void draw(VkCommandBuffer cmd, const GpuMesh& mesh, VkBuffer vertex_buffer, VkDeviceSize vertex_offset,
            const DrawParams& params) const;

 private:
  explicit MeshRenderer(const VulkanContext& context) : context_(context) {}
  Result<void> init(VkFormat color_format, const VertexLayout& layout);
  Result<Image> upload_texture(const RgbaImage& image);

  const VulkanContext& context_;
  VkSampler sampler_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout pipeline_layout_ = VK_NULL_HANDLE;
  VkPipeline triangles_ = VK_NULL_HANDLE;
  VkPipeline points_ = VK_NULL_HANDLE;
};

// Builds a pipeline for dynamic rendering with one colour attachment (and depth when
// depth_format is not UNDEFINED); shared by the mesh and the overlay.
struct PipelineDesc {
  std::span<const uint32_t> vertex_spirv;
  std::span<const uint32_t> fragment_spirv;
  std::vector<VkVertexInputBindingDescription> bindings;
  std::vector<VkVertexInputAttributeDescription> attributes;
  VkPrimitiveTopology topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  VkFormat color_format = VK_FORMAT_UNDEFINED;
  VkFormat depth_format = VK_FORMAT_UNDEFINED;
  bool depth_test = true;  // test and write depth (when there is a depth attachment)
  bool blend = false;
  VkPipelineLayout layout = VK_NULL_HANDLE;
};
Result<VkPipeline> create_graphics_pipeline(VkDevice device, const PipelineDesc& desc);

}  // namespace coddyac::player
