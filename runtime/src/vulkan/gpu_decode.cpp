// reconstruct_clip_gpu: every frame of a clip through the GPU path, for tools (coddyac-decode
// --gpu) and tests. One segment at a time: decode, upload, record each frame's reconstruction
// and a copy of the welded positions, submit, wait, read back.
#include <coddyac/vulkan.h>

#include "vulkan/vulkan_util.h"

#include <algorithm>
#include <cstring>

namespace coddyac::vk {

Result<std::vector<float>> reconstruct_clip_gpu(HeadlessContext& context, const Topology& topology,
                                                const SegmentSource& source, uint32_t clip,
                                                const GpuDecodeOptions& options) {
  const StreamLayout& layout = source.layout();
  if (clip >= layout.clips.size())
    return make_error(ErrorCode::invalid_argument, "gpu decode: clip " + std::to_string(clip) + " out of range");
  const ClipInfo& info = layout.clips[clip];
  if (uint64_t(info.first_segment) + info.segment_count > layout.segments.size())
    return make_error(ErrorCode::corrupt, "gpu decode: clip's segment range beyond the segment table");

  GpuAssetOptions asset_options;
  asset_options.precision = options.precision;
  asset_options.frames_in_flight = 1;
  Result<std::unique_ptr<GpuAsset>> asset = GpuAsset::create(context.context(), topology, layout, asset_options);
  if (!asset) return asset.error();
  Result<std::unique_ptr<GpuInstance>> instance = GpuInstance::create(*asset.value());
  if (!instance) return instance.error();

  const uint64_t frame_bytes = uint64_t(layout.vertex_count) * 3 * sizeof(float);
  uint32_t max_frames = 0;
  for (uint32_t s = info.first_segment; s < info.first_segment + info.segment_count; ++s)
    max_frames = std::max(max_frames, layout.segments[s].frame_count);
  const DeviceContext& device = context.context();
  Result<Buffer> readback = create_buffer(device.physical_device, device.device, std::max<uint64_t>(4, frame_bytes * max_frames),
                                          VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryKind::host_readback);
  if (!readback) return readback.error();
  Buffer host = readback.value();

  std::vector<float> out;
  out.reserve(size_t(info.frame_count) * layout.vertex_count * 3);
  Result<void> status;
  for (uint32_t s = info.first_segment; s < info.first_segment + info.segment_count && status; ++s) {
    Result<DecodedSegment> decoded = source.decode(s);
    if (!decoded) {
      status = decoded.error();
      break;
    }
    status = asset.value()->upload_segment(s, decoded.value());
    if (!status) break;
    const uint32_t frames = layout.segments[s].frame_count;
    Result<void> recorded;
    Result<void> submitted = context.submit_and_wait([&](VkCommandBuffer cmd) {
      for (uint32_t f = 0; f < frames && recorded; ++f) {
        InstanceFrame frame;
        frame.sample = FrameSample{s, f, s, f, 0.0f};
        frame.basis_limit = options.basis_limit;
        recorded = instance.value()->record(cmd, frame);
        if (!recorded || frame_bytes == 0) continue;
        VkBufferCopy region{0, f * frame_bytes, frame_bytes};
        vkCmdCopyBuffer(cmd, instance.value()->welded_position_buffer(), host.buffer, 1, &region);
      }
      auto barrier = vk_struct<VkMemoryBarrier>(VK_STRUCTURE_TYPE_MEMORY_BARRIER);
      barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
      barrier.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
      vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &barrier, 0, nullptr, 0,
                           nullptr);
    });
    if (!submitted) status = submitted;
    else if (!recorded) status = recorded;
    if (!status) break;
    const float* values = static_cast<const float*>(host.mapped);
    out.insert(out.end(), values, values + size_t(frames) * layout.vertex_count * 3);
    asset.value()->release_segment(s);
    asset.value()->next_frame();  // the queue is idle: released buffers go now
  }
  host.destroy(device.device);
  if (!status) return status.error();
  return out;
}

}  // namespace coddyac::vk
