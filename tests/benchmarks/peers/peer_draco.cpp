// Draco, the way a game would use it for an animation it has no special codec for: every frame
// is a static mesh compressed on its own with Edgebreaker (connectivity included in every frame).
//
// Draco reorders vertices (Edgebreaker traversal, non-manifold vertices split), so to measure the
// error each frame is also coded with the vertex index as an extra lossless attribute (not
// counted, not timed); see run_draco.
#include "peers.h"

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <memory>

namespace coddyac::bench {

namespace {

struct DracoMesh {
  draco::Mesh mesh;
  draco::PointAttribute* positions = nullptr;
  int position_id = -1;
};

// One point per source vertex, faces as the source's; optionally the source index as an attribute.
std::unique_ptr<DracoMesh> make_mesh(const BenchInput& input, bool with_ids) {
  auto out = std::make_unique<DracoMesh>();
  const uint32_t V = input.vertex_count;
  out->mesh.set_num_points(V);
  draco::GeometryAttribute position;
  position.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, sizeof(float) * 3, 0);
  out->position_id = out->mesh.AddAttribute(position, true, V);
  out->positions = out->mesh.attribute(out->position_id);
  if (with_ids) {
    draco::GeometryAttribute id;
    id.Init(draco::GeometryAttribute::GENERIC, nullptr, 1, draco::DT_UINT32, false, sizeof(uint32_t), 0);
    int id_attribute = out->mesh.AddAttribute(id, true, V);
    for (uint32_t v = 0; v < V; ++v) out->mesh.attribute(id_attribute)->SetAttributeValue(draco::AttributeValueIndex(v), &v);
  }
  for (size_t t = 0; t + 2 < input.triangles.size(); t += 3) {
    out->mesh.AddFace(draco::Mesh::Face{draco::PointIndex(input.triangles[t]), draco::PointIndex(input.triangles[t + 1]),
                                        draco::PointIndex(input.triangles[t + 2])});
  }
  return out;
}

void set_frame(DracoMesh& mesh, const BenchInput& input, uint32_t frame) {
  const float* p = input.positions.data() + size_t(frame) * input.vertex_count * 3;
  for (uint32_t v = 0; v < input.vertex_count; ++v) {
    mesh.positions->SetAttributeValue(draco::AttributeValueIndex(v), p + size_t(v) * 3);
  }
}

// Quantization of positions and Edgebreaker, at the given speeds (0: best compression).
void configure(draco::Encoder& encoder, const DracoSettings& settings) {
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, settings.quantization_bits);
  encoder.SetSpeedOptions(settings.encoding_speed, settings.decoding_speed);
  encoder.SetEncodingMethod(draco::MESH_EDGEBREAKER_ENCODING);
}

Result<std::unique_ptr<draco::Mesh>> decode(const std::vector<char>& bytes) {
  draco::DecoderBuffer buffer;
  buffer.Init(bytes.data(), bytes.size());
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok()) return make_error(ErrorCode::corrupt, std::string("draco decode: ") + decoded.status().error_msg());
  return std::move(decoded).value();
}

Result<std::vector<char>> encode(const draco::Mesh& mesh, const DracoSettings& settings) {
  draco::Encoder encoder;
  configure(encoder, settings);
  draco::EncoderBuffer buffer;
  draco::Status status = encoder.EncodeMeshToBuffer(mesh, &buffer);
  if (!status.ok()) return make_error(ErrorCode::internal, std::string("draco encode: ") + status.error_msg());
  return std::move(*buffer.buffer());
}

// The decoded points' positions, in decoded order.
std::vector<std::array<float, 3>> decoded_points(const draco::Mesh& mesh) {
  const draco::PointAttribute* positions = mesh.GetNamedAttribute(draco::GeometryAttribute::POSITION);
  std::vector<std::array<float, 3>> out(positions ? mesh.num_points() : 0);
  for (uint32_t p = 0; p < out.size(); ++p) positions->GetMappedValue(draco::PointIndex(p), out[p].data());
  return out;
}

}  // namespace

Result<CodecRun> run_draco(const BenchInput& input, const DracoSettings& settings) {
  const uint32_t V = input.vertex_count, F = input.frame_count;
  CodecRun run;
  run.codec = "draco";
  run.settings = "qp=" + std::to_string(settings.quantization_bits) + " speed=" + std::to_string(settings.encoding_speed) +
                 "/" + std::to_string(settings.decoding_speed);

  // Encode: every frame on its own.
  std::vector<std::vector<char>> frames(F);
  auto mesh = make_mesh(input, false);
  {
    Stopwatch watch;
    for (uint32_t f = 0; f < F; ++f) {
      set_frame(*mesh, input, f);
      auto bytes = encode(mesh->mesh, settings);
      if (!bytes) return bytes.error();
      frames[f] = std::move(bytes.value());
    }
    run.encode_seconds = watch.seconds();
  }
  for (const auto& frame : frames) run.bytes += frame.size();

  // The connectivity share: a frame whose vertices all sit at one point costs (almost) only its
  // connectivity and headers.
  {
    const float origin[3] = {0, 0, 0};
    for (uint32_t v = 0; v < V; ++v) mesh->positions->SetAttributeValue(draco::AttributeValueIndex(v), origin);
    auto bytes = encode(mesh->mesh, settings);
    if (bytes) run.connectivity_bytes = uint64_t(bytes->size()) * F;
  }

  // Decode every frame to its positions (in Draco's vertex order, with its own index buffer:
  // what a renderer would draw).
  {
    std::vector<float> positions;
    Stopwatch watch;
    for (uint32_t f = 0; f < F; ++f) {
      auto decoded = decode(frames[f]);
      if (!decoded) return decoded.error();
      const draco::PointAttribute* attribute = (*decoded)->GetNamedAttribute(draco::GeometryAttribute::POSITION);
      if (!attribute) return make_error(ErrorCode::corrupt, "draco: a decoded frame has no positions");
      positions.resize(size_t((*decoded)->num_points()) * 3);
      for (uint32_t p = 0; p < (*decoded)->num_points(); ++p) {
        attribute->GetMappedValue(draco::PointIndex(p), &positions[size_t(p) * 3]);
      }
    }
    run.decode_seconds = watch.seconds();
  }

  // The error (not timed): each frame again with each point's coded vertex index as a lossless
  // attribute, which tells which decoded point is which vertex. Quantization does not depend on
  // the extra attribute; checked: the decoded points must be the same (as a set) as the counted
  // stream's.
  std::vector<float> decoded(size_t(F) * V * 3, 0.0f);
  std::vector<uint8_t> seen(V, 0);
  auto with_ids = make_mesh(input, true);
  for (uint32_t f = 0; f < F; ++f) {
    set_frame(*with_ids, input, f);
    auto bytes = encode(with_ids->mesh, settings);
    if (!bytes) return bytes.error();
    auto mapped = decode(*bytes);
    auto counted = decode(frames[f]);
    if (!mapped) return mapped.error();
    if (!counted) return counted.error();
    const draco::PointAttribute* ids = (*mapped)->GetNamedAttribute(draco::GeometryAttribute::GENERIC);
    if (!ids) return make_error(ErrorCode::internal, "draco: the id attribute did not survive");
    std::vector<std::array<float, 3>> mapped_points = decoded_points(**mapped), counted_points = decoded_points(**counted);
    float* out = decoded.data() + size_t(f) * V * 3;
    for (uint32_t p = 0; p < mapped_points.size(); ++p) {
      uint32_t id = 0;
      ids->GetMappedValue(draco::PointIndex(p), &id);
      if (id >= V) return make_error(ErrorCode::internal, "draco: decoded id out of range");
      std::memcpy(out + size_t(id) * 3, mapped_points[p].data(), 3 * sizeof(float));
      seen[id] = 1;
    }
    std::sort(mapped_points.begin(), mapped_points.end());
    std::sort(counted_points.begin(), counted_points.end());
    if (mapped_points != counted_points) {
      return make_error(ErrorCode::internal, "draco: frame " + std::to_string(f) +
                                                 " decodes to other positions with the id attribute; cannot measure");
    }
  }
  uint32_t lost = uint32_t(std::count(seen.begin(), seen.end(), uint8_t(0)));

  ErrorMeasure error = measure_error(input, decoded);
  run.kg_error_percent = error.kg_error_percent;
  run.max_error = error.max_error;
  run.note = "every frame on its own, connectivity in each; error measured through a second, uncounted stream with "
             "vertex ids";
  if (lost) run.note += "; " + std::to_string(lost) + " vertices in no triangle are dropped by Draco (counted as decoded at 0,0,0)";
  return run;
}

}  // namespace coddyac::bench
