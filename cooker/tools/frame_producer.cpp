#include "frame_producer.h"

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
    for (uint32_t f = 0; f < segment_info.frame_count; ++f) {
      std::span<float> out(frames.data() + size_t(segment_info.first_frame + f) * frame_floats, frame_floats);
      CODDYAC_TRY(reconstruct_vertex_positions(*segment, f, out));
    }
  }
  return frames;
}

}  // namespace coddyac::tools
