#include <coddyac/cooker/container_writer.h>

#include "asset/asset_tables.h"
#include "asset/byte_io.h"
#include "asset/container.h"
#include "asset/crc32c.h"

#include <algorithm>

namespace coddyac::cooker {

namespace {

uint64_t align_up(uint64_t value, uint64_t alignment) { return (value + alignment - 1) / alignment * alignment; }

Error invalid(std::string message) { return make_error(ErrorCode::invalid_argument, std::move(message)); }

bool is_first_appearance_numbering(std::span<const uint32_t> map, uint32_t distinct) {
  uint32_t next = 0;
  for (uint32_t id : map) {
    if (id > next) return false;
    if (id == next) ++next;
  }
  return next == distinct;
}

}  // namespace

void ContainerWriter::add_chunk(const std::array<char, 4>& type, uint32_t index, std::vector<uint8_t> bytes,
                                bool critical) {
  chunks_.push_back(Chunk{type, index, critical ? format::kChunkFlagCritical : 0u, std::move(bytes)});
}

std::vector<uint8_t> ContainerWriter::finish() const {
  const uint64_t toc_end = format::kHeaderSize + uint64_t(chunks_.size()) * format::kTocEntrySize;
  std::vector<uint64_t> offsets;
  uint64_t end = toc_end;
  for (const Chunk& chunk : chunks_) {
    uint64_t offset = align_up(end, format::kChunkAlignment);
    offsets.push_back(offset);
    end = offset + chunk.bytes.size();
  }

  format::ByteWriter toc;
  for (size_t i = 0; i < chunks_.size(); ++i) {
    const Chunk& chunk = chunks_[i];
    toc.bytes(std::span(reinterpret_cast<const uint8_t*>(chunk.type.data()), 4));
    toc.u32(chunk.index);
    toc.u64(offsets[i]);
    toc.u64(chunk.bytes.size());
    toc.u32(format::crc32c(chunk.bytes));
    toc.u32(chunk.flags);
  }

  format::ByteWriter header;
  header.bytes(format::kMagic);
  header.u32(format::kVersion);
  header.u32(format::kHeaderSize);
  header.u32(format::kChunkAlignment);
  header.u32(uint32_t(chunks_.size()));
  header.u64(format::kHeaderSize);
  header.u64(end);
  header.u32(format::crc32c(toc.data()));
  header.u32(0);  // flags
  for (int i = 0; i < 12; ++i) header.data().push_back(0);
  header.u32(format::crc32c(header.data()));

  std::vector<uint8_t> file(size_t(end), 0);  // padding stays zero, as readers require
  std::copy(header.data().begin(), header.data().end(), file.begin());
  std::copy(toc.data().begin(), toc.data().end(), file.begin() + format::kHeaderSize);
  for (size_t i = 0; i < chunks_.size(); ++i) {
    std::copy(chunks_[i].bytes.begin(), chunks_[i].bytes.end(), file.begin() + std::ptrdiff_t(offsets[i]));
  }
  return file;
}

Result<std::vector<uint8_t>> build_asset(const AssetContents& c) {
  const DecodedConnectivity& connectivity = c.connectivity;
  const uint32_t vertex_count = connectivity.input_vertex_count;
  const uint32_t triangle_count = connectivity.triangle_count();
  const uint32_t render_count = uint32_t(c.render_to_vertex.size());

  if (vertex_count == 0) return invalid("asset has no vertices");
  if (!is_first_appearance_numbering(c.render_to_vertex, vertex_count)) {
    return invalid("render_to_vertex is not numbered by first appearance over all welded vertices");
  }
  if (!is_first_appearance_numbering(c.source_to_render, render_count)) {
    return invalid("source_to_render is not numbered by first appearance over all render vertices");
  }
  if (!c.texcoords.empty() && c.texcoords.size() != size_t(render_count) * 2) return invalid("texcoords size");
  if (c.corner_render.size() != connectivity.triangles.size()) return invalid("corner_render size");
  for (size_t corner = 0; corner < c.corner_render.size(); ++corner) {
    uint32_t r = c.corner_render[corner];
    if (r >= render_count || c.render_to_vertex[r] != connectivity.input_vertex[connectivity.triangles[corner]]) {
      return invalid("corner " + std::to_string(corner) + ": render vertex is not one of its vertex's");
    }
  }
  if (c.materials.empty()) return invalid("no material");
  if (c.triangle_material.size() != triangle_count) return invalid("triangle_material size");
  for (uint32_t m : c.triangle_material) {
    if (m >= c.materials.size()) return invalid("triangle material out of range");
  }
  for (const Material& m : c.materials) {
    if (m.base_color_image >= int32_t(c.images.size()) || m.base_color_image < -1) return invalid("material image index");
  }
  if (c.clips.empty() || c.segments.size() != c.segment_bytes.size()) return invalid("clips or segment bytes missing");

  format::MeshCounts counts;
  counts.source_vertex_count = uint32_t(c.source_to_render.size());
  counts.render_vertex_count = render_count;
  counts.vertex_count = vertex_count;
  counts.triangle_count = triangle_count;
  counts.clip_count = uint32_t(c.clips.size());
  counts.segment_count = uint32_t(c.segments.size());
  counts.material_count = uint32_t(c.materials.size());
  counts.image_count = uint32_t(c.images.size());
  counts.flags = c.texcoords.empty() ? 0u : format::kMeshFlagTexcoords;

  // Check the clip table the way a reader will, so a bad table fails here, not at load time.
  format::ClipTable table{c.clips, c.segments};
  std::vector<uint8_t> clip_bytes = format::write_clip_table(table);
  AssetLimits no_limits;
  no_limits.max_frames_per_segment = ~0u;
  no_limits.max_bases = ~0u;
  if (auto check = format::read_clip_table(clip_bytes, counts, no_limits); !check) {
    return invalid("clip table: " + check.error().message);
  }

  ContainerWriter writer;
  // Small tables first, then the topology, then segments in playback order, images last: a
  // streaming reader touches the file front to back.
  writer.add_chunk(format::kChunkMesh, 0, format::write_mesh_counts(counts), true);
  writer.add_chunk(format::kChunkClips, 0, std::move(clip_bytes), true);
  writer.add_chunk(format::kChunkMaterials, 0, format::write_materials({c.materials, c.triangle_material}), true);
  writer.add_chunk(format::kChunkTopology, 0, c.connectivity_bytes, true);
  format::RenderAttributes attributes{c.render_to_vertex, c.texcoords, c.corner_render};
  writer.add_chunk(format::kChunkRenderAttributes, 0, format::write_render_attributes(attributes, connectivity), true);
  writer.add_chunk(format::kChunkSourceMap, 0, format::write_source_map(c.source_to_render), true);
  for (size_t s = 0; s < c.segments.size(); ++s) {
    writer.add_chunk(format::kChunkGeometry, uint32_t(s), c.segment_bytes[s], true);
  }
  for (size_t i = 0; i < c.images.size(); ++i) {
    writer.add_chunk(format::kChunkImage, uint32_t(i), format::write_image(c.images[i]), true);
  }
  return writer.finish();
}

}  // namespace coddyac::cooker
