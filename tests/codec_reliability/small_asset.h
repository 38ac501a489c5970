// A small .cmp built in the test from the codec-only pieces (connectivity and geometry encoders,
// container writer): a textured 4 x 4 grid, two materials, one embedded image, one clip of 8
// frames in two segments. About 1 KB, so walking every byte stays fast under the sanitizers.
#pragma once

#include <coddyac/asset.h>
#include <coddyac/cooker/connectivity_encoder.h>
#include <coddyac/cooker/container_writer.h>
#include <coddyac/cooker/geometry_encoder.h>

#include "asset/container.h"
#include "fuzz/fuzz_support.h"
#include "fuzz/seed_meshes.h"

#include <algorithm>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

namespace coddyac::test {

struct SmallAsset {
  std::vector<uint8_t> file;
  cooker::SourceAnimation animation;
  double max_error = 0;  // largest vertex error the geometry encoder measured over the segments
};

inline Result<SmallAsset> build_small_asset() {
  SmallAsset out;
  out.animation = fuzz::waving_grid(4, 8);
  const cooker::SourceAnimation& a = out.animation;
  const uint32_t v_count = a.vertex_count;

  cooker::AssetContents c;
  auto connectivity_bytes = cooker::encode_connectivity(a.triangles, v_count);
  if (!connectivity_bytes) return connectivity_bytes.error();
  c.connectivity_bytes = std::move(connectivity_bytes.value());
  auto connectivity = decode_connectivity(c.connectivity_bytes);
  if (!connectivity) return connectivity.error();
  c.connectivity = std::move(connectivity.value());

  // Source, render and welded vertices coincide: identity maps (numbered by first appearance).
  c.source_to_render.resize(v_count);
  std::iota(c.source_to_render.begin(), c.source_to_render.end(), 0u);
  c.render_to_vertex = c.source_to_render;
  for (uint32_t v = 0; v < v_count; ++v) c.texcoords.insert(c.texcoords.end(), {float(v % 4) / 3, float(v / 4) / 3});
  for (uint32_t corner : c.connectivity.triangles) c.corner_render.push_back(c.connectivity.input_vertex[corner]);
  for (uint32_t t = 0; t < c.connectivity.triangle_count(); ++t) c.triangle_material.push_back(t % 2);
  c.materials.push_back(Material{"skin", {1, 0.5f, 0.25f, 1}, 0});
  c.materials.push_back(Material{"cloth", {0, 0, 1, 1}, -1});
  c.images.push_back(Image{"skin.png", "image/png", {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A, 7, 7, 7, 7}});

  ClipInfo clip;
  clip.name = "wave";
  clip.frames_per_second = 30;
  clip.frame_count = a.clips[0].frame_count;
  clip.first_segment = 0;
  clip.segment_count = 2;
  clip.bounds_min.fill(1e30f);
  clip.bounds_max.fill(-1e30f);
  for (size_t i = 0; i < a.positions.size(); ++i) {
    clip.bounds_min[i % 3] = std::min(clip.bounds_min[i % 3], a.positions[i]);
    clip.bounds_max[i % 3] = std::max(clip.bounds_max[i % 3], a.positions[i]);
  }
  c.clips.push_back(clip);

  const uint32_t half = clip.frame_count / 2;
  for (uint32_t first : {0u, half}) {
    const uint32_t frames = first == 0 ? half : clip.frame_count - half;
    std::span<const float> positions(a.positions.data() + size_t(first) * v_count * 3, size_t(frames) * v_count * 3);
    cooker::GeometryParams params;
    params.basis_count = 3;
    params.coefficient_step = 1.0 / 1024;
    params.basis_step = 1.0 / 1024;
    auto encoded = cooker::encode_geometry(cooker::SegmentFrames{v_count, frames, positions}, c.connectivity, params);
    if (!encoded) return encoded.error();
    out.max_error = std::max(out.max_error, encoded->max_error);
    c.segments.push_back(SegmentInfo{0, first, frames, encoded->params.basis_count, encoded->bytes.size()});
    c.segment_bytes.push_back(std::move(encoded->bytes));
  }
  auto file = cooker::build_asset(c);
  if (!file) return file.error();
  out.file = std::move(file.value());
  return out;
}

// Where a chunk's payload lies in a valid file, or nothing.
struct ChunkSpan {
  size_t offset = 0, size = 0;
};
inline std::optional<ChunkSpan> find_chunk(const std::vector<uint8_t>& file, const format::ChunkType& type,
                                           uint32_t index = 0) {
  auto view = format::parse_container(file);
  if (!view) return std::nullopt;
  for (const format::ChunkEntry& chunk : view->chunks) {
    if (chunk.type == type && chunk.index == index) return ChunkSpan{size_t(chunk.offset), size_t(chunk.size)};
  }
  return std::nullopt;
}

// Everything a game does with a file: open, decode the topology and every segment. Returns the
// first error, or nothing when everything decoded.
inline std::optional<Error> load_everything(std::vector<uint8_t> file, const AssetLimits& limits = {}) {
  auto asset = Asset::open_memory(std::move(file), limits);
  if (!asset) return asset.error();
  auto topology = asset->decode_topology();
  if (!topology) return topology.error();
  for (uint32_t s = 0; s < asset->segments().size(); ++s) {
    auto segment = asset->decode_segment(s, *topology);
    if (!segment) return segment.error();
  }
  return std::nullopt;
}

}  // namespace coddyac::test
