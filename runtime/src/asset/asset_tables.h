// The contents of the .cmp chunks other than the codec streams (docs/format.md): what each chunk
// holds and how it is written and read. Writers are used by the cooker, readers by Asset; keeping
// both halves here keeps them in step. Every reader is safe for untrusted bytes: counts are
// checked against the bytes present and the limits before anything is allocated.
#pragma once

#include <coddyac/asset.h>
#include <coddyac/connectivity.h>
#include <coddyac/result.h>

#include <cstdint>
#include <span>
#include <vector>

namespace coddyac::format {

inline constexpr uint32_t kMeshFlagTexcoords = 1u;
inline constexpr uint32_t kMaxNameLength = 4096;

// MESH: the counts everything else is checked against.
struct MeshCounts {
  uint32_t source_vertex_count = 0;
  uint32_t render_vertex_count = 0;
  uint32_t vertex_count = 0;  // welded
  uint32_t triangle_count = 0;
  uint32_t clip_count = 0;
  uint32_t segment_count = 0;
  uint32_t material_count = 0;
  uint32_t image_count = 0;
  uint32_t flags = 0;
};
std::vector<uint8_t> write_mesh_counts(const MeshCounts& counts);
Result<MeshCounts> read_mesh_counts(std::span<const uint8_t> bytes, const AssetLimits& limits);

// CLIP: the clips and their segments.
struct ClipTable {
  std::vector<ClipInfo> clips;
  std::vector<SegmentInfo> segments;  // compressed_bytes is not stored: it is the GEOM chunk's size
};
std::vector<uint8_t> write_clip_table(const ClipTable& table);
Result<ClipTable> read_clip_table(std::span<const uint8_t> bytes, const MeshCounts& counts, const AssetLimits& limits);

// A map onto ids numbered by first appearance (map[i] <= max(map[0..i)) + 1), as source -> render
// and render -> welded are. Coded per entry: "new id" (adaptive bit), else how far back the id is.
void encode_first_appearance_map(std::span<const uint32_t> map, std::vector<uint8_t>& out);
Result<std::vector<uint32_t>> decode_first_appearance_map(std::span<const uint8_t> bytes, uint32_t count,
                                                          uint32_t distinct_count, const char* what);

// SMAP: source vertex -> render vertex.
std::vector<uint8_t> write_source_map(std::span<const uint32_t> source_to_render);
Result<std::vector<uint32_t>> read_source_map(std::span<const uint8_t> bytes, const MeshCounts& counts);

// RATR: render vertex -> welded vertex, texture coordinates (raw float32), and for each corner of
// the decoded triangles (traversal order) its render vertex. A corner whose welded vertex has one
// render vertex costs nothing; otherwise "same choice as this decoded vertex's last corner"
// (adaptive bit), else the index among the welded vertex's render vertices (in id order).
struct RenderAttributes {
  std::vector<uint32_t> render_to_vertex;
  std::vector<float> texcoords;      // 2 per render vertex, or empty
  std::vector<uint32_t> corner_render;  // 3 per decoded triangle
};
std::vector<uint8_t> write_render_attributes(const RenderAttributes& attributes, const DecodedConnectivity& connectivity);
Result<RenderAttributes> read_render_attributes(std::span<const uint8_t> bytes, const MeshCounts& counts,
                                                const DecodedConnectivity& connectivity);

// MATL: the materials and each decoded triangle's material ("same as the previous triangle"
// adaptive bit, else the index).
struct MaterialTable {
  std::vector<Material> materials;
  std::vector<uint32_t> triangle_material;  // per decoded triangle
};
std::vector<uint8_t> write_materials(const MaterialTable& table);
Result<MaterialTable> read_materials(std::span<const uint8_t> bytes, const MeshCounts& counts);

// IMAG: one embedded image (name, MIME type, the PNG/JPEG file's bytes).
std::vector<uint8_t> write_image(const Image& image);
Result<Image> read_image(std::span<const uint8_t> bytes);

}  // namespace coddyac::format
