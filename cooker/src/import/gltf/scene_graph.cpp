#include "import/gltf/scene_graph.h"

#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>

namespace coddyac::cooker::gltf_detail {
namespace {

bool all_finite(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

Result<NodePose> rest_pose(const tinygltf::Node& node, size_t index) {
  const std::string label = "node " + std::to_string(index);
  NodePose pose;
  auto check = [&](const std::vector<double>& values, size_t size, const char* field) -> Result<void> {
    if (!values.empty() && values.size() != size) {
      return make_error(ErrorCode::corrupt, label + ": " + field + " has " + std::to_string(values.size()) + " numbers, not " +
                                                std::to_string(size));
    }
    if (!all_finite(values)) return make_error(ErrorCode::corrupt, label + ": " + field + " is not finite");
    return {};
  };
  CODDYAC_TRY(check(node.matrix, 16, "matrix"));
  CODDYAC_TRY(check(node.translation, 3, "translation"));
  CODDYAC_TRY(check(node.rotation, 4, "rotation"));
  CODDYAC_TRY(check(node.scale, 3, "scale"));
  if (!all_finite(node.weights)) return make_error(ErrorCode::corrupt, label + ": weights are not finite");
  if (!node.matrix.empty()) {
    pose.has_matrix = true;
    pose.matrix = glm::make_mat4(node.matrix.data());  // glTF matrices are column-major, like glm's
  }
  if (!node.translation.empty()) pose.translation = glm::dvec3(node.translation[0], node.translation[1], node.translation[2]);
  if (!node.rotation.empty()) {
    pose.rotation = glm::dquat(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    const double length = glm::length(pose.rotation);
    pose.rotation = length > 0 ? pose.rotation / length : glm::dquat(1.0, 0.0, 0.0, 0.0);
  }
  if (!node.scale.empty()) pose.scale = glm::dvec3(node.scale[0], node.scale[1], node.scale[2]);
  pose.weights = node.weights;
  return pose;
}

// Appends `root` and its descendants depth first (children in array order) to `out`.
void depth_first(const tinygltf::Model& model, int root, std::vector<int>& out) {
  std::vector<int> stack{root};
  while (!stack.empty()) {
    const int node = stack.back();
    stack.pop_back();
    out.push_back(node);
    const std::vector<int>& children = model.nodes[size_t(node)].children;
    for (auto it = children.rbegin(); it != children.rend(); ++it) stack.push_back(*it);
  }
}

}  // namespace

glm::dmat4 NodePose::local_matrix() const {
  if (has_matrix) return matrix;
  glm::dmat4 m = glm::mat4_cast(rotation);
  m[0] *= scale.x;
  m[1] *= scale.y;
  m[2] *= scale.z;
  m[3] = glm::dvec4(translation, 1.0);
  return m;
}

Result<SceneGraph> build_scene_graph(const tinygltf::Model& model, int scene, std::vector<std::string>& warnings) {
  const size_t node_count = model.nodes.size();
  SceneGraph graph;
  graph.parent.assign(node_count, -1);
  for (size_t n = 0; n < node_count; ++n) {
    for (int child : model.nodes[n].children) {
      if (child < 0 || size_t(child) >= node_count) {
        return make_error(ErrorCode::corrupt, "node " + std::to_string(n) + " has child " + std::to_string(child) + ", which does not exist");
      }
      if (graph.parent[size_t(child)] != -1 || size_t(child) == n) {
        return make_error(ErrorCode::corrupt, "node " + std::to_string(child) + " has more than one parent");
      }
      graph.parent[size_t(child)] = int(n);
    }
  }
  std::vector<int> roots;
  for (size_t n = 0; n < node_count; ++n) {
    if (graph.parent[n] == -1) roots.push_back(int(n));
  }
  for (int root : roots) depth_first(model, root, graph.parents_first);
  if (graph.parents_first.size() != node_count) {  // the nodes left over hang in a cycle
    return make_error(ErrorCode::corrupt, "the node hierarchy has a cycle");
  }

  std::vector<int> scene_roots;
  if (model.scenes.empty()) {
    warnings.push_back("the glTF has no scene: every root node is used");
    scene_roots = roots;
  } else {
    int chosen = scene >= 0 ? scene : (model.defaultScene >= 0 ? model.defaultScene : 0);
    if (size_t(chosen) >= model.scenes.size()) {
      return make_error(scene >= 0 ? ErrorCode::invalid_argument : ErrorCode::corrupt,
                        "scene " + std::to_string(chosen) + " does not exist (" + std::to_string(model.scenes.size()) + " scenes)");
    }
    scene_roots = model.scenes[size_t(chosen)].nodes;
  }
  std::vector<bool> in_scene(node_count, false);
  for (int root : scene_roots) {
    if (root < 0 || size_t(root) >= node_count) {
      return make_error(ErrorCode::corrupt, "the scene names node " + std::to_string(root) + ", which does not exist");
    }
    if (graph.parent[size_t(root)] != -1 || in_scene[size_t(root)]) {
      return make_error(ErrorCode::corrupt, "scene root node " + std::to_string(root) + " is not a root or is listed twice");
    }
    in_scene[size_t(root)] = true;
    depth_first(model, root, graph.scene_order);
  }

  graph.rest.reserve(node_count);
  for (size_t n = 0; n < node_count; ++n) {
    auto pose = rest_pose(model.nodes[n], n);
    if (!pose) return pose.error();
    graph.rest.push_back(std::move(pose.value()));
  }
  return graph;
}

void compose_world_matrices(const SceneGraph& graph, const std::vector<NodePose>& poses, std::vector<glm::dmat4>& world) {
  world.resize(poses.size());
  for (int node : graph.parents_first) {
    const glm::dmat4 local = poses[size_t(node)].local_matrix();
    const int parent = graph.parent[size_t(node)];
    world[size_t(node)] = parent < 0 ? local : world[size_t(parent)] * local;
  }
}

}  // namespace coddyac::cooker::gltf_detail
