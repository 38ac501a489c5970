#include "frame_producer.h"

#if defined(CODDYAC_TOOLS_HAVE_VULKAN)
#include <coddyac/streamer.h>
#include <coddyac/vulkan.h>

#include <memory>
#endif

namespace coddyac::tools {

Result<std::vector<float>> reconstruct_clip_cpu(const Asset& asset, const Topology& topology, uint32_t clip) {
  if (clip >= asset.clips().size()) return make_error(ErrorCode::invalid_argument, "no clip " + std::to_string(clip));
  const ClipInfo& info = asset.clips()[clip];
  const size_t frame_floats = size_t(topology.vertex_count) * 3;
  std::vector<float> frames(size_t(info.frame_count) * frame_floats);
  for (uint32_t s = info.first_segment; s < info.first_segment + info.segment_count; ++s) {
    auto segment = asset.decode_segment(s, topology);
    if (!segment) return segment.error();
    const SegmentInfo& segment_info = asset.segments()[s];
    if (uint64_t(segment_info.first_frame) + segment->frame_count > info.frame_count) {
      return make_error(ErrorCode::corrupt, "segment " + std::to_string(s) + " runs past the end of its clip");
    }
    std::span<float> out(frames.data() + size_t(segment_info.first_frame) * frame_floats,
                         size_t(segment->frame_count) * frame_floats);
    if (!segment->reconstruct_frames(0, segment->frame_count, out)) {
      return make_error(ErrorCode::internal, "segment " + std::to_string(s) + ": reconstruction refused its arrays");
    }
  }
  return frames;
}

Result<ClipReconstructor> make_gpu_reconstructor(const GpuReconstructorOptions& options) {
#if defined(CODDYAC_TOOLS_HAVE_VULKAN)
  vk::HeadlessOptions headless;
  headless.validation = options.validation;
  auto created = vk::HeadlessContext::create(headless);
  if (!created) return created.error();
  std::shared_ptr<vk::HeadlessContext> context = std::move(created.value());
  vk::GpuDecodeOptions decode;
  decode.precision = options.fp16 ? vk::StoragePrecision::fp16 : vk::StoragePrecision::fp32;
  const bool validation = options.validation;
  ClipReconstructor reconstruct = [context, decode, validation](const Asset& asset, const Topology& topology,
                                                               uint32_t clip) -> Result<std::vector<float>> {
    auto source = AssetSegmentSource::create(asset, std::make_shared<const Topology>(topology));
    auto frames = vk::reconstruct_clip_gpu(*context, topology, *source, clip, decode);
    if (frames && validation && context->validation_message_count() > 0) {
      return make_error(ErrorCode::vulkan, "validation layer: " + context->validation_messages().front());
    }
    return frames;
  };
  return reconstruct;
#else
  (void)options;
  return make_error(ErrorCode::unsupported, "built without the Vulkan module (CODDYAC_BUILD_VULKAN=OFF)");
#endif
}

}  // namespace coddyac::tools
