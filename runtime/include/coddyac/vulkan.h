// Vulkan reconstruction: decoded segments uploaded to the GPU, positions of any time rebuilt by a
// compute shader into a vertex buffer, followed by smooth per-vertex normals.
//
// The module plugs into the application's Vulkan objects: it never creates the device, it only
// creates buffers, pipelines and descriptor sets on the device it is given (DeviceContext) and
// records commands into the application's command buffers. It calls Vulkan through the loader
// (it links libvulkan); the device must support Vulkan 1.1 and a queue with compute (and
// graphics, to draw the result). No optional feature or extension is needed (fp16 storage is
// packed into 32-bit words), so it runs on lavapipe.
//
// Objects:
//   GpuAsset    - per asset: topology buffers (index buffer of render triangles, normal
//                 adjacency) and the uploaded segments. Owns its memory; reports it.
//   GpuInstance - per playing instance: an output vertex buffer (position + normal per render
//                 vertex) and a scratch buffer of welded positions.
//   Player      - what a host engine wants: Streamer + GpuAsset + instances. Each frame: set the
//                 instances' times (or advance()), update(), record(), draw.
//   HeadlessContext - a small instance/device/queue for tests, tools and the headless player.
//
// Output vertex layout (GpuInstance::vertex_buffer, one entry per RENDER vertex, 24 bytes):
//   location 0: position, VK_FORMAT_R32G32B32_SFLOAT, offset 0
//   location 1: normal,   VK_FORMAT_R32G32B32_SFLOAT, offset 12 (unit length; (0,0,0) for a
//               vertex whose adjacent triangles all have zero area)
// Draw with GpuAsset::index_buffer() (VK_INDEX_TYPE_UINT32, Topology::render_triangles).
// Normals are the area-weighted sum of the face normals (Topology::triangles, over welded
// vertices) around each welded vertex, so render vertices split along a UV seam get the same
// normal and seams stay smooth. Computed with a gather over a vertex->triangle adjacency (no
// atomics).
//
// Threading: none of these classes is thread-safe; use each from one thread (the render thread).
// Player owns a Streamer whose decode thread runs in the background (see streamer.h); update()
// never waits on it.
//
// Frames in flight: a segment released on the CPU side may still be read by command buffers
// that are executing. Buffers are therefore destroyed `frames_in_flight` calls of
// GpuAsset::next_frame() (Player::update() calls it) after their release; the host must call
// update() once per frame *after* waiting for the fence of the frame slot it is about to
// record (the usual frame loop). Destroying a GpuAsset/Player requires the device to be idle for
// its resources (vkDeviceWaitIdle or the fences of all frames that used them).
#pragma once

#include <coddyac/asset.h>
#include <coddyac/result.h>
#include <coddyac/segment.h>
#include <coddyac/streamer.h>

#include <vulkan/vulkan.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace coddyac::vk {

// The application's Vulkan objects. All must outlive every coddyac object created with them.
struct DeviceContext {
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physical_device = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;   // used only by HeadlessContext helpers and the tool functions
  uint32_t queue_family_index = 0;  // must support compute
};

enum class StoragePrecision {
  fp32,  // the same floats as DecodedSegment::reconstruct_frame, summed in fp32 (bit-exact
         // equality is not promised: the order and fusing of the GPU's operations may differ)
  fp16,  // coefficients and basis as IEEE half (mean stays fp32), each array normalised to a
         // largest magnitude of 1 (any model units): half the memory; per vertex error bounded
         // by about 2^-10 * sum_k |c_k * b_k| + 2^-24 * max|c| * max|b| * K (see tests/gpu)
};

struct GpuAssetOptions {
  StoragePrecision precision = StoragePrecision::fp32;
  uint32_t frames_in_flight = 2;  // how long released buffers are kept (see the note above)
  uint32_t workgroup_size = 64;   // compute workgroup size (a specialization constant)
};

struct GpuMemoryStats {
  uint64_t topology_bytes = 0;     // index buffer, adjacency, render->vertex map
  uint64_t segment_bytes = 0;      // uploaded segments (coefficients, basis, mean)
  uint32_t resident_segments = 0;
  uint64_t pending_release_bytes = 0;  // released, waiting for frames in flight
  uint64_t total() const { return topology_bytes + segment_bytes + pending_release_bytes; }
};

class GpuAsset {
 public:
  // Uploads the topology. `layout` gives the segments' shapes (vertex_count must equal
  // topology.vertex_count; render_to_vertex and triangles must index in range: checked).
  static Result<std::unique_ptr<GpuAsset>> create(const DeviceContext& context, const Topology& topology,
                                                  const StreamLayout& layout, const GpuAssetOptions& options = {});
  ~GpuAsset();
  GpuAsset(const GpuAsset&) = delete;
  GpuAsset& operator=(const GpuAsset&) = delete;

  // Copies a decoded segment into new device buffers (host-visible memory, preferably
  // device-local; the copy happens on the calling thread, no queue submission). The segment's
  // shape must match the layout. Replaces (releases) a segment already resident.
  Result<void> upload_segment(uint32_t segment, const DecodedSegment& decoded);
  bool is_resident(uint32_t segment) const;
  // Releases a resident segment (deferred by frames_in_flight next_frame() calls). No-op if absent.
  void release_segment(uint32_t segment);
  // Advances the deferred-release clock: call once per frame after the frame slot's fence.
  void next_frame();

  GpuMemoryStats memory() const;
  const StreamLayout& layout() const;
  const GpuAssetOptions& options() const;
  uint32_t vertex_count() const;         // welded
  uint32_t render_vertex_count() const;
  uint32_t index_count() const;          // 3 * render triangles
  VkBuffer index_buffer() const;         // VK_INDEX_TYPE_UINT32

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  explicit GpuAsset(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// What one instance shows this frame.
struct InstanceFrame {
  FrameSample sample;            // from sample_clip(); both segments must be resident
  uint32_t basis_limit = ~0u;    // quality knob: use only the first k bases (clamped to K)
};

class GpuInstance {
 public:
  // The instance keeps a pointer to `asset`, which must outlive it.
  static Result<std::unique_ptr<GpuInstance>> create(GpuAsset& asset);
  ~GpuInstance();
  GpuInstance(const GpuInstance&) = delete;
  GpuInstance& operator=(const GpuInstance&) = delete;

  // Records (outside a render pass) the reconstruction of `frame` followed by the normals into
  // `command_buffer`, with the barriers that make the vertex buffer readable by vertex input
  // and vertex shaders (VK_PIPELINE_STAGE_VERTEX_INPUT_BIT | VERTEX_SHADER_BIT) and by transfers,
  // and that order it after earlier reads of the same buffers. May be recorded many times per
  // command buffer. Fails (records nothing) if a segment is not resident or a frame is out of range.
  Result<void> record(VkCommandBuffer command_buffer, const InstanceFrame& frame);

  VkBuffer vertex_buffer() const;           // render_vertex_count * 24 bytes (layout above);
                                            // usage VERTEX | STORAGE | TRANSFER_SRC
  VkBuffer welded_position_buffer() const;  // vertex_count * 3 floats, welded order; TRANSFER_SRC
  uint64_t memory_bytes() const;

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  explicit GpuInstance(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Records several instances at once: all reconstructions, one barrier, all normal passes, one
// barrier (cheaper than one record() per instance). Instances must belong to the same asset, each
// at most once per call (non-null). Fails (records nothing) if any frame is not recordable.
Result<void> record_instances(VkCommandBuffer command_buffer, std::span<GpuInstance* const> instances,
                              std::span<const InstanceFrame> frames);

// ----------------------------------------------------------------------------------------------
// Player: Streamer + GpuAsset + instances, for a host engine.

struct PlayerOptions {
  StreamerOptions streamer;
  GpuAssetOptions gpu;
  // GPU segments are kept for the instances' current frames and this window ahead (seconds);
  // segments outside every window are released.
  double gpu_window_seconds = 0.5;
  uint32_t basis_limit = ~0u;  // quality knob for all instances (see InstanceFrame)
};

using InstanceId = uint32_t;

class Player {
 public:
  struct Stats {
    uint64_t frames_shown = 0;       // instance-frames recorded with the requested time
    uint64_t frames_stale = 0;       // instance-frames whose segments were not ready: the
                                     // instance kept its last shown frame (or nothing yet)
    uint64_t frames_partial = 0;     // instance-frames drawn without their blend partner (its
                                     // segment was not ready): the earlier frame was shown
    uint64_t segments_uploaded = 0;
    uint64_t segments_released = 0;
    Streamer::Stats streamer;
    GpuMemoryStats gpu;
  };

  // `topology` is the asset's (AssetSegmentSource::topology()); `source` provides the segments.
  static Result<std::unique_ptr<Player>> create(const DeviceContext& context, std::shared_ptr<const Topology> topology,
                                                std::shared_ptr<const SegmentSource> source,
                                                const PlayerOptions& options = {});
  // Convenience: an Asset through AssetSegmentSource (decodes the topology; links coddyac_asset).
  static Result<std::unique_ptr<Player>> open(const DeviceContext& context, Asset asset,
                                              const PlayerOptions& options = {});
  ~Player();  // the device must be idle for this player's resources
  Player(const Player&) = delete;
  Player& operator=(const Player&) = delete;

  Result<InstanceId> add_instance(const PlaybackPosition& position);
  void remove_instance(InstanceId id);  // its buffers are released after frames_in_flight updates
  Result<void> set_position(InstanceId id, const PlaybackPosition& position);  // seek, clip change
  Result<PlaybackPosition> position(InstanceId id) const;
  // Advances every instance by dt * speed (wrapping or clamping per its loop flag).
  void advance(double dt_seconds);
  void set_basis_limit(uint32_t basis_limit);

  // Once per frame, after the fence of the frame slot: tells the streamer the positions,
  // uploads segments that became ready, releases those no longer needed. Never waits on decode.
  Result<void> update();
  // Records the compute passes of all instances whose segments are ready (outside a render pass).
  void record(VkCommandBuffer command_buffer);

  // Whether the instance has a valid frame in its vertex buffer (false until its first segment
  // arrived and was recorded).
  bool has_frame(InstanceId id) const;
  VkBuffer vertex_buffer(InstanceId id) const;  // VK_NULL_HANDLE for an unknown id
  VkBuffer index_buffer() const;
  uint32_t index_count() const;
  const Topology& topology() const;
  const StreamLayout& layout() const;
  GpuAsset& gpu_asset();
  Streamer& streamer();
  Stats stats() const;

  struct Impl;

 private:
  explicit Player(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// ----------------------------------------------------------------------------------------------
// Headless context: instance, device and queue of their own, for tests, tools and offline use.

struct HeadlessOptions {
  bool validation = false;            // enable VK_LAYER_KHRONOS_validation + a debug messenger
  std::string device_name_contains;   // pick the first device whose name contains this (empty: first)
  // Also counts validation messages of these severities (errors and warnings by default).
  bool count_warnings = true;
};

class HeadlessContext {
 public:
  // Fails if Vulkan, the validation layer (when asked) or a compute+graphics queue is missing.
  static Result<std::unique_ptr<HeadlessContext>> create(const HeadlessOptions& options = {});
  ~HeadlessContext();
  HeadlessContext(const HeadlessContext&) = delete;
  HeadlessContext& operator=(const HeadlessContext&) = delete;

  const DeviceContext& context() const;
  std::string device_name() const;

  // Records with `record` into a fresh primary command buffer, submits it and waits.
  Result<void> submit_and_wait(const std::function<void(VkCommandBuffer)>& record);
  // Copies `size` bytes of `buffer` (which must have TRANSFER_SRC usage) at `offset` to the host.
  Result<std::vector<uint8_t>> download(VkBuffer buffer, VkDeviceSize offset, VkDeviceSize size);

  // Validation messages received so far (warnings and errors unless count_warnings is false).
  uint32_t validation_message_count() const;
  std::vector<std::string> validation_messages() const;

  struct Impl;

 private:
  explicit HeadlessContext(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// ----------------------------------------------------------------------------------------------
// Tool entry point: every frame of a clip reconstructed on the GPU.

struct GpuDecodeOptions {
  StoragePrecision precision = StoragePrecision::fp32;
  uint32_t basis_limit = ~0u;
};

// Reconstructs all frames of `clip` on the GPU of `context` (its queue is used and waited on).
// Returns frame_count x vertex_count x 3 floats, welded vertex order (DecodedSegment rows).
// Segments are decoded one at a time on the calling thread.
Result<std::vector<float>> reconstruct_clip_gpu(HeadlessContext& context, const Topology& topology,
                                                const SegmentSource& source, uint32_t clip,
                                                const GpuDecodeOptions& options = {});

}  // namespace coddyac::vk
