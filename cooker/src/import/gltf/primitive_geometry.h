// The static part of a glTF scene: every mesh instance's primitives, read and checked once,
// concatenated in the documented vertex order (scene nodes depth first, children in array order;
// each primitive's vertices in accessor order). Strips and fans become triangle lists with their
// orientation kept; points and lines are skipped with a warning.
#pragma once

#include "import/gltf/scene_graph.h"

#include <coddyac/result.h>

#include <tiny_gltf.h>

#include <cstdint>
#include <string>
#include <vector>

namespace coddyac::cooker::gltf_detail {

struct PrimitiveGeometry {
  uint32_t first_vertex = 0;  // in the output's vertex order
  uint32_t vertex_count = 0;
  std::vector<double> positions;                   // vertex_count x 3, bind/rest positions
  std::vector<std::vector<double>> target_deltas;  // per morph target: empty or vertex_count x 3
  // Skin influences, when the instance is skinned: vertex v uses entries
  // [influence_begin[v], influence_begin[v + 1]) of influence_joint (an index into skin.joints)
  // and influence_weight (normalised to sum 1; a vertex with no weight keeps no influence).
  std::vector<uint32_t> influence_begin;
  std::vector<uint32_t> influence_joint;
  std::vector<double> influence_weight;
};

struct MeshInstance {
  int node = -1;
  int mesh = -1;
  int skin = -1;  // -1: rigid, moved by the node's world matrix
  uint32_t target_count = 0;
  std::vector<double> default_weights;  // target_count, from the node or else the mesh
  std::vector<PrimitiveGeometry> primitives;
};

struct SceneGeometry {
  std::vector<MeshInstance> instances;
  uint32_t vertex_count = 0;
  std::vector<uint32_t> triangles;
  std::vector<int32_t> triangle_material;  // glTF material index per triangle, -1 for the default
  std::vector<float> texcoords;            // vertex_count x 2 when any primitive has TEXCOORD_0
};

// The most vertices of all instances together: what a .cmp reader accepts (AssetLimits).
inline constexpr uint64_t kMaxSceneVertices = uint64_t(1) << 24;

Result<SceneGeometry> extract_scene_geometry(const tinygltf::Model& model, const SceneGraph& graph,
                                             std::vector<std::string>& warnings);

}  // namespace coddyac::cooker::gltf_detail
