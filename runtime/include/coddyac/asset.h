// Opening a .cmp asset and decoding it on the CPU.
//
// An Asset is a cheap, copyable handle on the file's bytes (memory-mapped or owned); its const
// methods may be called from several threads at once. Opening checks the container (magic,
// version, table of contents, every chunk's checksum) and parses the small tables (clips,
// segments); the big chunks are decoded on demand: decode_topology() once, then
// decode_segment() for the segments that are needed.
//
// Vertex spaces, from the artist's file to the codec:
//   source vertex  - a vertex of the input as cooked (OBJ order, or glTF primitives in scene order)
//   render vertex  - a vertex as drawn: one position and one texture coordinate
//   vertex         - a welded position trajectory: what the codecs compress (DecodedSegment rows)
// source_to_render and render_to_vertex map each space to the next.
//
// Safe for untrusted input: every count is checked against the bytes present and the limits before
// anything is allocated; damage is reported as an error, never decoded into garbage.
#pragma once

#include <coddyac/connectivity.h>
#include <coddyac/result.h>
#include <coddyac/segment.h>

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace coddyac {

namespace geometry {
struct VertexPredictionPlan;  // runtime internal: the order and predictors of geometry decoding
}

struct ClipInfo {
  std::string name;
  float frames_per_second = 30.0f;
  uint32_t frame_count = 0;
  uint32_t first_segment = 0;  // index into Asset::segments()
  uint32_t segment_count = 0;
  std::array<float, 3> bounds_min{};  // over all frames of the clip (for framing a camera)
  std::array<float, 3> bounds_max{};
};

struct SegmentInfo {
  uint32_t clip = 0;
  uint32_t first_frame = 0;  // within the clip
  uint32_t frame_count = 0;
  uint32_t basis_count = 0;
  uint64_t compressed_bytes = 0;
};

struct Material {
  std::string name;
  std::array<float, 4> base_color_factor{1, 1, 1, 1};
  int32_t base_color_image = -1;  // index into Topology::images, or -1
};

struct MaterialRange {
  uint32_t material = 0;
  uint32_t first_triangle = 0;  // into Topology::render_triangles / 3
  uint32_t triangle_count = 0;
};

struct Image {
  std::string name;
  std::string mime_type;         // "image/png" or "image/jpeg"
  std::vector<uint8_t> encoded;  // the file's bytes as stored in the glTF
};

struct Topology {
  uint32_t vertex_count = 0;              // welded vertices: rows of every DecodedSegment
  std::vector<uint32_t> triangles;        // over vertices, 3 per triangle, input orientation
  DecodedConnectivity connectivity;       // what the geometry decoder follows
  // Built from `connectivity` by Asset::decode_topology and shared by every decode_segment (it
  // costs about a tenth of a segment's decoding); decode_segment builds one when it is empty.
  // Opaque; it must follow `connectivity`: reset it after changing that.
  std::shared_ptr<const geometry::VertexPredictionPlan> prediction_plan;

  std::vector<uint32_t> render_to_vertex;  // render vertex -> vertex
  std::vector<uint32_t> render_triangles;  // over render vertices, in material range order
  std::vector<float> texcoords;            // 2 per render vertex, or empty
  std::vector<MaterialRange> material_ranges;  // covers render_triangles (one range at least)
  std::vector<Material> materials;             // at least one
  std::vector<Image> images;
  std::vector<uint32_t> source_to_render;  // source vertex -> render vertex

  uint32_t render_vertex_count() const { return uint32_t(render_to_vertex.size()); }
  uint32_t source_vertex_count() const { return uint32_t(source_to_render.size()); }
};

struct ChunkInfo {
  std::string type;  // four characters, e.g. "TOPO"
  uint64_t offset = 0;
  uint64_t size = 0;
  uint32_t checksum = 0;  // CRC-32C of the chunk's bytes
  uint32_t index = 0;     // which one, for chunks that occur several times (GEOM: segment, IMAG: image)
  uint32_t flags = 0;     // bit 0: critical (a reader that does not know the type must refuse the file)
};

// Limits enforced while opening and decoding (a file that exceeds one is refused, not truncated).
struct AssetLimits {
  uint32_t max_vertices = 1u << 24;
  uint32_t max_triangles = 1u << 25;  // also bounds the connectivity stream's count, which includes
                                      // the triangles that close its holes (dropped when decoded)
  uint32_t max_frames_per_segment = 1u << 16;
  uint32_t max_bases = 1024;
  uint64_t max_decoded_segment_bytes = 1ull << 31;
};

class Asset {
 public:
  // Memory-maps the file (read-only) and checks the container (regular files only). The checksums
  // are checked here, on the bytes as they are now: the file must not change while the asset is
  // open (truncating it makes later reads fault, like any mapping). Use open_memory for files
  // another process may rewrite in place (the cooker's outputs are renamed into place, which is safe).
  static Result<Asset> open_file(const std::string& path, const AssetLimits& limits = {});
  // Takes ownership of the bytes.
  static Result<Asset> open_memory(std::vector<uint8_t> bytes, const AssetLimits& limits = {});
  // Copies share the opened file; a moved-from Asset may only be assigned to or destroyed.

  uint32_t vertex_count() const;         // welded vertices
  uint32_t render_vertex_count() const;
  uint32_t source_vertex_count() const;
  uint32_t triangle_count() const;
  uint64_t file_size() const;
  uint32_t format_version() const;

  const std::vector<ClipInfo>& clips() const;
  const std::vector<SegmentInfo>& segments() const;
  const std::vector<ChunkInfo>& chunks() const;

  // Index of the clip with this name, or -1.
  int32_t find_clip(const std::string& name) const;
  // The segment (index into segments()) holding `frame` of `clip`, and the frame within it.
  struct FrameLocation { uint32_t segment = 0; uint32_t frame_in_segment = 0; };
  Result<FrameLocation> locate_frame(uint32_t clip, uint32_t frame) const;

  Result<Topology> decode_topology() const;
  Result<DecodedSegment> decode_segment(uint32_t segment, const Topology& topology) const;

  const AssetLimits& limits() const;

  struct Impl;

 private:
  explicit Asset(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}
  std::shared_ptr<const Impl> impl_;
};

// CPU reconstruction of one frame of a decoded segment (frame < segment.frame_count), in welded
// vertex order: `positions` holds 3 * segment.vertex_count floats. DecodedSegment::reconstruct_frame
// with its arguments and the segment's array sizes checked (an error instead of a bad access).
Result<void> reconstruct_vertex_positions(const DecodedSegment& segment, uint32_t frame, std::span<float> positions);

// The same frame in source vertex order (the order the tools read and write frames in):
// `positions` holds 3 * topology.source_vertex_count() floats. `topology` is the segment's asset's.
Result<void> reconstruct_source_positions(const Topology& topology, const DecodedSegment& segment, uint32_t frame,
                                          std::span<float> positions);

// Frames [first, first + count) of the segment in source vertex order, frame-major:
// `positions` holds count * 3 * topology.source_vertex_count() floats. Uses the batched
// DecodedSegment::reconstruct_frames, several times faster per frame than frame by frame.
Result<void> reconstruct_source_frames(const Topology& topology, const DecodedSegment& segment, uint32_t first,
                                       uint32_t count, std::span<float> positions);

}  // namespace coddyac
