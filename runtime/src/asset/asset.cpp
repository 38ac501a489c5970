// Asset: opening a .cmp (container check, small tables) and decoding its topology and segments.
#include <coddyac/asset.h>

#include "asset/asset_tables.h"
#include "asset/container.h"
#include "asset/mapped_file.h"

#include "geometry/geometry_decoder.h"
#include "geometry/vertex_prediction.h"

#include <algorithm>
#include <map>
#include <string>

namespace coddyac {

using format::ChunkEntry;

struct Asset::Impl {
  std::vector<uint8_t> owned;
  format::MappedFile mapped;
  std::span<const uint8_t> bytes;
  AssetLimits limits;
  uint32_t version = 0;

  format::MeshCounts counts;
  std::vector<ClipInfo> clips;
  std::vector<SegmentInfo> segments;
  std::vector<ChunkInfo> chunks;

  ChunkEntry topology, source_map, render_attributes, materials;
  std::vector<ChunkEntry> geometry;  // per segment
  std::vector<ChunkEntry> images;    // per image

  std::span<const uint8_t> chunk(const ChunkEntry& entry) const { return format::chunk_bytes(bytes, entry); }
};

namespace {

Error corrupt(std::string message) { return make_error(ErrorCode::corrupt, std::move(message)); }

Result<void> parse(Asset::Impl& impl) {
  auto view = format::parse_container(impl.bytes);
  if (!view) return view.error();
  impl.version = view->version;

  // Sort the chunks out by type: the singletons, then the indexed ones, skipping unknown types.
  std::map<format::ChunkType, std::vector<const ChunkEntry*>> by_type;
  for (const ChunkEntry& chunk : view->chunks) {
    ChunkInfo info;
    info.type = format::chunk_type_name(chunk.type);
    info.offset = chunk.offset;
    info.size = chunk.size;
    info.checksum = chunk.checksum;
    info.index = chunk.index;
    info.flags = chunk.flags;
    impl.chunks.push_back(std::move(info));
    by_type[chunk.type].push_back(&chunk);
  }
  const format::ChunkType known[] = {format::kChunkMesh,           format::kChunkTopology,
                                     format::kChunkClips,          format::kChunkGeometry,
                                     format::kChunkSourceMap,      format::kChunkRenderAttributes,
                                     format::kChunkMaterials,      format::kChunkImage};
  for (const auto& [type, entries] : by_type) {
    if (std::find(std::begin(known), std::end(known), type) != std::end(known)) continue;
    for (const ChunkEntry* entry : entries) {
      if (entry->flags & format::kChunkFlagCritical) {
        return make_error(ErrorCode::unsupported, "critical chunk of unknown type " + format::chunk_type_name(type));
      }
    }
  }
  auto single = [&](const format::ChunkType& type) -> Result<ChunkEntry> {
    auto it = by_type.find(type);
    if (it == by_type.end()) return corrupt("no " + format::chunk_type_name(type) + " chunk");
    if (it->second.size() != 1) return corrupt("more than one " + format::chunk_type_name(type) + " chunk");
    if (it->second.front()->index != 0) return corrupt(format::chunk_type_name(type) + " chunk index is not 0");
    return *it->second.front();
  };
  auto indexed = [&](const format::ChunkType& type, uint32_t count, std::vector<ChunkEntry>& out) -> Result<void> {
    auto it = by_type.find(type);
    size_t present = it == by_type.end() ? 0 : it->second.size();
    if (present != count) {
      return corrupt(std::to_string(present) + " " + format::chunk_type_name(type) + " chunks, " +
                     std::to_string(count) + " expected");
    }
    out.assign(count, ChunkEntry{});
    std::vector<bool> seen(count, false);
    for (uint32_t i = 0; i < count; ++i) {
      const ChunkEntry* entry = it->second[i];
      if (entry->index >= count || seen[entry->index]) {
        return corrupt(format::chunk_type_name(type) + " chunk index out of range or repeated");
      }
      seen[entry->index] = true;
      out[entry->index] = *entry;
    }
    return {};
  };

  auto mesh = single(format::kChunkMesh);
  if (!mesh) return mesh.error();
  auto counts = format::read_mesh_counts(impl.chunk(*mesh), impl.limits);
  if (!counts) return counts.error();
  impl.counts = *counts;

  // The table of contents was checked against the file size, so the counts below that index
  // chunks are bounded by the chunks present before they size anything.
  for (auto [type, target] : {std::pair{format::kChunkTopology, &impl.topology},
                              std::pair{format::kChunkSourceMap, &impl.source_map},
                              std::pair{format::kChunkRenderAttributes, &impl.render_attributes},
                              std::pair{format::kChunkMaterials, &impl.materials}}) {
    auto entry = single(type);
    if (!entry) return entry.error();
    *target = *entry;
  }
  CODDYAC_TRY(indexed(format::kChunkGeometry, impl.counts.segment_count, impl.geometry));
  CODDYAC_TRY(indexed(format::kChunkImage, impl.counts.image_count, impl.images));

  auto clips_chunk = single(format::kChunkClips);
  if (!clips_chunk) return clips_chunk.error();
  auto table = format::read_clip_table(impl.chunk(*clips_chunk), impl.counts, impl.limits);
  if (!table) return table.error();
  impl.clips = std::move(table->clips);
  impl.segments = std::move(table->segments);
  for (size_t s = 0; s < impl.segments.size(); ++s) impl.segments[s].compressed_bytes = impl.geometry[s].size;
  return {};
}

}  // namespace

Result<Asset> Asset::open_file(const std::string& path, const AssetLimits& limits) {
  auto mapped = format::MappedFile::open(path);
  if (!mapped) return mapped.error();
  auto impl = std::make_shared<Impl>();
  impl->limits = limits;
  impl->mapped = std::move(mapped.value());
  impl->bytes = impl->mapped.bytes();
  if (auto parsed = parse(*impl); !parsed) return make_error(parsed.error().code, path + ": " + parsed.error().message);
  return Asset(std::move(impl));
}

Result<Asset> Asset::open_memory(std::vector<uint8_t> bytes, const AssetLimits& limits) {
  auto impl = std::make_shared<Impl>();
  impl->limits = limits;
  impl->owned = std::move(bytes);
  impl->bytes = impl->owned;
  CODDYAC_TRY(parse(*impl));
  return Asset(std::move(impl));
}

uint32_t Asset::vertex_count() const { return impl_->counts.vertex_count; }
uint32_t Asset::render_vertex_count() const { return impl_->counts.render_vertex_count; }
uint32_t Asset::source_vertex_count() const { return impl_->counts.source_vertex_count; }
uint32_t Asset::triangle_count() const { return impl_->counts.triangle_count; }
uint64_t Asset::file_size() const { return impl_->bytes.size(); }
uint32_t Asset::format_version() const { return impl_->version; }
const std::vector<ClipInfo>& Asset::clips() const { return impl_->clips; }
const std::vector<SegmentInfo>& Asset::segments() const { return impl_->segments; }
const std::vector<ChunkInfo>& Asset::chunks() const { return impl_->chunks; }
const AssetLimits& Asset::limits() const { return impl_->limits; }

int32_t Asset::find_clip(const std::string& name) const {
  for (size_t i = 0; i < impl_->clips.size(); ++i) {
    if (impl_->clips[i].name == name) return int32_t(i);
  }
  return -1;
}

Result<Asset::FrameLocation> Asset::locate_frame(uint32_t clip, uint32_t frame) const {
  if (clip >= impl_->clips.size()) return make_error(ErrorCode::invalid_argument, "clip " + std::to_string(clip) + " does not exist");
  const ClipInfo& info = impl_->clips[clip];
  if (frame >= info.frame_count) {
    return make_error(ErrorCode::invalid_argument, "frame " + std::to_string(frame) + " of clip '" + info.name +
                                                       "', which has " + std::to_string(info.frame_count));
  }
  // Segments of a clip are contiguous and ordered by first frame: binary search.
  auto first = impl_->segments.begin() + info.first_segment;
  auto last = first + info.segment_count;
  auto it = std::upper_bound(first, last, frame, [](uint32_t f, const SegmentInfo& s) { return f < s.first_frame; });
  --it;
  return FrameLocation{uint32_t(it - impl_->segments.begin()), frame - it->first_frame};
}

Result<Topology> Asset::decode_topology() const {
  const Impl& impl = *impl_;
  const format::MeshCounts& counts = impl.counts;
  Topology topology;
  topology.vertex_count = counts.vertex_count;

  ConnectivityLimits connectivity_limits;
  // Cutting non-manifold input can add vertices, at most three per triangle.
  connectivity_limits.max_vertices = uint32_t(std::min<uint64_t>(uint64_t(impl.limits.max_vertices) * 4, 1u << 31));
  connectivity_limits.max_triangles = impl.limits.max_triangles;
  // The stream's own counts must agree with MESH before anything is decoded (and allocated).
  const std::span<const uint8_t> topology_bytes = impl.chunk(impl.topology);
  auto header = read_connectivity_header(topology_bytes, connectivity_limits);
  if (!header) return make_error(header.error().code, "TOPO: " + header.error().message);
  if (header->input_vertex_count != counts.vertex_count || header->max_triangle_count() < counts.triangle_count) {
    return corrupt("TOPO: vertex or triangle count differs from MESH");
  }
  auto connectivity = decode_connectivity(topology_bytes, connectivity_limits);
  if (!connectivity) return make_error(connectivity.error().code, "TOPO: " + connectivity.error().message);
  topology.connectivity = std::move(connectivity.value());
  const DecodedConnectivity& c = topology.connectivity;
  if (c.input_vertex_count != counts.vertex_count || c.triangle_count() != counts.triangle_count) {
    return corrupt("TOPO: vertex or triangle count differs from MESH");
  }
  for (uint32_t v : c.input_vertex) {
    if (v >= counts.vertex_count) return corrupt("TOPO: decoded vertex maps outside the mesh");
  }
  {
    auto plan = geometry::build_vertex_prediction(c);
    if (!plan) return corrupt("TOPO: " + plan.error().message);
    topology.prediction_plan = std::make_shared<const geometry::VertexPredictionPlan>(std::move(plan.value()));
  }
  topology.triangles.resize(c.triangles.size());
  for (size_t i = 0; i < c.triangles.size(); ++i) {
    if (c.triangles[i] >= c.decoded_vertex_count()) return corrupt("TOPO: triangle index out of range");
    topology.triangles[i] = c.input_vertex[c.triangles[i]];
  }

  auto attributes = format::read_render_attributes(impl.chunk(impl.render_attributes), counts, c);
  if (!attributes) return attributes.error();
  topology.render_to_vertex = std::move(attributes->render_to_vertex);
  topology.texcoords = std::move(attributes->texcoords);

  auto materials = format::read_materials(impl.chunk(impl.materials), counts);
  if (!materials) return materials.error();
  topology.materials = std::move(materials->materials);

  // Render triangles: the decoded triangles ordered by material (stable, so each material's
  // triangles keep the traversal order), giving one contiguous range per material used.
  const uint32_t material_count = uint32_t(topology.materials.size());
  std::vector<uint32_t> per_material(material_count, 0);
  for (uint32_t m : materials->triangle_material) ++per_material[m];
  std::vector<uint32_t> next_triangle(material_count, 0);
  uint32_t first = 0;
  for (uint32_t m = 0; m < material_count; ++m) {
    next_triangle[m] = first;
    if (per_material[m] > 0) topology.material_ranges.push_back(MaterialRange{m, first, per_material[m]});
    first += per_material[m];
  }
  if (topology.material_ranges.empty()) topology.material_ranges.push_back(MaterialRange{0, 0, 0});
  topology.render_triangles.resize(c.triangles.size());
  for (uint32_t t = 0; t < c.triangle_count(); ++t) {
    uint32_t to = next_triangle[materials->triangle_material[t]]++;
    for (int k = 0; k < 3; ++k) topology.render_triangles[size_t(to) * 3 + k] = attributes->corner_render[size_t(t) * 3 + k];
  }

  auto source_map = format::read_source_map(impl.chunk(impl.source_map), counts);
  if (!source_map) return source_map.error();
  topology.source_to_render = std::move(source_map.value());

  topology.images.reserve(impl.images.size());
  for (size_t i = 0; i < impl.images.size(); ++i) {
    auto image = format::read_image(impl.chunk(impl.images[i]));
    if (!image) return make_error(image.error().code, "image " + std::to_string(i) + ": " + image.error().message);
    topology.images.push_back(std::move(image.value()));
  }
  return topology;
}

Result<DecodedSegment> Asset::decode_segment(uint32_t segment, const Topology& topology) const {
  const Impl& impl = *impl_;
  if (segment >= impl.segments.size()) {
    return make_error(ErrorCode::invalid_argument, "segment " + std::to_string(segment) + " does not exist");
  }
  if (topology.vertex_count != impl.counts.vertex_count ||
      topology.connectivity.input_vertex_count != impl.counts.vertex_count) {
    return make_error(ErrorCode::invalid_argument, "topology is not this asset's");
  }
  const SegmentInfo& info = impl.segments[segment];
  GeometryLimits limits;
  limits.max_frames = impl.limits.max_frames_per_segment;
  limits.max_bases = impl.limits.max_bases;
  limits.max_decoded_bytes = impl.limits.max_decoded_segment_bytes;
  std::string what = "segment " + std::to_string(segment) + ": ";
  const std::span<const uint8_t> bytes = impl.chunk(impl.geometry[segment]);
  const geometry::VertexPredictionPlan* plan = topology.prediction_plan.get();
  if (plan && plan->row_count != topology.connectivity.input_vertex_count)
    return make_error(ErrorCode::invalid_argument, "topology's prediction plan does not follow its connectivity");
  auto decoded = plan ? decode_geometry(bytes, *plan, limits) : decode_geometry(bytes, topology.connectivity, limits);
  if (!decoded) return make_error(decoded.error().code, what + decoded.error().message);
  const DecodedSegment& s = *decoded;
  if (s.vertex_count != impl.counts.vertex_count || s.frame_count != info.frame_count ||
      s.basis_count != info.basis_count) {
    return corrupt(what + "decoded shape differs from the clip table");
  }
  if (s.coefficients.size() != size_t(s.vertex_count) * s.basis_count ||
      s.basis.size() != size_t(s.basis_count) * 3 * s.frame_count || s.mean.size() != size_t(3) * s.frame_count) {
    return make_error(ErrorCode::internal, what + "geometry decoder returned arrays of the wrong size");
  }
  return decoded;
}

namespace {

// The segment's arrays have the sizes its counts imply (DecodedSegment is a plain struct that a
// caller may have filled in).
Result<void> check_segment_arrays(const DecodedSegment& segment) {
  const size_t K = segment.basis_count, F = segment.frame_count;
  if (segment.coefficients.size() != size_t(segment.vertex_count) * K || segment.basis.size() != K * 3 * F ||
      segment.mean.size() != 3 * F) {
    return make_error(ErrorCode::invalid_argument, "segment arrays do not match its counts");
  }
  return {};
}

}  // namespace

Result<void> reconstruct_vertex_positions(const DecodedSegment& segment, uint32_t frame, std::span<float> positions) {
  if (frame >= segment.frame_count) return make_error(ErrorCode::invalid_argument, "frame outside the segment");
  if (positions.size() != size_t(segment.vertex_count) * 3) {
    return make_error(ErrorCode::invalid_argument, "positions must hold 3 floats per vertex");
  }
  CODDYAC_TRY(check_segment_arrays(segment));
  segment.reconstruct_frame(frame, positions);
  return {};
}

Result<void> reconstruct_source_frames(const Topology& topology, const DecodedSegment& segment, uint32_t first,
                                       uint32_t count, std::span<float> positions) {
  const size_t source_floats = size_t(topology.source_vertex_count()) * 3;
  if (positions.size() != size_t(count) * source_floats) {
    return make_error(ErrorCode::invalid_argument, "positions must hold 3 floats per source vertex and frame");
  }
  if (segment.vertex_count != topology.vertex_count) return make_error(ErrorCode::invalid_argument, "segment is not the topology's");
  if (uint64_t(first) + count > segment.frame_count) return make_error(ErrorCode::invalid_argument, "frames outside the segment");
  CODDYAC_TRY(check_segment_arrays(segment));
  const size_t welded_floats = size_t(segment.vertex_count) * 3;
  std::vector<float> welded(size_t(count) * welded_floats);
  if (!segment.reconstruct_frames(first, count, welded)) {
    return make_error(ErrorCode::internal, "batched reconstruction refused a checked segment");
  }
  std::vector<uint32_t> source_vertex(topology.source_vertex_count());
  for (uint32_t s = 0; s < source_vertex.size(); ++s) source_vertex[s] = topology.render_to_vertex[topology.source_to_render[s]];
  for (uint32_t f = 0; f < count; ++f) {
    const float* from = welded.data() + f * welded_floats;
    float* to = positions.data() + f * source_floats;
    for (uint32_t s = 0; s < source_vertex.size(); ++s) {
      for (int a = 0; a < 3; ++a) to[size_t(s) * 3 + a] = from[size_t(source_vertex[s]) * 3 + a];
    }
  }
  return {};
}

Result<void> reconstruct_source_positions(const Topology& topology, const DecodedSegment& segment, uint32_t frame,
                                          std::span<float> positions) {
  return reconstruct_source_frames(topology, segment, frame, 1, positions);
}

}  // namespace coddyac
