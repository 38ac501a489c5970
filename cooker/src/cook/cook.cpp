// The cook job: prepare the mesh, encode connectivity and each segment's geometry, lay out the
// .cmp, then decode it with the runtime to measure what a game will see.
#include <coddyac/cooker/cook.h>

#include <coddyac/asset.h>
#include <coddyac/cooker/connectivity_encoder.h>
#include <coddyac/cooker/container_writer.h>
#include <coddyac/cooker/mesh_preparation.h>

#include "cook/triangle_matching.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace coddyac::cooker {

namespace {

struct SegmentPlan {
  uint32_t clip;
  uint32_t first_frame;   // within the clip
  uint32_t global_frame;  // first frame in SourceAnimation::positions
  uint32_t frame_count;
};

std::vector<SegmentPlan> plan_segments(const SourceAnimation& animation, uint32_t segment_frames) {
  std::vector<SegmentPlan> plan;
  uint32_t global = 0;
  for (uint32_t c = 0; c < animation.clips.size(); ++c) {
    uint32_t frames = animation.clips[c].frame_count;
    uint32_t length = segment_frames == 0 ? frames : segment_frames;
    for (uint32_t first = 0; first < frames; first += length) {
      plan.push_back(SegmentPlan{c, first, global + first, std::min(length, frames - first)});
    }
    global += frames;
  }
  return plan;
}

std::array<float, 3> component_min(std::array<float, 3> a, const float* p) {
  for (int k = 0; k < 3; ++k) a[k] = std::min(a[k], p[k]);
  return a;
}
std::array<float, 3> component_max(std::array<float, 3> a, const float* p) {
  for (int k = 0; k < 3; ++k) a[k] = std::max(a[k], p[k]);
  return a;
}

// Decodes the written file as the runtime would and compares every frame with the source.
Result<void> verify(const std::vector<uint8_t>& bytes, const SourceAnimation& animation, const PreparedMesh& mesh,
                    CookStats& stats, const CookOptions& options) {
  auto asset = Asset::open_memory(bytes);
  if (!asset) return make_error(ErrorCode::internal, "the cooked file does not open: " + asset.error().describe());
  auto topology = asset->decode_topology();
  if (!topology) return make_error(ErrorCode::internal, "cooked topology does not decode: " + topology.error().describe());

  // The render triangles must be the source's (as oriented triangles up to rotation).
  auto sorted_triangles = [](std::span<const uint32_t> triangles) {
    std::vector<std::array<uint32_t, 3>> out;
    for (size_t t = 0; t + 2 < triangles.size(); t += 3) {
      std::array<uint32_t, 3> best{triangles[t], triangles[t + 1], triangles[t + 2]};
      for (int r = 1; r < 3; ++r) {
        std::array<uint32_t, 3> key{triangles[t + r], triangles[t + (r + 1) % 3], triangles[t + (r + 2) % 3]};
        best = std::min(best, key);
      }
      out.push_back(best);
    }
    std::sort(out.begin(), out.end());
    return out;
  };
  if (sorted_triangles(topology->render_triangles) != sorted_triangles(mesh.render_triangles) ||
      topology->source_to_render != mesh.source_to_render) {
    return make_error(ErrorCode::internal, "cooked render triangles or source map differ from the input");
  }

  // Every frame of every clip in source vertex order, as coddyac-decode --frames writes them.
  const uint32_t S = animation.vertex_count;
  const size_t frame_floats = size_t(S) * 3;
  std::vector<float> decoded(animation.positions.size());
  const auto& segments = asset->segments();
  uint32_t global = 0;
  for (uint32_t c = 0; c < asset->clips().size(); ++c) {
    const ClipInfo& clip = asset->clips()[c];
    for (uint32_t s = clip.first_segment; s < clip.first_segment + clip.segment_count; ++s) {
      auto segment = asset->decode_segment(s, *topology);
      if (!segment) return make_error(ErrorCode::internal, "cooked segment does not decode: " + segment.error().describe());
      const size_t first = size_t(global) + segments[s].first_frame;
      if ((first + segment->frame_count) * frame_floats > decoded.size()) {
        return make_error(ErrorCode::internal, "cooked segments hold more frames than the source");
      }
      std::span<float> out(decoded.data() + first * frame_floats, size_t(segment->frame_count) * frame_floats);
      CODDYAC_TRY(reconstruct_source_frames(*topology, *segment, 0, segment->frame_count, out));
      if (options.progress) options.progress("verify", s + 1, uint32_t(segments.size()));
    }
    global += clip.frame_count;
  }
  stats.kg_error_percent = kg_error_percent(animation.positions, decoded, S, animation.total_frames());
  double max_error_squared = 0.0;
  for (size_t i = 0; i + 2 < decoded.size(); i += 3) {
    double e = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double d = double(animation.positions[i + k]) - decoded[i + k];
      e += d * d;
    }
    max_error_squared = std::max(max_error_squared, e);
  }
  stats.max_error = std::sqrt(max_error_squared);
  return {};
}

// Encodes every segment (each with its own basis) at `target_kg_error_percent` (or the explicit
// parameters), replacing what `contents` and `stats` held of an earlier attempt.
Result<void> encode_segments(const SourceAnimation& animation, const PreparedMesh& mesh,
                             const std::vector<SegmentPlan>& plan, const CookOptions& options,
                             double target_kg_error_percent, AssetContents& contents, CookStats& stats) {
  contents.segments.clear();
  contents.segment_bytes.clear();
  stats.segments.clear();
  stats.max_bases = 0;
  stats.bytes_geometry = 0;
  GeometryEncodeOptions geometry_options;
  geometry_options.threads = std::max(1u, options.threads);
  geometry_options.row_fit = options.row_fit;
  // The error is promised over the source vertices: a welded vertex counts as many times as the
  // source vertices it stands for (UV seams), so the encoder meets the target where it is measured.
  std::vector<float> weights(mesh.vertex_count, 0.0f);
  for (uint32_t render : mesh.source_to_render) weights[mesh.render_to_vertex[render]] += 1.0f;
  const bool weighted = std::any_of(weights.begin(), weights.end(), [](float w) { return w != 1.0f; });
  for (size_t s = 0; s < plan.size(); ++s) {
    const SegmentPlan& p = plan[s];
    if (options.progress) options.progress("geometry", uint32_t(s), uint32_t(plan.size()));
    std::vector<float> positions = welded_frames(animation, mesh, p.global_frame, p.frame_count);
    SegmentFrames frames{mesh.vertex_count, p.frame_count, positions,
                         weighted ? std::span<const float>(weights) : std::span<const float>()};
    auto encoded = options.explicit_parameters
                       ? encode_geometry(frames, contents.connectivity, options.parameters, geometry_options)
                       : encode_geometry_for_error(frames, contents.connectivity, target_kg_error_percent,
                                                   geometry_options);
    if (!encoded) {
      return make_error(encoded.error().code, "clip '" + animation.clips[p.clip].name + "', segment at frame " +
                                                  std::to_string(p.first_frame) + ": " + encoded.error().message);
    }
    SegmentInfo info;
    info.clip = p.clip;
    info.first_frame = p.first_frame;
    info.frame_count = p.frame_count;
    info.basis_count = encoded->params.basis_count;
    info.compressed_bytes = encoded->bytes.size();
    contents.segments.push_back(info);
    stats.segments.push_back(SegmentStats{p.clip, p.first_frame, p.frame_count, info.basis_count,
                                          encoded->bytes.size(), encoded->kg_error_percent, encoded->period_frames});
    stats.max_bases = std::max(stats.max_bases, info.basis_count);
    stats.bytes_geometry += encoded->bytes.size();
    contents.segment_bytes.push_back(std::move(encoded->bytes));
  }
  if (options.progress) options.progress("geometry", uint32_t(plan.size()), uint32_t(plan.size()));
  return {};
}

}  // namespace

Result<CookResult> cook_animation(const SourceAnimation& animation, const CookOptions& options) {
  if (animation.clips.empty()) return make_error(ErrorCode::invalid_argument, "the animation has no clips");
  for (const SourceClip& clip : animation.clips) {
    if (clip.frame_count == 0) return make_error(ErrorCode::invalid_argument, "clip '" + clip.name + "' has no frames");
    if (!(clip.frames_per_second > 0) || !std::isfinite(clip.frames_per_second)) {
      return make_error(ErrorCode::invalid_argument, "clip '" + clip.name + "' has a bad frame rate");
    }
  }
  // What a .cmp reader accepts (AssetLimits' defaults): refused here, before the cook's work.
  const AssetLimits limits;
  if (animation.vertex_count > limits.max_vertices || animation.triangles.size() / 3 > limits.max_triangles) {
    return make_error(ErrorCode::limit_exceeded, std::to_string(animation.vertex_count) + " vertices and " +
                                                     std::to_string(animation.triangles.size() / 3) +
                                                     " triangles: a .cmp holds at most " +
                                                     std::to_string(limits.max_vertices) + " and " +
                                                     std::to_string(limits.max_triangles));
  }
  if (!animation.triangle_material.empty() && animation.triangle_material.size() * 3 != animation.triangles.size()) {
    return make_error(ErrorCode::invalid_argument, "triangle_material must hold one entry per triangle");
  }
  auto prepared = prepare_mesh(animation);
  if (!prepared) return prepared.error();
  const PreparedMesh& mesh = *prepared;

  AssetContents contents;
  CookStats stats;
  stats.source_vertices = animation.vertex_count;
  stats.render_vertices = mesh.render_vertex_count();
  stats.welded_vertices = mesh.vertex_count;
  stats.triangles = uint32_t(animation.triangles.size() / 3);
  stats.frames = animation.total_frames();
  stats.clips = uint32_t(animation.clips.size());

  // Connectivity, then what the decoder will make of it: the order everything else follows.
  if (options.progress) options.progress("connectivity", 0, 1);
  ConnectivityStats connectivity_stats;
  auto connectivity = encode_connectivity(mesh.triangles, mesh.vertex_count, &connectivity_stats);
  if (!connectivity) return make_error(connectivity.error().code, "connectivity: " + connectivity.error().message);
  contents.connectivity_bytes = std::move(connectivity.value());
  auto decoded = decode_connectivity(contents.connectivity_bytes);
  if (!decoded) return make_error(ErrorCode::internal, "connectivity does not decode: " + decoded.error().describe());
  contents.connectivity = std::move(decoded.value());
  auto match = match_decoded_triangles(mesh.triangles, contents.connectivity);
  if (!match) return match.error();
  if (options.progress) options.progress("connectivity", 1, 1);

  contents.source_to_render = mesh.source_to_render;
  contents.render_to_vertex = mesh.render_to_vertex;
  contents.texcoords = mesh.texcoords;
  contents.corner_render.resize(match->source_corner.size());
  for (size_t corner = 0; corner < match->source_corner.size(); ++corner) {
    contents.corner_render[corner] = mesh.render_triangles[match->source_corner[corner]];
  }

  // Materials: one default if the source has none; each decoded triangle keeps its source one.
  for (const SourceMaterial& m : animation.materials) {
    contents.materials.push_back(Material{m.name, m.base_color_factor, m.base_color_image});
  }
  if (contents.materials.empty()) contents.materials.push_back(Material{"default", {1, 1, 1, 1}, -1});
  contents.triangle_material.resize(match->source_triangle.size(), 0);
  if (!animation.triangle_material.empty()) {
    for (size_t t = 0; t < match->source_triangle.size(); ++t) {
      uint32_t m = animation.triangle_material[match->source_triangle[t]];
      if (m >= contents.materials.size()) return make_error(ErrorCode::invalid_argument, "triangle material out of range");
      contents.triangle_material[t] = m;
    }
  }
  for (const SourceImage& image : animation.images) {
    contents.images.push_back(Image{image.name, image.mime_type, image.encoded});
    stats.bytes_images += image.encoded.size();
  }

  // Geometry, segment by segment (each with its own basis), in playback order.
  std::vector<SegmentPlan> plan = plan_segments(animation, options.segment_frames);
  CODDYAC_TRY(encode_segments(animation, mesh, plan, options, options.target_kg_error_percent, contents, stats));

  // Clips with their bounds over all frames (source positions).
  uint32_t global = 0, next_segment = 0;
  for (uint32_t c = 0; c < animation.clips.size(); ++c) {
    const SourceClip& source = animation.clips[c];
    ClipInfo clip;
    clip.name = source.name;
    clip.frames_per_second = source.frames_per_second;
    clip.frame_count = source.frame_count;
    clip.first_segment = next_segment;
    while (next_segment < plan.size() && plan[next_segment].clip == c) ++next_segment;
    clip.segment_count = next_segment - clip.first_segment;
    clip.bounds_min.fill(std::numeric_limits<float>::max());
    clip.bounds_max.fill(std::numeric_limits<float>::lowest());
    for (uint32_t f = 0; f < source.frame_count; ++f) {
      const float* p = animation.frame_positions(global + f);
      for (uint32_t v = 0; v < animation.vertex_count; ++v) {
        clip.bounds_min = component_min(clip.bounds_min, p + size_t(v) * 3);
        clip.bounds_max = component_max(clip.bounds_max, p + size_t(v) * 3);
      }
    }
    global += source.frame_count;
    contents.clips.push_back(std::move(clip));
  }

  // The geometry encoder meets its target per segment over the source vertices (welded vertices
  // weighted by how many they stand for), so the whole asset meets it too. Only as a safety net
  // (float rounding between the encoder's measure and the file's): when the measured error is
  // above the target, encode again with the segment target divided by the observed ratio of
  // asset to segment error (and a 2 % margin).
  CookResult result;
  double segment_target = options.target_kg_error_percent;
  constexpr int kMaxAttempts = 6;
  for (int attempt = 1;; ++attempt) {
    auto bytes = build_asset(contents);
    if (!bytes) return make_error(ErrorCode::internal, "laying out the asset: " + bytes.error().message);
    result.bytes = std::move(bytes.value());
    stats.bytes_total = result.bytes.size();
    stats.bytes_connectivity = contents.connectivity_bytes.size();
    stats.bits_per_frame_vertex = double(stats.bytes_total) * 8.0 / (double(stats.source_vertices) * stats.frames);
    stats.connectivity_bits_per_triangle =
        stats.triangles ? double(stats.bytes_connectivity) * 8.0 / stats.triangles : 0.0;
    CODDYAC_TRY(verify(result.bytes, animation, mesh, stats, options));
    const bool over_target = !options.explicit_parameters && stats.kg_error_percent > options.target_kg_error_percent;
    if (!over_target || attempt == kMaxAttempts) break;
    double welded_error = 0.0;
    for (const SegmentStats& segment : stats.segments) welded_error = std::max(welded_error, segment.kg_error_percent);
    const double seam_ratio = welded_error > 0.0 ? std::max(1.0, stats.kg_error_percent / welded_error) : 1.0;
    segment_target = std::min(segment_target * 0.99, 0.98 * options.target_kg_error_percent / seam_ratio);
    CODDYAC_TRY(encode_segments(animation, mesh, plan, options, segment_target, contents, stats));
  }
  result.stats = std::move(stats);
  return result;
}

}  // namespace coddyac::cooker
