#include "asset/asset_tables.h"

#include "asset/byte_io.h"
#include "entropy/range_coder.h"

#include <cmath>
#include <string>

namespace coddyac::format {

namespace {

Error corrupt(std::string message) { return make_error(ErrorCode::corrupt, std::move(message)); }

bool finite(float value) { return std::isfinite(value); }

// Why reading a table failed: a string over its limit, or the chunk ending before the table does.
Error table_error(const ByteReader& r, const char* chunk, const char* strings, const char* where) {
  if (r.string_too_long()) return corrupt(std::string(chunk) + ": " + strings + " is longer than the format allows");
  return make_error(ErrorCode::truncated, std::string(chunk) + " chunk ends inside " + where);
}

// Appends a u32 length and a coded stream.
void append_stream(ByteWriter& writer, const std::vector<uint8_t>& stream) {
  writer.u32(uint32_t(stream.size()));
  writer.bytes(stream);
}

// Contexts for the per-corner render vertex choice: two candidates (the common UV seam) and more.
struct CornerModels {
  entropy::BitModel same_as_last[2];
  entropy::UnsignedModel index[2];
};

// For each welded vertex, its render vertices in id order (compressed sparse rows).
struct RenderVerticesOfVertex {
  std::vector<uint32_t> offsets;  // vertex_count + 1
  std::vector<uint32_t> renders;

  RenderVerticesOfVertex(std::span<const uint32_t> render_to_vertex, uint32_t vertex_count)
      : offsets(size_t(vertex_count) + 1, 0), renders(render_to_vertex.size()) {
    for (uint32_t v : render_to_vertex) ++offsets[size_t(v) + 1];
    for (uint32_t v = 0; v < vertex_count; ++v) offsets[v + 1] += offsets[v];
    std::vector<uint32_t> fill(offsets.begin(), offsets.end() - 1);
    for (uint32_t r = 0; r < render_to_vertex.size(); ++r) renders[fill[render_to_vertex[r]]++] = r;
  }
  uint32_t count(uint32_t v) const { return offsets[v + 1] - offsets[v]; }
};

constexpr uint32_t kNoChoice = ~0u;

}  // namespace

// --- MESH ---------------------------------------------------------------------------------------

std::vector<uint8_t> write_mesh_counts(const MeshCounts& counts) {
  ByteWriter w;
  w.u32(counts.source_vertex_count);
  w.u32(counts.render_vertex_count);
  w.u32(counts.vertex_count);
  w.u32(counts.triangle_count);
  w.u32(counts.clip_count);
  w.u32(counts.segment_count);
  w.u32(counts.material_count);
  w.u32(counts.image_count);
  w.u32(counts.flags);
  return w.take();
}

Result<MeshCounts> read_mesh_counts(std::span<const uint8_t> bytes, const AssetLimits& limits) {
  ByteReader r(bytes);
  MeshCounts c;
  c.source_vertex_count = r.u32();
  c.render_vertex_count = r.u32();
  c.vertex_count = r.u32();
  c.triangle_count = r.u32();
  c.clip_count = r.u32();
  c.segment_count = r.u32();
  c.material_count = r.u32();
  c.image_count = r.u32();
  c.flags = r.u32();
  if (r.failed()) return make_error(ErrorCode::truncated, "MESH chunk is too short");
  if (r.remaining() != 0) return corrupt("MESH: " + std::to_string(bytes.size()) + " bytes, 36 expected");
  if (c.vertex_count == 0) return corrupt("MESH: no vertices");
  for (const auto& [count, space] : {std::pair{c.source_vertex_count, "source"}, std::pair{c.render_vertex_count, "render"},
                                     std::pair{c.vertex_count, "welded"}}) {
    if (count > limits.max_vertices) {
      return make_error(ErrorCode::limit_exceeded, "MESH: " + std::to_string(count) + " " + space +
                                                       " vertices, more than the limit of " +
                                                       std::to_string(limits.max_vertices));
    }
  }
  if (c.triangle_count > limits.max_triangles) {
    return make_error(ErrorCode::limit_exceeded, "MESH: " + std::to_string(c.triangle_count) +
                                                     " triangles, more than the limit of " +
                                                     std::to_string(limits.max_triangles));
  }
  // Each space maps onto the next and covers it.
  if (c.render_vertex_count < c.vertex_count || c.source_vertex_count < c.render_vertex_count) {
    return corrupt("MESH: vertex counts are inconsistent (source < render or render < welded)");
  }
  if (c.clip_count == 0 || c.segment_count < c.clip_count) return corrupt("MESH: no clips or fewer segments than clips");
  if (c.material_count == 0) return corrupt("MESH: no material");
  if ((c.flags & ~kMeshFlagTexcoords) != 0) return make_error(ErrorCode::unsupported, "MESH: unknown flags");
  return c;
}

// --- CLIP ---------------------------------------------------------------------------------------

std::vector<uint8_t> write_clip_table(const ClipTable& table) {
  ByteWriter w;
  w.u32(uint32_t(table.clips.size()));
  w.u32(uint32_t(table.segments.size()));
  for (const ClipInfo& clip : table.clips) {
    w.string(clip.name);
    w.f32(clip.frames_per_second);
    w.u32(clip.frame_count);
    w.u32(clip.first_segment);
    w.u32(clip.segment_count);
    for (float x : clip.bounds_min) w.f32(x);
    for (float x : clip.bounds_max) w.f32(x);
  }
  for (const SegmentInfo& segment : table.segments) {
    w.u32(segment.clip);
    w.u32(segment.first_frame);
    w.u32(segment.frame_count);
    w.u32(segment.basis_count);
  }
  return w.take();
}

Result<ClipTable> read_clip_table(std::span<const uint8_t> bytes, const MeshCounts& counts, const AssetLimits& limits) {
  constexpr uint64_t kMinClipBytes = 44, kSegmentBytes = 16;
  ByteReader r(bytes);
  uint32_t clip_count = r.u32();
  uint32_t segment_count = r.u32();
  if (r.failed()) return make_error(ErrorCode::truncated, "CLIP chunk is too short");
  if (clip_count != counts.clip_count || segment_count != counts.segment_count) {
    return corrupt("CLIP: clip or segment count differs from MESH");
  }
  if (uint64_t(clip_count) * kMinClipBytes + uint64_t(segment_count) * kSegmentBytes > r.remaining()) {
    return make_error(ErrorCode::truncated, "CLIP: " + std::to_string(clip_count) + " clips and " +
                                                std::to_string(segment_count) + " segments do not fit in the chunk");
  }
  ClipTable table;
  table.clips.resize(clip_count);
  table.segments.resize(segment_count);
  for (ClipInfo& clip : table.clips) {
    clip.name = r.string(kMaxNameLength);
    clip.frames_per_second = r.f32();
    clip.frame_count = r.u32();
    clip.first_segment = r.u32();
    clip.segment_count = r.u32();
    for (float& x : clip.bounds_min) x = r.f32();
    for (float& x : clip.bounds_max) x = r.f32();
  }
  for (SegmentInfo& segment : table.segments) {
    segment.clip = r.u32();
    segment.first_frame = r.u32();
    segment.frame_count = r.u32();
    segment.basis_count = r.u32();
  }
  if (r.failed()) return table_error(r, "CLIP", "a clip name", "its tables");
  if (r.remaining() != 0) return corrupt("CLIP: " + std::to_string(r.remaining()) + " bytes after its tables");

  // Segments are stored clip after clip and cover each clip's frames in order, without gaps.
  uint32_t next_segment = 0;
  for (uint32_t c = 0; c < clip_count; ++c) {
    const ClipInfo& clip = table.clips[c];
    std::string what = "CLIP: clip " + std::to_string(c);
    if (!finite(clip.frames_per_second) || clip.frames_per_second <= 0) return corrupt(what + ": bad frame rate");
    for (int a = 0; a < 3; ++a) {
      if (!finite(clip.bounds_min[a]) || !finite(clip.bounds_max[a])) return corrupt(what + ": bounds not finite");
    }
    if (clip.frame_count == 0 || clip.segment_count == 0) return corrupt(what + ": no frames");
    if (clip.first_segment != next_segment || clip.segment_count > segment_count - next_segment) {
      return corrupt(what + ": segments out of order");
    }
    uint32_t next_frame = 0;
    for (uint32_t s = clip.first_segment; s < clip.first_segment + clip.segment_count; ++s) {
      const SegmentInfo& segment = table.segments[s];
      std::string swhat = "CLIP: segment " + std::to_string(s);
      if (segment.clip != c || segment.first_frame != next_frame) return corrupt(swhat + ": frames out of order");
      if (segment.frame_count == 0) return corrupt(swhat + ": no frames");
      if (segment.frame_count > limits.max_frames_per_segment) {
        return make_error(ErrorCode::limit_exceeded, swhat + ": " + std::to_string(segment.frame_count) +
                                                         " frames, more than the limit");
      }
      if (segment.basis_count > limits.max_bases) {
        return make_error(ErrorCode::limit_exceeded, swhat + ": " + std::to_string(segment.basis_count) +
                                                         " bases, more than the limit");
      }
      if (segment.frame_count > clip.frame_count - next_frame) return corrupt(swhat + ": runs past its clip");
      next_frame += segment.frame_count;
    }
    if (next_frame != clip.frame_count) return corrupt(what + ": segments do not cover its frames");
    next_segment += clip.segment_count;
  }
  if (next_segment != segment_count) return corrupt("CLIP: segments that belong to no clip");
  return table;
}

// --- First-appearance maps ------------------------------------------------------------------------

void encode_first_appearance_map(std::span<const uint32_t> map, std::vector<uint8_t>& out) {
  entropy::RangeEncoder encoder;
  entropy::BitModel is_new;
  entropy::UnsignedModel distance_back;
  uint32_t next = 0;
  for (uint32_t id : map) {
    if (id == next) {
      encoder.encode_bit(is_new, 1);
      ++next;
    } else {
      encoder.encode_bit(is_new, 0);
      distance_back.encode(encoder, next - 1 - id);
    }
  }
  out = encoder.finish();
}

Result<std::vector<uint32_t>> decode_first_appearance_map(std::span<const uint8_t> bytes, uint32_t count,
                                                          uint32_t distinct_count, const char* what) {
  // Each entry takes at least one coded decision: a count the stream cannot hold is refused
  // before the map is allocated.
  if (count > entropy::max_decisions_in(bytes.size())) {
    return corrupt(std::string(what) + ": " + std::to_string(count) + " entries declared in a stream of " +
                   std::to_string(bytes.size()) + " bytes");
  }
  entropy::RangeDecoder decoder(bytes);
  entropy::BitModel is_new;
  entropy::UnsignedModel distance_back;
  std::vector<uint32_t> map(count);
  uint32_t next = 0;
  for (uint32_t i = 0; i < count; ++i) {
    if (decoder.decode_bit(is_new)) {
      if (next == distinct_count) return corrupt(std::string(what) + ": more ids than declared");
      map[i] = next++;
    } else {
      uint32_t back = distance_back.decode(decoder);
      if (back >= next) return corrupt(std::string(what) + ": reference to an id not yet seen");
      map[i] = next - 1 - back;
    }
    if (decoder.failed()) return corrupt(std::string(what) + ": coded stream is damaged or truncated");
  }
  if (next != distinct_count) return corrupt(std::string(what) + ": fewer ids than declared");
  return map;
}

// --- SMAP ---------------------------------------------------------------------------------------

std::vector<uint8_t> write_source_map(std::span<const uint32_t> source_to_render) {
  ByteWriter w;
  w.u32(uint32_t(source_to_render.size()));
  std::vector<uint8_t> stream;
  encode_first_appearance_map(source_to_render, stream);
  append_stream(w, stream);
  return w.take();
}

Result<std::vector<uint32_t>> read_source_map(std::span<const uint8_t> bytes, const MeshCounts& counts) {
  ByteReader r(bytes);
  uint32_t count = r.u32();
  uint32_t stream_size = r.u32();
  std::span<const uint8_t> stream = r.bytes(stream_size);
  if (r.failed()) return make_error(ErrorCode::truncated, "SMAP chunk is too short");
  if (r.remaining() != 0) return corrupt("SMAP: " + std::to_string(r.remaining()) + " bytes after its stream");
  if (count != counts.source_vertex_count) return corrupt("SMAP: source vertex count differs from MESH");
  return decode_first_appearance_map(stream, count, counts.render_vertex_count, "SMAP");
}

// --- RATR ---------------------------------------------------------------------------------------

std::vector<uint8_t> write_render_attributes(const RenderAttributes& attributes, const DecodedConnectivity& connectivity) {
  const uint32_t render_count = uint32_t(attributes.render_to_vertex.size());
  const uint32_t vertex_count = connectivity.input_vertex_count;
  ByteWriter w;
  w.u32(render_count);
  w.u32(attributes.texcoords.empty() ? 0u : kMeshFlagTexcoords);
  for (float x : attributes.texcoords) w.f32(x);

  std::vector<uint8_t> stream;
  encode_first_appearance_map(attributes.render_to_vertex, stream);
  append_stream(w, stream);

  RenderVerticesOfVertex renders(attributes.render_to_vertex, vertex_count);
  std::vector<uint32_t> last_choice(connectivity.decoded_vertex_count(), kNoChoice);
  CornerModels models;
  entropy::RangeEncoder encoder;
  for (size_t corner = 0; corner < connectivity.triangles.size(); ++corner) {
    uint32_t decoded = connectivity.triangles[corner];
    uint32_t vertex = connectivity.input_vertex[decoded];
    uint32_t n = renders.count(vertex);
    if (n <= 1) continue;
    uint32_t choice = 0;
    while (choice + 1 < n && renders.renders[renders.offsets[vertex] + choice] != attributes.corner_render[corner]) ++choice;
    int context = n == 2 ? 0 : 1;
    uint32_t& last = last_choice[decoded];
    if (last != kNoChoice) {
      encoder.encode_bit(models.same_as_last[context], choice == last ? 1 : 0);
      if (choice != last) models.index[context].encode(encoder, choice);
    } else {
      models.index[context].encode(encoder, choice);
    }
    last = choice;
  }
  append_stream(w, encoder.finish());
  return w.take();
}

Result<RenderAttributes> read_render_attributes(std::span<const uint8_t> bytes, const MeshCounts& counts,
                                                const DecodedConnectivity& connectivity) {
  ByteReader r(bytes);
  uint32_t render_count = r.u32();
  uint32_t flags = r.u32();
  if (r.failed()) return make_error(ErrorCode::truncated, "RATR chunk is too short");
  if (render_count != counts.render_vertex_count) return corrupt("RATR: render vertex count differs from MESH");
  if (flags != (counts.flags & kMeshFlagTexcoords)) return corrupt("RATR: texture coordinate flag differs from MESH");
  if (connectivity.input_vertex_count != counts.vertex_count) return corrupt("RATR: topology vertex count differs");

  RenderAttributes attributes;
  if (flags & kMeshFlagTexcoords) {
    if (uint64_t(render_count) * 8 > r.remaining()) return make_error(ErrorCode::truncated, "RATR: texture coordinates truncated");
    attributes.texcoords.resize(size_t(render_count) * 2);
    for (float& x : attributes.texcoords) {
      x = r.f32();
      if (!finite(x)) return corrupt("RATR: texture coordinate not finite");
    }
  }
  uint32_t map_size = r.u32();
  std::span<const uint8_t> map_stream = r.bytes(map_size);
  uint32_t corner_size = r.u32();
  std::span<const uint8_t> corner_stream = r.bytes(corner_size);
  if (r.failed()) return make_error(ErrorCode::truncated, "RATR chunk ends inside its streams");
  if (r.remaining() != 0) return corrupt("RATR: " + std::to_string(r.remaining()) + " bytes after its streams");

  auto map = decode_first_appearance_map(map_stream, render_count, counts.vertex_count, "RATR");
  if (!map) return map.error();
  attributes.render_to_vertex = std::move(map.value());

  RenderVerticesOfVertex renders(attributes.render_to_vertex, counts.vertex_count);
  std::vector<uint32_t> last_choice(connectivity.decoded_vertex_count(), kNoChoice);
  CornerModels models;
  entropy::RangeDecoder decoder(corner_stream);
  attributes.corner_render.assign(connectivity.triangles.size(), 0u);
  for (size_t corner = 0; corner < connectivity.triangles.size(); ++corner) {
    uint32_t decoded = connectivity.triangles[corner];
    uint32_t vertex = connectivity.input_vertex[decoded];
    uint32_t n = renders.count(vertex);
    uint32_t choice = 0;
    if (n > 1) {
      int context = n == 2 ? 0 : 1;
      uint32_t& last = last_choice[decoded];
      if (last != kNoChoice && decoder.decode_bit(models.same_as_last[context])) {
        choice = last;
      } else {
        choice = models.index[context].decode(decoder);
      }
      if (choice >= n || decoder.failed()) return corrupt("RATR: corner render vertex stream is damaged");
      last = choice;
    }
    attributes.corner_render[corner] = renders.renders[renders.offsets[vertex] + choice];
  }
  return attributes;
}

// --- MATL ---------------------------------------------------------------------------------------

std::vector<uint8_t> write_materials(const MaterialTable& table) {
  ByteWriter w;
  w.u32(uint32_t(table.materials.size()));
  for (const Material& material : table.materials) {
    w.string(material.name);
    for (float x : material.base_color_factor) w.f32(x);
    w.i32(material.base_color_image);
  }
  w.u32(uint32_t(table.triangle_material.size()));
  std::vector<uint8_t> stream;
  if (table.materials.size() > 1) {
    entropy::RangeEncoder encoder;
    entropy::BitModel same_as_previous;
    entropy::UnsignedModel index;
    uint32_t previous = 0;
    for (uint32_t material : table.triangle_material) {
      encoder.encode_bit(same_as_previous, material == previous ? 1 : 0);
      if (material != previous) index.encode(encoder, material);
      previous = material;
    }
    stream = encoder.finish();
  }
  append_stream(w, stream);
  return w.take();
}

Result<MaterialTable> read_materials(std::span<const uint8_t> bytes, const MeshCounts& counts) {
  constexpr uint64_t kMinMaterialBytes = 24;
  ByteReader r(bytes);
  uint32_t material_count = r.u32();
  if (r.failed()) return make_error(ErrorCode::truncated, "MATL chunk is too short");
  if (material_count != counts.material_count) return corrupt("MATL: material count differs from MESH");
  if (uint64_t(material_count) * kMinMaterialBytes > r.remaining()) {
    return make_error(ErrorCode::truncated, "MATL: " + std::to_string(material_count) + " materials do not fit");
  }
  MaterialTable table;
  table.materials.resize(material_count);
  for (Material& material : table.materials) {
    material.name = r.string(kMaxNameLength);
    for (float& x : material.base_color_factor) {
      x = r.f32();
      if (!finite(x)) return corrupt("MATL: base colour factor not finite");
    }
    material.base_color_image = r.i32();
    if (material.base_color_image < -1 || (material.base_color_image >= 0 && uint32_t(material.base_color_image) >= counts.image_count)) {
      return corrupt("MATL: base colour image index out of range");
    }
  }
  uint32_t triangle_count = r.u32();
  uint32_t stream_size = r.u32();
  std::span<const uint8_t> stream = r.bytes(stream_size);
  if (r.failed()) return table_error(r, "MATL", "a material name", "its tables");
  if (r.remaining() != 0) return corrupt("MATL: " + std::to_string(r.remaining()) + " bytes after its tables");
  if (triangle_count != counts.triangle_count) return corrupt("MATL: triangle count differs from MESH");
  table.triangle_material.assign(triangle_count, 0);
  if (material_count > 1) {
    entropy::RangeDecoder decoder(stream);
    entropy::BitModel same_as_previous;
    entropy::UnsignedModel index;
    uint32_t previous = 0;
    for (uint32_t& material : table.triangle_material) {
      material = decoder.decode_bit(same_as_previous) ? previous : index.decode(decoder);
      if (material >= material_count || decoder.failed()) return corrupt("MATL: triangle material stream is damaged");
      previous = material;
    }
  }
  return table;
}

// --- IMAG ---------------------------------------------------------------------------------------

std::vector<uint8_t> write_image(const Image& image) {
  ByteWriter w;
  w.string(image.name);
  w.string(image.mime_type);
  w.u64(image.encoded.size());
  w.bytes(image.encoded);
  return w.take();
}

Result<Image> read_image(std::span<const uint8_t> bytes) {
  ByteReader r(bytes);
  Image image;
  image.name = r.string(kMaxNameLength);
  image.mime_type = r.string(256);
  uint64_t size = r.u64();
  std::span<const uint8_t> encoded = r.bytes(size);
  if (r.failed()) return table_error(r, "IMAG", "the image name or MIME type", "the image");
  if (r.remaining() != 0) return corrupt("IMAG: " + std::to_string(r.remaining()) + " bytes after the image");
  if (image.mime_type != "image/png" && image.mime_type != "image/jpeg")
    return make_error(ErrorCode::unsupported, "IMAG: MIME type '" + image.mime_type.substr(0, 64) + "' (image/png or image/jpeg)");
  image.encoded.assign(encoded.begin(), encoded.end());
  return image;
}

}  // namespace coddyac::format
