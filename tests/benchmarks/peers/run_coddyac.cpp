// Coddyac through its public APIs: cook_animation (what coddyac-cook writes, byte for byte), then
// the runtime's Asset to decode every segment and reconstruct every frame on the CPU.
#include "peers.h"

#include <coddyac/asset.h>
#include <coddyac/cooker/cook.h>

#include <cstdio>

namespace coddyac::bench {

Result<CodecRun> run_coddyac(const cooker::SourceAnimation& animation, const BenchInput& input,
                             double target_kg_error_percent, uint32_t threads) {
  cooker::CookOptions options;
  options.target_kg_error_percent = target_kg_error_percent;
  options.threads = threads;
  CodecRun run;
  run.codec = "coddyac";
  char settings[64];
  std::snprintf(settings, sizeof settings, "target KG %.3g%%", target_kg_error_percent);
  run.settings = settings;

  Stopwatch cook_watch;
  auto cooked = cooker::cook_animation(animation, options);
  run.encode_seconds = cook_watch.seconds();
  if (!cooked) return cooked.error();
  run.bytes = cooked->bytes.size();
  run.connectivity_bytes = cooked->stats.bytes_connectivity;

  CoddyacDetails details;
  details.target_kg_error_percent = target_kg_error_percent;
  details.max_bases = cooked->stats.max_bases;
  details.segments = uint32_t(cooked->stats.segments.size());
  details.connectivity_bytes = cooked->stats.bytes_connectivity;
  details.cook_reported_kg_error_percent = cooked->stats.kg_error_percent;

  // Decode as a game would: open, topology, every segment, every frame in source vertex order.
  const uint32_t V = input.source_vertex_count;
  std::vector<float> decoded(input.source_positions.size());
  {
    Stopwatch watch;
    auto asset = Asset::open_memory(std::move(cooked->bytes));
    if (!asset) return asset.error();
    auto topology = asset->decode_topology();
    if (!topology) return topology.error();
    if (topology->source_vertex_count() != V) {
      return make_error(ErrorCode::internal, "the asset has another source vertex count than the input");
    }
    double reconstruct_seconds = 0.0;
    uint32_t clip_first_frame = 0;
    for (const ClipInfo& clip : asset->clips()) {
      for (uint32_t s = clip.first_segment; s < clip.first_segment + clip.segment_count; ++s) {
        auto segment = asset->decode_segment(s, *topology);
        if (!segment) return segment.error();
        Stopwatch reconstruct;
        const SegmentInfo& info = asset->segments()[s];
        const size_t frame = size_t(clip_first_frame) + info.first_frame;
        if (frame + segment->frame_count > input.frame_count) {
          return make_error(ErrorCode::internal, "the asset has more frames than the input");
        }
        auto done = reconstruct_source_frames(*topology, *segment, 0, segment->frame_count,
                                              std::span<float>(decoded.data() + frame * V * 3,
                                                               size_t(segment->frame_count) * V * 3));
        if (!done) return done.error();
        reconstruct_seconds += reconstruct.seconds();
        // GPU memory: the decoded PCA form of each segment, as the compute shader reads it.
        details.gpu.pca_values += uint64_t(segment->vertex_count) * segment->basis_count +
                                  uint64_t(segment->basis_count) * 3 * segment->frame_count;
        details.gpu.mean_values += 3ull * segment->frame_count;
      }
      clip_first_frame += clip.frame_count;
    }
    run.decode_seconds = watch.seconds();
    details.pca_decode_seconds = run.decode_seconds - reconstruct_seconds;
    details.gpu.topology_bytes = (uint64_t(topology->render_triangles.size()) + topology->triangles.size() +
                                  (uint64_t(topology->vertex_count) + 1) + topology->triangles.size() +
                                  topology->render_to_vertex.size()) * 4;
    if (clip_first_frame != input.frame_count) {
      return make_error(ErrorCode::internal, "the asset has another frame count than the input");
    }
  }
  ErrorMeasure error = measure_error(input, decoded);
  run.kg_error_percent = error.kg_error_percent;
  run.max_error = error.max_error;
  run.coddyac = details;
  return run;
}

}  // namespace coddyac::bench
