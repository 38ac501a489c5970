// What each fuzz target does with one input, as functions, so that the fuzz targets and the
// regression replay test (tests/reliability) run exactly the same code. Each returns true when the
// input was accepted all the way through, false when it was refused with an error; a broken
// promise about accepted data (a shape that differs from what was announced) aborts, which the
// fuzzer reports like a crash.
#pragma once

#include <coddyac/asset.h>
#include <coddyac/connectivity.h>

#include "fuzz_support.h"
#include "geometry/geometry_decoder.h"

#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

namespace coddyac::fuzz {

inline void require(bool condition) {
  if (!condition) std::abort();
}

// A whole .cmp, checksums recomputed first (fuzz_support.h): open, locate frames, decode the
// topology and every segment, reconstruct the first and last frame of each in both vertex orders.
inline bool run_asset_input(const uint8_t* data, size_t size) {
  std::vector<uint8_t> file(data, data + size);
  fix_container_checksums(file);
  auto asset = Asset::open_memory(std::move(file));
  if (!asset) return false;
  for (uint32_t c = 0; c < asset->clips().size(); ++c) {
    const ClipInfo& clip = asset->clips()[c];
    for (uint32_t frame : {0u, clip.frame_count ? clip.frame_count - 1 : 0u, clip.frame_count}) {
      auto location = asset->locate_frame(c, frame);
      if (location) require(location->segment < asset->segments().size());
    }
  }
  (void)asset->find_clip("wave");
  auto topology = asset->decode_topology();
  if (!topology) return false;
  require(topology->vertex_count == asset->vertex_count());
  require(topology->source_vertex_count() == asset->source_vertex_count());
  for (uint32_t index : topology->render_triangles) require(index < topology->render_vertex_count());
  bool all = true;
  std::vector<float> welded(size_t(topology->vertex_count) * 3), source(size_t(topology->source_vertex_count()) * 3);
  for (uint32_t s = 0; s < asset->segments().size(); ++s) {
    auto segment = asset->decode_segment(s, *topology);
    if (!segment) {
      all = false;
      continue;
    }
    require(segment->vertex_count == asset->vertex_count());
    require(segment->frame_count == asset->segments()[s].frame_count);
    if (segment->frame_count == 0) continue;
    for (uint32_t frame : {0u, segment->frame_count - 1}) {
      require(reconstruct_vertex_positions(*segment, frame, welded).ok());
      require(reconstruct_source_positions(*topology, *segment, frame, source).ok());
      segment->reconstruct_frame(frame, welded, 1);
    }
    require(!reconstruct_vertex_positions(*segment, segment->frame_count, welded).ok());
  }
  require(!asset->decode_segment(uint32_t(asset->segments().size()), *topology).ok());
  return all;
}

// Raw connectivity bytes; what decodes must honour DecodedConnectivity's contract.
inline bool run_connectivity_input(const uint8_t* data, size_t size) {
  auto decoded = decode_connectivity(std::span<const uint8_t>(data, size));
  if (!decoded) return false;
  const uint32_t decoded_vertices = decoded->decoded_vertex_count();
  require(decoded->triangles.size() % 3 == 0);
  for (uint32_t v : decoded->triangles) require(v < decoded_vertices);
  std::vector<bool> seen(decoded->input_vertex_count, false);
  for (uint32_t input : decoded->input_vertex) {
    require(input < decoded->input_vertex_count);
    seen[input] = true;
  }
  for (bool s : seen) require(s);
  return true;
}

// Raw geometry bytes against a fixed connectivity (geometry_fuzz_mesh, encoded and decoded once
// by the caller); what decodes must have the announced shape and reconstruct every frame.
inline bool run_geometry_input(const uint8_t* data, size_t size, const DecodedConnectivity& connectivity) {
  const std::span<const uint8_t> bytes(data, size);
  (void)read_geometry_header(bytes);
  auto segment = decode_geometry(bytes, connectivity);
  if (!segment) return false;
  const size_t frames = segment->frame_count, bases = segment->basis_count, rows = segment->vertex_count;
  require(rows == connectivity.input_vertex_count && segment->coefficients.size() == rows * bases &&
          segment->basis.size() == bases * 3 * frames && segment->mean.size() == 3 * frames);
  std::vector<float> positions(rows * 3);
  for (uint32_t f = 0; f < segment->frame_count; ++f) segment->reconstruct_frame(f, positions);
  return true;
}

}  // namespace coddyac::fuzz
