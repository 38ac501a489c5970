// The node hierarchy of a glTF: checked to be a forest (every child index valid, at most one
// parent, no cycles), the rest pose of every node, and the composition of world matrices.
#pragma once

#include <coddyac/result.h>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <tiny_gltf.h>

#include <string>
#include <vector>

namespace coddyac::cooker::gltf_detail {

// The local transform of one node: its matrix, or translation * rotation * scale.
struct NodePose {
  bool has_matrix = false;
  glm::dmat4 matrix{1.0};
  glm::dvec3 translation{0.0};
  glm::dquat rotation{1.0, 0.0, 0.0, 0.0};  // (w, x, y, z)
  glm::dvec3 scale{1.0};
  std::vector<double> weights;  // the node's morph weights (empty: the mesh's defaults)

  glm::dmat4 local_matrix() const;
};

struct SceneGraph {
  std::vector<int> parent;          // per node, -1 for a root
  std::vector<int> parents_first;   // every node, each after its parent
  std::vector<int> scene_order;     // the scene's nodes depth first, children in array order
  std::vector<NodePose> rest;       // per node, as the file gives it
};

// `scene` < 0: the default scene, else scene 0; a file without scenes uses every root node.
Result<SceneGraph> build_scene_graph(const tinygltf::Model& model, int scene, std::vector<std::string>& warnings);

// world[n] = world[parent] * local(n) for every node, in parents_first order.
void compose_world_matrices(const SceneGraph& graph, const std::vector<NodePose>& poses, std::vector<glm::dmat4>& world);

}  // namespace coddyac::cooker::gltf_detail
