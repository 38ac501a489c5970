// The procedural demo: a UV sphere with travelling ripples and a checker texture, so the player
// can be tried (and its rendering tested) without any asset. Positions and normals are computed
// on the CPU into a host-visible staging buffer per frame slot and copied to the vertex buffer
// by the recorded commands, like the runtime's compute pass would write it.
#include "animation.h"

#include <cmath>
#include <cstring>

namespace coddyac::player {

namespace {

constexpr uint32_t kRings = 48;     // latitude steps
constexpr uint32_t kSegments = 96;  // longitude steps
constexpr float kPi = 3.14159265358979f;

class DemoAnimation final : public Animation {
 public:
  DemoAnimation(const VulkanContext& context) : context_(context) {}
  ~DemoAnimation() override {
    for (Buffer& b : staging_) context_.destroy(b);
    context_.destroy(vertices_);
  }

  Result<void> init(uint32_t frame_slots) {
    // (kSegments + 1) columns so the texture seam has its own vertices.
    const uint32_t columns = kSegments + 1;
    mesh_.vertex_count = (kRings + 1) * columns;
    for (uint32_t r = 0; r <= kRings; ++r)
      for (uint32_t s = 0; s <= kSegments; ++s) {
        mesh_.texcoords.push_back(float(s) / kSegments);
        mesh_.texcoords.push_back(float(r) / kRings);
      }
    for (uint32_t r = 0; r < kRings; ++r)
      for (uint32_t s = 0; s < kSegments; ++s) {
        const uint32_t a = r * columns + s, b = a + 1, c = a + columns, d = c + 1;
        mesh_.indices.insert(mesh_.indices.end(), {a, c, b, b, c, d});
      }
    MeshMaterialData material;
    material.base_color = {0.9f, 0.8f, 0.6f, 1.0f};
    RgbaImage checker;
    checker.width = checker.height = 64;
    checker.pixels.resize(64 * 64 * 4);
    for (uint32_t y = 0; y < 64; ++y)
      for (uint32_t x = 0; x < 64; ++x) {
        const bool dark = ((x / 8) + (y / 8)) % 2 == 1;
        uint8_t* p = checker.pixel(x, y);
        p[0] = dark ? 70 : 250, p[1] = dark ? 110 : 240, p[2] = dark ? 200 : 230, p[3] = 255;
      }
    material.base_color_image = std::move(checker);
    material.triangle_count = uint32_t(mesh_.indices.size() / 3);
    mesh_.materials.push_back(std::move(material));

    ClipDesc ripple{"ripple", 30.0f, 60, {glm::vec3(-1.3f), glm::vec3(1.3f)}, 0};
    ClipDesc pulse{"pulse", 30.0f, 45, {glm::vec3(-1.5f), glm::vec3(1.5f)}, 0};
    clips_ = {ripple, pulse};
    info_.name = "demo";
    info_.vertices = info_.welded_vertices = mesh_.vertex_count;
    info_.triangles = uint32_t(mesh_.indices.size() / 3);
    info_.raw_bytes = uint64_t(ripple.frame_count + pulse.frame_count) * mesh_.vertex_count * 12;
    info_.file_bytes = info_.raw_bytes;  // nothing is compressed

    const VkDeviceSize bytes = VkDeviceSize(mesh_.vertex_count) * 24;
    Result<Buffer> vertices = context_.create_buffer(
        bytes, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
        false);
    if (!vertices) return vertices.error();
    vertices_ = *vertices;
    for (uint32_t i = 0; i < frame_slots; ++i) {
      Result<Buffer> staging = context_.create_buffer(bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
      if (!staging) return staging.error();
      staging_.push_back(*staging);
    }
    return {};
  }

  const AnimationInfo& info() const override { return info_; }
  const std::vector<ClipDesc>& clips() const override { return clips_; }
  const MeshData& mesh() const override { return mesh_; }

  Result<void> set_position(uint32_t clip, double time_seconds, float) override {
    if (clip >= clips_.size()) return make_error(ErrorCode::invalid_argument, "demo: no clip " + std::to_string(clip));
    clip_ = clip;
    time_ = time_seconds;
    return {};
  }
  void set_basis_limit(uint32_t) override {}
  Result<void> update(bool) override { return {}; }

  Result<void> record(VkCommandBuffer cmd, uint32_t slot) override {
    if (slot >= staging_.size()) return make_error(ErrorCode::invalid_argument, "demo: frame slot out of range");
    write_frame(static_cast<float*>(staging_[slot].mapped));
    // Earlier draws read the vertex buffer: order the copy after them, then before vertex input.
    VkBufferMemoryBarrier2 barriers[2]{};
    for (VkBufferMemoryBarrier2& b : barriers) {
      b.sType = VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER_2;
      b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
      b.buffer = vertices_.buffer;
      b.size = VK_WHOLE_SIZE;
    }
    barriers[0].srcStageMask = VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT;
    barriers[0].srcAccessMask = VK_ACCESS_2_NONE;
    barriers[0].dstStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
    barriers[0].dstAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    barriers[1].srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
    barriers[1].srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    barriers[1].dstStageMask = VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT;
    barriers[1].dstAccessMask = VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT;
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.bufferMemoryBarrierCount = 1;
    dep.pBufferMemoryBarriers = &barriers[0];
    vkCmdPipelineBarrier2(cmd, &dep);
    VkBufferCopy region{0, 0, vertices_.size};
    vkCmdCopyBuffer(cmd, staging_[slot].buffer, vertices_.buffer, 1, &region);
    dep.pBufferMemoryBarriers = &barriers[1];
    vkCmdPipelineBarrier2(cmd, &dep);
    has_frame_ = true;
    return {};
  }
  bool has_frame() const override { return has_frame_; }
  VkBuffer vertex_buffer() const override { return vertices_.buffer; }
  AnimationTimings timings() const override { return {}; }

 private:
  // Radius of the surface at (polar angle theta, azimuth phi) for the current time.
  float radius(float theta, float phi) const {
    const float t = float(time_);
    if (clip_ == 0) return 1.0f + 0.12f * std::sin(6.0f * theta - 2.0f * kPi * t) * std::sin(3.0f * phi);
    return 1.0f + 0.25f * std::sin(2.0f * kPi * t * 0.7f) * std::cos(2.0f * theta);
  }
  glm::vec3 point(float theta, float phi) const {
    const float r = radius(theta, phi);
    return r * glm::vec3(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
  }

  void write_frame(float* out) const {
    const float h = 1e-3f;
    for (uint32_t r = 0; r <= kRings; ++r)
      for (uint32_t s = 0; s <= kSegments; ++s) {
        const float theta = kPi * float(r) / kRings, phi = 2.0f * kPi * float(s) / kSegments;
        const glm::vec3 p = point(theta, phi);
        // Normal from the surface's partial derivatives (central differences); at the poles the
        // azimuth derivative vanishes, so the radial direction stands in.
        const glm::vec3 dt = point(theta + h, phi) - point(theta - h, phi);
        const glm::vec3 dp = point(theta, phi + h) - point(theta, phi - h);
        glm::vec3 n = glm::cross(dp, dt);
        n = glm::length(n) > 1e-12f ? glm::normalize(n) : glm::normalize(p);
        if (glm::dot(n, p) < 0) n = -n;
        std::memcpy(out, &p, 12);
        std::memcpy(out + 3, &n, 12);
        out += 6;
      }
  }

  const VulkanContext& context_;
  AnimationInfo info_;
  std::vector<ClipDesc> clips_;
  MeshData mesh_;
  Buffer vertices_;
  std::vector<Buffer> staging_;
  uint32_t clip_ = 0;
  double time_ = 0.0;
  bool has_frame_ = false;
};

}  // namespace

Result<std::unique_ptr<Animation>> create_demo_animation(const VulkanContext& context, uint32_t frame_slots) {
  auto demo = std::make_unique<DemoAnimation>(context);
  if (Result<void> r = demo->init(frame_slots); !r) return r.error();
  return std::unique_ptr<Animation>(std::move(demo));
}

}  // namespace coddyac::player
