#include <coddyac/cooker/mesh_preparation.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <unordered_map>

namespace coddyac::cooker {

namespace {

// Bits of a float with -0 folded onto +0, so that equal values compare and hash equal.
uint32_t float_key(float value) { return value == 0.0f ? 0u : std::bit_cast<uint32_t>(value); }

uint64_t mix(uint64_t h, uint64_t value) {
  h ^= value + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
  h *= 0xFF51AFD7ED558CCDull;
  return h ^ (h >> 29);
}

}  // namespace

Result<PreparedMesh> prepare_mesh(const SourceAnimation& a) {
  const uint32_t S = a.vertex_count;
  const uint32_t F = a.total_frames();
  if (S == 0) return make_error(ErrorCode::invalid_argument, "the animation has no vertices");
  if (F == 0) return make_error(ErrorCode::invalid_argument, "the animation has no frames");
  if (a.positions.size() != size_t(F) * S * 3) {
    return make_error(ErrorCode::invalid_argument, "positions hold " + std::to_string(a.positions.size()) +
                                                       " floats, expected frames x vertices x 3 = " +
                                                       std::to_string(size_t(F) * S * 3));
  }
  if (a.triangles.size() % 3 != 0) return make_error(ErrorCode::invalid_argument, "triangle list is not a multiple of 3");
  for (uint32_t index : a.triangles) {
    if (index >= S) return make_error(ErrorCode::invalid_argument, "triangle index " + std::to_string(index) + " out of range");
  }
  for (size_t i = 0; i < a.positions.size(); ++i) {
    if (!std::isfinite(a.positions[i])) {
      size_t frame = i / (size_t(S) * 3), vertex = i / 3 % S;
      return make_error(ErrorCode::invalid_argument, "frame " + std::to_string(frame) + ", vertex " +
                                                         std::to_string(vertex) + ": position is not finite");
    }
  }
  const bool has_texcoords = !a.texcoords.empty();
  if (has_texcoords && a.texcoords.size() != size_t(S) * 2) {
    return make_error(ErrorCode::invalid_argument, "texcoords must hold 2 floats per vertex");
  }
  for (float t : a.texcoords) {
    if (!std::isfinite(t)) return make_error(ErrorCode::invalid_argument, "texture coordinate is not finite");
  }

  // Position trajectories: hash each, then confirm equality exactly within a hash bucket.
  std::vector<uint64_t> trajectory_hash(S, 0x243F6A8885A308D3ull);
  for (uint32_t f = 0; f < F; ++f) {
    const float* p = a.frame_positions(f);
    for (uint32_t s = 0; s < S; ++s) {
      uint64_t h = trajectory_hash[s];
      for (int k = 0; k < 3; ++k) h = mix(h, float_key(p[size_t(s) * 3 + k]));
      trajectory_hash[s] = h;
    }
  }
  auto same_trajectory = [&](uint32_t s, uint32_t t) {
    for (uint32_t f = 0; f < F; ++f) {
      const float* p = a.frame_positions(f);
      for (int k = 0; k < 3; ++k) {
        if (float_key(p[size_t(s) * 3 + k]) != float_key(p[size_t(t) * 3 + k])) return false;
      }
    }
    return true;
  };
  // position_group[s]: the first source vertex with s's trajectory.
  std::vector<uint32_t> position_group(S);
  {
    std::unordered_map<uint64_t, std::vector<uint32_t>> buckets;
    buckets.reserve(S);
    for (uint32_t s = 0; s < S; ++s) {
      std::vector<uint32_t>& bucket = buckets[trajectory_hash[s]];
      position_group[s] = s;
      for (uint32_t candidate : bucket) {
        if (same_trajectory(s, candidate)) {
          position_group[s] = candidate;
          break;
        }
      }
      if (position_group[s] == s) bucket.push_back(s);
    }
  }

  PreparedMesh mesh;
  // Render vertices: (position group, texture coordinate), numbered in source order.
  mesh.source_to_render.resize(S);
  {
    std::unordered_map<uint64_t, std::vector<uint32_t>> buckets;  // key hash -> render ids
    buckets.reserve(S);
    for (uint32_t s = 0; s < S; ++s) {
      uint32_t u = has_texcoords ? float_key(a.texcoords[size_t(s) * 2]) : 0;
      uint32_t v = has_texcoords ? float_key(a.texcoords[size_t(s) * 2 + 1]) : 0;
      uint64_t key = mix(mix(position_group[s], u), v);
      std::vector<uint32_t>& bucket = buckets[key];
      uint32_t found = ~0u;
      for (uint32_t r : bucket) {
        uint32_t t = mesh.render_source[r];
        if (position_group[t] == position_group[s] &&
            (!has_texcoords || (float_key(a.texcoords[size_t(t) * 2]) == u && float_key(a.texcoords[size_t(t) * 2 + 1]) == v))) {
          found = r;
          break;
        }
      }
      if (found == ~0u) {
        found = uint32_t(mesh.render_source.size());
        mesh.render_source.push_back(s);
        bucket.push_back(found);
      }
      mesh.source_to_render[s] = found;
    }
  }
  // Welded vertices: position groups, numbered in render order.
  {
    std::unordered_map<uint32_t, uint32_t> vertex_of_group;
    vertex_of_group.reserve(mesh.render_source.size());
    for (uint32_t source : mesh.render_source) {
      auto [it, inserted] = vertex_of_group.try_emplace(position_group[source], uint32_t(mesh.vertex_source.size()));
      if (inserted) mesh.vertex_source.push_back(source);
      mesh.render_to_vertex.push_back(it->second);
    }
    mesh.vertex_count = uint32_t(mesh.vertex_source.size());
  }
  if (has_texcoords) {
    mesh.texcoords.resize(mesh.render_source.size() * 2);
    for (size_t r = 0; r < mesh.render_source.size(); ++r) {
      mesh.texcoords[r * 2] = a.texcoords[size_t(mesh.render_source[r]) * 2];
      mesh.texcoords[r * 2 + 1] = a.texcoords[size_t(mesh.render_source[r]) * 2 + 1];
    }
  }
  mesh.render_triangles.resize(a.triangles.size());
  mesh.triangles.resize(a.triangles.size());
  for (size_t i = 0; i < a.triangles.size(); ++i) {
    mesh.render_triangles[i] = mesh.source_to_render[a.triangles[i]];
    mesh.triangles[i] = mesh.render_to_vertex[mesh.render_triangles[i]];
  }
  return mesh;
}

std::vector<float> welded_frames(const SourceAnimation& animation, const PreparedMesh& mesh, uint32_t first_frame,
                                 uint32_t frame_count) {
  const uint32_t V = mesh.vertex_count;
  std::vector<float> out(size_t(frame_count) * V * 3);
  for (uint32_t f = 0; f < frame_count; ++f) {
    const float* p = animation.frame_positions(first_frame + f);
    float* o = out.data() + size_t(f) * V * 3;
    for (uint32_t v = 0; v < V; ++v) std::memcpy(o + size_t(v) * 3, p + size_t(mesh.vertex_source[v]) * 3, 3 * sizeof(float));
  }
  return out;
}

}  // namespace coddyac::cooker
