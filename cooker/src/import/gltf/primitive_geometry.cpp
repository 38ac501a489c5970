#include "import/gltf/primitive_geometry.h"

#include "import/gltf/accessor_reader.h"

#include <cmath>
#include <map>

namespace coddyac::cooker::gltf_detail {
namespace {

const char* mode_name(int mode) {
  switch (mode) {
    case TINYGLTF_MODE_POINTS: return "points";
    case TINYGLTF_MODE_LINE: return "lines";
    case TINYGLTF_MODE_LINE_LOOP: return "line loop";
    case TINYGLTF_MODE_LINE_STRIP: return "line strip";
    default: return "?";
  }
}

int attribute(const std::map<std::string, int>& attributes, const std::string& name) {
  auto it = attributes.find(name);
  return it == attributes.end() ? -1 : it->second;
}

Result<void> check_finite(const std::vector<double>& values, const std::string& what) {
  for (size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      return make_error(ErrorCode::corrupt, what + ": value " + std::to_string(i / 3) + " is not finite");
    }
  }
  return {};
}

// Triangle lists from the primitive's indices: strips and fans unrolled as the spec's formulas
// say (orientation kept), dropping the degenerate triangles strips use to restart.
Result<std::vector<uint32_t>> primitive_triangles(const tinygltf::Model& model, const tinygltf::Primitive& primitive,
                                                  uint32_t vertex_count, const std::string& label) {
  std::vector<uint32_t> indices;
  if (primitive.indices >= 0) {
    auto read = read_accessor(model, primitive.indices, TINYGLTF_TYPE_SCALAR, ComponentRule::unsigned_integer, "indices of " + label);
    if (!read) return read.error();
    indices.resize(read->count);
    for (uint32_t i = 0; i < read->count; ++i) {
      const double index = read->values[i];
      if (index >= double(vertex_count)) {
        return make_error(ErrorCode::corrupt, label + ": index " + std::to_string(uint64_t(index)) + " at position " +
                                                  std::to_string(i) + " is out of range (" + std::to_string(vertex_count) +
                                                  " vertices)");
      }
      indices[i] = uint32_t(index);
    }
  } else {
    indices.resize(vertex_count);
    for (uint32_t i = 0; i < vertex_count; ++i) indices[i] = i;
  }
  std::vector<uint32_t> triangles;
  const size_t n = indices.size();
  auto emit = [&](uint32_t a, uint32_t b, uint32_t c, bool drop_degenerate) {
    if (drop_degenerate && (a == b || b == c || a == c)) return;
    triangles.insert(triangles.end(), {a, b, c});
  };
  switch (primitive.mode) {
    case TINYGLTF_MODE_TRIANGLES:
      if (n % 3 != 0) return make_error(ErrorCode::corrupt, label + ": " + std::to_string(n) + " indices is not a multiple of 3");
      triangles = std::move(indices);
      break;
    case TINYGLTF_MODE_TRIANGLE_STRIP:
      for (size_t i = 0; i + 2 < n; ++i) {
        const size_t odd = i % 2;
        emit(indices[i], indices[i + 1 + odd], indices[i + 2 - odd], true);
      }
      break;
    case TINYGLTF_MODE_TRIANGLE_FAN:
      for (size_t i = 0; i + 2 < n; ++i) emit(indices[i + 1], indices[i + 2], indices[0], true);
      break;
    default: return make_error(ErrorCode::corrupt, label + ": unknown primitive mode " + std::to_string(primitive.mode));
  }
  return triangles;
}

// Joints and weights of every JOINTS_n/WEIGHTS_n pair, normalised per vertex.
Result<void> read_skin_influences(const tinygltf::Model& model, const tinygltf::Primitive& primitive, size_t joint_count,
                                  const std::string& label, PrimitiveGeometry& geometry, std::vector<std::string>& warnings) {
  const uint32_t vertex_count = geometry.vertex_count;
  std::vector<AccessorValues> joint_sets, weight_sets;
  for (int set = 0;; ++set) {
    const int joints = attribute(primitive.attributes, "JOINTS_" + std::to_string(set));
    const int weights = attribute(primitive.attributes, "WEIGHTS_" + std::to_string(set));
    if (joints < 0 && weights < 0) break;
    if (joints < 0 || weights < 0) {
      return make_error(ErrorCode::corrupt, label + ": JOINTS_" + std::to_string(set) + " and WEIGHTS_" + std::to_string(set) +
                                                " must come together");
    }
    const std::string set_name = std::to_string(set) + " of " + label;
    auto j = read_accessor(model, joints, TINYGLTF_TYPE_VEC4, ComponentRule::unsigned_integer, "JOINTS_" + set_name);
    if (!j) return j.error();
    auto w = read_accessor(model, weights, TINYGLTF_TYPE_VEC4, ComponentRule::any, "WEIGHTS_" + set_name);
    if (!w) return w.error();
    if (j->count != vertex_count || w->count != vertex_count) {
      return make_error(ErrorCode::corrupt, label + ": skin set " + std::to_string(set) + " has " + std::to_string(j->count) +
                                                " joints and " + std::to_string(w->count) + " weights for " +
                                                std::to_string(vertex_count) + " vertices");
    }
    joint_sets.push_back(std::move(j.value()));
    weight_sets.push_back(std::move(w.value()));
  }
  if (joint_sets.empty()) {
    warnings.push_back(label + " is on a skinned node but has no JOINTS_0/WEIGHTS_0: treated as rigid");
    return {};
  }
  geometry.influence_begin.reserve(size_t(vertex_count) + 1);
  uint32_t unweighted = 0;
  for (uint32_t v = 0; v < vertex_count; ++v) {
    geometry.influence_begin.push_back(uint32_t(geometry.influence_joint.size()));
    double total = 0;
    for (size_t set = 0; set < joint_sets.size(); ++set) {
      for (int c = 0; c < 4; ++c) {
        const double weight = weight_sets[set].element(v)[c];
        const double joint = joint_sets[set].element(v)[c];
        if (!std::isfinite(weight) || weight < 0) {
          return make_error(ErrorCode::corrupt, label + ": vertex " + std::to_string(v) + " has a negative or non-finite weight");
        }
        if (weight == 0) continue;
        if (joint >= double(joint_count)) {
          return make_error(ErrorCode::corrupt, label + ": vertex " + std::to_string(v) + " uses joint " +
                                                    std::to_string(uint64_t(joint)) + " of a skin with " +
                                                    std::to_string(joint_count) + " joints");
        }
        geometry.influence_joint.push_back(uint32_t(joint));
        geometry.influence_weight.push_back(weight);
        total += weight;
      }
    }
    if (total > 0) {
      for (size_t i = geometry.influence_begin.back(); i < geometry.influence_weight.size(); ++i) geometry.influence_weight[i] /= total;
    } else {
      ++unweighted;
    }
  }
  geometry.influence_begin.push_back(uint32_t(geometry.influence_joint.size()));
  if (unweighted > 0) {
    warnings.push_back(label + ": " + std::to_string(unweighted) + " vertices have no skin weight and stay at their bind position");
  }
  return {};
}

}  // namespace

Result<SceneGeometry> extract_scene_geometry(const tinygltf::Model& model, const SceneGraph& graph,
                                             std::vector<std::string>& warnings) {
  SceneGeometry scene;
  bool any_texcoords = false;
  std::vector<std::vector<double>> texcoords_per_primitive;  // empty where absent
  std::string first_without_texcoords;  // warned about when other primitives have them
  // A node whose world matrix mirrors (negative determinant) turns its triangles clockwise
  // (glTF 2.0, 3.7.4): baked into scene space, their corners are swapped back to
  // counter-clockwise. From the rest pose; skinned instances, placed by their joints rather than
  // their node, keep the file's winding.
  std::vector<glm::dmat4> rest_world;
  compose_world_matrices(graph, graph.rest, rest_world);

  for (int node_index : graph.scene_order) {
    const tinygltf::Node& node = model.nodes[size_t(node_index)];
    if (node.mesh < 0) continue;
    if (size_t(node.mesh) >= model.meshes.size()) {
      return make_error(ErrorCode::corrupt, "node " + std::to_string(node_index) + " names mesh " + std::to_string(node.mesh) +
                                                ", which does not exist");
    }
    const tinygltf::Mesh& mesh = model.meshes[size_t(node.mesh)];
    MeshInstance instance;
    instance.node = node_index;
    instance.mesh = node.mesh;
    if (node.skin >= 0) {
      if (size_t(node.skin) >= model.skins.size()) {
        return make_error(ErrorCode::corrupt, "node " + std::to_string(node_index) + " names skin " + std::to_string(node.skin) +
                                                  ", which does not exist");
      }
      instance.skin = node.skin;
    }
    const size_t joint_count = instance.skin >= 0 ? model.skins[size_t(instance.skin)].joints.size() : 0;
    instance.target_count = mesh.primitives.empty() ? 0 : uint32_t(mesh.primitives.front().targets.size());

    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      const tinygltf::Primitive& primitive = mesh.primitives[p];
      const std::string label = "mesh " + std::to_string(node.mesh) + " primitive " + std::to_string(p);
      if (primitive.targets.size() != instance.target_count) {
        return make_error(ErrorCode::corrupt, label + " has " + std::to_string(primitive.targets.size()) +
                                                  " morph targets, the mesh's first primitive " + std::to_string(instance.target_count));
      }
      if (primitive.mode >= TINYGLTF_MODE_POINTS && primitive.mode <= TINYGLTF_MODE_LINE_STRIP) {
        warnings.push_back(label + " (" + mode_name(primitive.mode) + ") skipped: only triangles are imported");
        continue;
      }
      const int position_accessor = attribute(primitive.attributes, "POSITION");
      if (position_accessor < 0) {
        warnings.push_back(label + " has no POSITION: skipped");
        continue;
      }
      PrimitiveGeometry geometry;
      auto positions = read_accessor(model, position_accessor, TINYGLTF_TYPE_VEC3, ComponentRule::any, "POSITION of " + label);
      if (!positions) return positions.error();
      CODDYAC_TRY(check_finite(positions->values, "POSITION of " + label));
      geometry.vertex_count = positions->count;
      geometry.first_vertex = scene.vertex_count;
      if (uint64_t(scene.vertex_count) + geometry.vertex_count > kMaxSceneVertices) {
        return make_error(ErrorCode::limit_exceeded, "the scene has more than " + std::to_string(kMaxSceneVertices) + " vertices");
      }
      geometry.positions = std::move(positions->values);

      for (size_t t = 0; t < primitive.targets.size(); ++t) {
        const int delta_accessor = attribute(primitive.targets[t], "POSITION");
        std::vector<double> deltas;
        if (delta_accessor >= 0) {
          const std::string what = "POSITION of morph target " + std::to_string(t) + " of " + label;
          auto read = read_accessor(model, delta_accessor, TINYGLTF_TYPE_VEC3, ComponentRule::any, what);
          if (!read) return read.error();
          if (read->count != geometry.vertex_count) {
            return make_error(ErrorCode::corrupt, what + ": " + std::to_string(read->count) + " deltas for " +
                                                      std::to_string(geometry.vertex_count) + " vertices");
          }
          CODDYAC_TRY(check_finite(read->values, what));
          deltas = std::move(read->values);
        }
        geometry.target_deltas.push_back(std::move(deltas));
      }

      if (instance.skin >= 0) CODDYAC_TRY(read_skin_influences(model, primitive, joint_count, label, geometry, warnings));

      auto triangles = primitive_triangles(model, primitive, geometry.vertex_count, label);
      if (!triangles) return triangles.error();
      if (primitive.material < -1 || (primitive.material >= 0 && size_t(primitive.material) >= model.materials.size())) {
        return make_error(ErrorCode::corrupt, label + " names material " + std::to_string(primitive.material) + ", which does not exist");
      }
      const bool mirrored = instance.skin < 0 && glm::determinant(glm::dmat3(rest_world[size_t(node_index)])) < 0.0;
      for (size_t i = 0; i + 2 < triangles->size(); i += 3) {
        const uint32_t* corner = &(*triangles)[i];
        scene.triangles.insert(scene.triangles.end(), {corner[0] + geometry.first_vertex,
                                                       corner[mirrored ? 2 : 1] + geometry.first_vertex,
                                                       corner[mirrored ? 1 : 2] + geometry.first_vertex});
      }
      scene.triangle_material.insert(scene.triangle_material.end(), triangles->size() / 3, primitive.material);

      std::vector<double> uv;
      const int texcoord_accessor = attribute(primitive.attributes, "TEXCOORD_0");
      if (texcoord_accessor >= 0) {
        auto read = read_accessor(model, texcoord_accessor, TINYGLTF_TYPE_VEC2, ComponentRule::any, "TEXCOORD_0 of " + label);
        if (!read) return read.error();
        if (read->count != geometry.vertex_count) {
          return make_error(ErrorCode::corrupt, label + ": TEXCOORD_0 has " + std::to_string(read->count) + " elements for " +
                                                    std::to_string(geometry.vertex_count) + " vertices");
        }
        CODDYAC_TRY(check_finite(read->values, "TEXCOORD_0 of " + label));
        uv = std::move(read->values);
        any_texcoords = true;
      } else if (first_without_texcoords.empty()) {
        first_without_texcoords = label;
      }
      texcoords_per_primitive.push_back(std::move(uv));

      scene.vertex_count += geometry.vertex_count;
      instance.primitives.push_back(std::move(geometry));
    }

    const std::vector<double>& defaults = !node.weights.empty() ? node.weights : mesh.weights;
    if (!defaults.empty() && defaults.size() != instance.target_count) {
      return make_error(ErrorCode::corrupt, "node " + std::to_string(node_index) + ": " + std::to_string(defaults.size()) +
                                                " default morph weights for " + std::to_string(instance.target_count) + " targets");
    }
    for (double w : mesh.weights) {
      if (!std::isfinite(w)) return make_error(ErrorCode::corrupt, "mesh " + std::to_string(node.mesh) + ": weights are not finite");
    }
    instance.default_weights = defaults.empty() ? std::vector<double>(instance.target_count, 0.0) : defaults;
    if (!instance.primitives.empty()) scene.instances.push_back(std::move(instance));
  }

  if (any_texcoords) {
    scene.texcoords.reserve(size_t(scene.vertex_count) * 2);
    size_t next = 0;
    for (const MeshInstance& instance : scene.instances) {
      for (const PrimitiveGeometry& geometry : instance.primitives) {
        const std::vector<double>& uv = texcoords_per_primitive[next++];
        for (uint32_t v = 0; v < geometry.vertex_count * 2; ++v) scene.texcoords.push_back(uv.empty() ? 0.0f : float(uv[v]));
      }
    }
    if (!first_without_texcoords.empty()) {
      warnings.push_back(first_without_texcoords + " (and maybe others) has no TEXCOORD_0: texture coordinates (0, 0)");
    }
  }
  return scene;
}

}  // namespace coddyac::cooker::gltf_detail
