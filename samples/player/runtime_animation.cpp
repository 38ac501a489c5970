// A .cmp played through the runtime: coddyac::vk::Player decodes segments on its streamer's
// background thread, uploads them and records the compute reconstruction (positions + normals)
// into the instance's vertex buffer.
#include "animation.h"

#include "image_codec.h"

#include <coddyac/asset.h>
#include <coddyac/streamer.h>
#include <coddyac/vulkan.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>

namespace coddyac::player {

namespace {

// Measures the decode time of each segment (the streamer's thread calls decode()).
class TimedSegmentSource final : public SegmentSource {
 public:
  explicit TimedSegmentSource(std::shared_ptr<const AssetSegmentSource> inner) : inner_(std::move(inner)) {}
  const StreamLayout& layout() const override { return inner_->layout(); }
  Result<DecodedSegment> decode(uint32_t segment) const override {
    const auto start = std::chrono::steady_clock::now();
    Result<DecodedSegment> decoded = inner_->decode(segment);
    last_decode_ms_.store(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    return decoded;
  }
  double last_decode_ms() const { return last_decode_ms_.load(); }

 private:
  std::shared_ptr<const AssetSegmentSource> inner_;
  mutable std::atomic<double> last_decode_ms_{0.0};
};

class RuntimeAnimation final : public Animation {
 public:
  Result<void> open(const VulkanContext& context, const std::string& path) {
    Result<Asset> asset = Asset::open_file(path);
    if (!asset) return asset.error();  // its message names the file
    Result<std::shared_ptr<AssetSegmentSource>> source = AssetSegmentSource::create(*asset);
    if (!source) return make_error(source.error().code, path + ": " + source.error().message);
    topology_ = (*source)->topology();
    source_ = std::make_shared<TimedSegmentSource>(*source);

    const Topology& topo = *topology_;
    if (Result<void> r = build_mesh(topo, path); !r) return r;
    for (const ClipInfo& clip : asset->clips()) {
      ClipDesc desc;
      desc.name = clip.name;
      desc.frames_per_second = clip.frames_per_second;
      desc.frame_count = clip.frame_count;
      desc.bounds.min = glm::vec3(clip.bounds_min[0], clip.bounds_min[1], clip.bounds_min[2]);
      desc.bounds.max = glm::vec3(clip.bounds_max[0], clip.bounds_max[1], clip.bounds_max[2]);
      for (uint32_t s = clip.first_segment; s < clip.first_segment + clip.segment_count && s < asset->segments().size(); ++s)
        desc.max_bases = std::max(desc.max_bases, asset->segments()[s].basis_count);
      clips_.push_back(desc);
      info_.raw_bytes += uint64_t(clip.frame_count) * asset->source_vertex_count() * 3 * sizeof(float);
    }
    if (clips_.empty()) return make_error(ErrorCode::invalid_argument, path + ": the asset has no clip");
    info_.name = std::filesystem::path(path).filename().string();
    info_.vertices = topo.render_vertex_count();
    info_.welded_vertices = topo.vertex_count;
    info_.triangles = uint32_t(topo.render_triangles.size() / 3);
    info_.file_bytes = asset->file_size();

    vk::DeviceContext device{context.instance(), context.physical_device(), context.device(), context.queue(),
                             context.queue_family()};
    Result<std::unique_ptr<vk::Player>> player = vk::Player::create(device, topology_, source_);
    if (!player) return make_error(player.error().code, path + ": " + player.error().message);
    player_ = std::move(*player);
    Result<vk::InstanceId> instance = player_->add_instance(PlaybackPosition{});
    if (!instance) return instance.error();
    instance_ = *instance;
    return {};
  }

  const AnimationInfo& info() const override { return info_; }
  const std::vector<ClipDesc>& clips() const override { return clips_; }
  const MeshData& mesh() const override { return mesh_; }

  Result<void> set_position(uint32_t clip, double time_seconds, float speed) override {
    return player_->set_position(instance_, PlaybackPosition{clip, time_seconds, speed, true});
  }
  void set_basis_limit(uint32_t basis_limit) override { player_->set_basis_limit(basis_limit); }

  Result<void> update(bool wait) override {
    CODDYAC_TRY(player_->update());
    if (wait) {
      // Headless: the exact frame must be drawn, so let the streamer finish, then upload.
      if (!player_->streamer().wait_idle(120.0))
        return make_error(ErrorCode::internal, "timed out waiting for the streamer to decode");
      CODDYAC_TRY(player_->update());
      wait_checked_ = true;
    }
    return {};
  }

  Result<void> record(VkCommandBuffer cmd, uint32_t) override {
    const uint64_t stale_before = player_->stats().frames_stale;
    player_->record(cmd);
    const vk::Player::Stats stats = player_->stats();
    // A segment that does not decode is a damaged file, in the window as headless (the window
    // would otherwise go on showing nothing).
    if (stats.streamer.decode_failures > 0)
      return make_error(ErrorCode::corrupt, info_.name + ": " + stats.streamer.last_error);
    if (wait_checked_ && stats.frames_stale != stale_before)
      return make_error(ErrorCode::internal, "the requested frame could not be reconstructed: its segments are not resident");
    wait_checked_ = false;
    return {};
  }
  bool has_frame() const override { return player_->has_frame(instance_); }
  VkBuffer vertex_buffer() const override { return player_->vertex_buffer(instance_); }
  AnimationTimings timings() const override {
    const vk::Player::Stats stats = player_->stats();
    return {source_->last_decode_ms(), stats.streamer.decoded, stats.frames_stale};
  }

 private:
  Result<void> build_mesh(const Topology& topo, const std::string& path) {
    mesh_.vertex_count = topo.render_vertex_count();
    mesh_.indices = topo.render_triangles;
    mesh_.texcoords = topo.texcoords;
    std::map<int32_t, RgbaImage> decoded;
    for (const MaterialRange& range : topo.material_ranges) {
      MeshMaterialData material;
      material.first_triangle = range.first_triangle;
      material.triangle_count = range.triangle_count;
      if (range.material < topo.materials.size()) {
        const Material& source = topo.materials[range.material];
        material.base_color = source.base_color_factor;
        const int32_t image = source.base_color_image;
        // A texture needs texcoords; an image that does not decode is reported and skipped.
        if (image >= 0 && size_t(image) < topo.images.size() && !topo.texcoords.empty()) {
          auto it = decoded.find(image);
          if (it == decoded.end()) {
            Result<RgbaImage> pixels = decode_image(topo.images[size_t(image)].encoded);
            if (pixels) {
              it = decoded.emplace(image, std::move(*pixels)).first;
            } else {
              std::fprintf(stderr, "coddyac-player: %s: image %d: %s (drawn untextured)\n", path.c_str(), image,
                           pixels.error().describe().c_str());
            }
          }
          if (it != decoded.end()) material.base_color_image = it->second;
        }
      }
      mesh_.materials.push_back(std::move(material));
    }
    return {};
  }

  std::shared_ptr<const Topology> topology_;
  std::shared_ptr<TimedSegmentSource> source_;
  std::unique_ptr<vk::Player> player_;
  vk::InstanceId instance_ = 0;
  AnimationInfo info_;
  std::vector<ClipDesc> clips_;
  MeshData mesh_;
  bool wait_checked_ = false;
};

}  // namespace

Result<std::unique_ptr<Animation>> open_runtime_animation(const VulkanContext& context, const std::string& path) {
  auto animation = std::make_unique<RuntimeAnimation>();
  if (Result<void> r = animation->open(context, path); !r) return r.error();
  return std::unique_ptr<Animation>(std::move(animation));
}

}  // namespace coddyac::player
