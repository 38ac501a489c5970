// Player: Streamer + GpuAsset + instances. The streamer's thread decodes ahead; update() moves
// what became ready to the GPU (host-visible buffers, a memcpy on this thread, never a wait on
// the decoder) and releases what no instance will need soon; record() rebuilds every instance.
#include <coddyac/vulkan.h>

#include <algorithm>
#include <set>

namespace coddyac::vk {

struct Player::Impl {
  DeviceContext context;
  std::shared_ptr<const Topology> topology;
  std::shared_ptr<const SegmentSource> source;
  PlayerOptions options;
  std::unique_ptr<Streamer> streamer;
  std::unique_ptr<GpuAsset> asset;

  struct Instance {
    bool alive = false;
    PlaybackPosition position;
    std::unique_ptr<GpuInstance> gpu;
    bool has_frame = false;
  };
  std::vector<Instance> instances;  // InstanceId = index; slots of removed instances are reused
  struct Retired {
    uint64_t release_at = 0;
    std::unique_ptr<GpuInstance> gpu;
  };
  std::vector<Retired> retired;
  uint64_t frame_counter = 0;
  Stats stats;

  ~Impl() {
    retired.clear();
    instances.clear();  // before the asset they point into
  }

  Instance* find(InstanceId id) {
    return id < instances.size() && instances[id].alive ? &instances[id] : nullptr;
  }
};

Player::Player(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Player::~Player() = default;

Result<std::unique_ptr<Player>> Player::create(const DeviceContext& context, std::shared_ptr<const Topology> topology,
                                               std::shared_ptr<const SegmentSource> source,
                                               const PlayerOptions& options) {
  if (!topology || !source) return make_error(ErrorCode::invalid_argument, "player: null topology or source");
  auto impl = std::make_unique<Impl>();
  impl->context = context;
  impl->topology = std::move(topology);
  impl->source = std::move(source);
  impl->options = options;
  Result<std::unique_ptr<Streamer>> streamer = Streamer::create(impl->source, options.streamer);
  if (!streamer) return streamer.error();
  impl->streamer = std::move(streamer.value());
  Result<std::unique_ptr<GpuAsset>> asset = GpuAsset::create(context, *impl->topology, impl->source->layout(), options.gpu);
  if (!asset) return asset.error();
  impl->asset = std::move(asset.value());
  return std::unique_ptr<Player>(new Player(std::move(impl)));
}

Result<InstanceId> Player::add_instance(const PlaybackPosition& position) {
  Impl& s = *impl_;
  Result<FrameSample> sample = sample_clip(s.source->layout(), position.clip, position.time_seconds, position.loop);
  if (!sample) return sample.error();
  Result<std::unique_ptr<GpuInstance>> gpu = GpuInstance::create(*s.asset);
  if (!gpu) return gpu.error();
  InstanceId id = 0;
  while (id < s.instances.size() && s.instances[id].alive) ++id;
  if (id == s.instances.size()) s.instances.emplace_back();
  Impl::Instance& instance = s.instances[id];
  instance.alive = true;
  instance.position = position;
  instance.gpu = std::move(gpu.value());
  instance.has_frame = false;
  return id;
}

void Player::remove_instance(InstanceId id) {
  Impl& s = *impl_;
  Impl::Instance* instance = s.find(id);
  if (!instance) return;
  s.retired.push_back(Impl::Retired{s.frame_counter + s.options.gpu.frames_in_flight, std::move(instance->gpu)});
  *instance = Impl::Instance{};
}

Result<void> Player::set_position(InstanceId id, const PlaybackPosition& position) {
  Impl::Instance* instance = impl_->find(id);
  if (!instance) return make_error(ErrorCode::invalid_argument, "player: unknown instance " + std::to_string(id));
  Result<FrameSample> sample = sample_clip(impl_->source->layout(), position.clip, position.time_seconds, position.loop);
  if (!sample) return sample.error();
  instance->position = position;
  return {};
}

Result<PlaybackPosition> Player::position(InstanceId id) const {
  Impl::Instance* instance = impl_->find(id);
  if (!instance) return make_error(ErrorCode::invalid_argument, "player: unknown instance " + std::to_string(id));
  return instance->position;
}

void Player::advance(double dt_seconds) {
  const StreamLayout& layout = impl_->source->layout();
  for (Impl::Instance& instance : impl_->instances) {
    if (!instance.alive) continue;
    PlaybackPosition& p = instance.position;
    p.time_seconds = normalize_clip_time(layout, p.clip, p.time_seconds + dt_seconds * p.speed, p.loop);
  }
}

void Player::set_basis_limit(uint32_t basis_limit) { impl_->options.basis_limit = basis_limit; }

Result<void> Player::update() {
  Impl& s = *impl_;
  s.frame_counter += 1;
  s.asset->next_frame();
  std::erase_if(s.retired, [&](const Impl::Retired& r) { return r.release_at <= s.frame_counter; });

  const StreamLayout& layout = s.source->layout();
  std::vector<PlaybackPosition> positions;
  std::set<uint32_t> now, soon;  // needed by a current sample / within the GPU window
  for (const Impl::Instance& instance : s.instances) {
    if (!instance.alive) continue;
    positions.push_back(instance.position);
    Result<FrameSample> sample = sample_clip(layout, instance.position.clip, instance.position.time_seconds,
                                             instance.position.loop);
    if (sample) now.insert({sample->segment0, sample->segment1});
    for (uint32_t segment : segments_in_window(layout, instance.position, s.options.gpu_window_seconds))
      soon.insert(segment);
  }
  s.streamer->set_positions(positions);

  for (uint32_t segment : soon) {
    if (s.asset->is_resident(segment)) continue;
    // acquire() for what is needed this frame (its misses are the stalls), peek() for prefetch.
    std::shared_ptr<const DecodedSegment> data =
        now.count(segment) ? s.streamer->acquire(segment) : s.streamer->peek(segment);
    if (!data) continue;
    CODDYAC_TRY(s.asset->upload_segment(segment, *data));
    s.stats.segments_uploaded += 1;
  }
  for (uint32_t segment = 0; segment < layout.segments.size(); ++segment) {
    if (s.asset->is_resident(segment) && !soon.count(segment)) {
      s.asset->release_segment(segment);
      s.stats.segments_released += 1;
    }
  }
  return {};
}

void Player::record(VkCommandBuffer command_buffer) {
  Impl& s = *impl_;
  const StreamLayout& layout = s.source->layout();
  std::vector<GpuInstance*> gpus;
  std::vector<InstanceFrame> frames;
  std::vector<Impl::Instance*> shown;
  for (Impl::Instance& instance : s.instances) {
    if (!instance.alive) continue;
    Result<FrameSample> sample = sample_clip(layout, instance.position.clip, instance.position.time_seconds,
                                             instance.position.loop);
    if (!sample || !s.asset->is_resident(sample->segment0)) {
      s.stats.frames_stale += 1;
      continue;
    }
    InstanceFrame frame{sample.value(), s.options.basis_limit};
    if (!s.asset->is_resident(sample->segment1)) {
      frame.sample.segment1 = frame.sample.segment0;
      frame.sample.frame1 = frame.sample.frame0;
      frame.sample.weight = 0.0f;
      s.stats.frames_partial += 1;
    }
    gpus.push_back(instance.gpu.get());
    frames.push_back(frame);
    shown.push_back(&instance);
  }
  if (gpus.empty()) return;
  // Every frame was checked above (resident, in range), so recording cannot fail on input; a
  // failure here (descriptor pool exhaustion) leaves the instances showing their last frame.
  if (record_instances(command_buffer, gpus, frames)) {
    for (Impl::Instance* instance : shown) instance->has_frame = true;
    s.stats.frames_shown += shown.size();
  } else {
    s.stats.frames_stale += shown.size();
  }
}

bool Player::has_frame(InstanceId id) const {
  const Impl::Instance* instance = impl_->find(id);
  return instance && instance->has_frame;
}

VkBuffer Player::vertex_buffer(InstanceId id) const {
  const Impl::Instance* instance = impl_->find(id);
  return instance ? instance->gpu->vertex_buffer() : VK_NULL_HANDLE;
}

VkBuffer Player::index_buffer() const { return impl_->asset->index_buffer(); }
uint32_t Player::index_count() const { return impl_->asset->index_count(); }
const Topology& Player::topology() const { return *impl_->topology; }
const StreamLayout& Player::layout() const { return impl_->source->layout(); }
GpuAsset& Player::gpu_asset() { return *impl_->asset; }
Streamer& Player::streamer() { return *impl_->streamer; }

Player::Stats Player::stats() const {
  Stats out = impl_->stats;
  out.streamer = impl_->streamer->stats();
  out.gpu = impl_->asset->memory();
  return out;
}

}  // namespace coddyac::vk
