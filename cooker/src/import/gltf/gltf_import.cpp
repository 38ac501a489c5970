// glTF import: load and check, then bake every clip frame by frame:
//   node poses (rest pose, then the clip's channels) -> world matrices (parents first) ->
//   per mesh instance: morph (base + sum of weight x delta) -> skin (sum of weight x joint
//   matrix, joint matrix = world(joint) x inverse bind matrix) or, unskinned, the node's world.
#include <coddyac/cooker/gltf_import.h>

#include "import/gltf/accessor_reader.h"
#include "import/gltf/gltf_loader.h"
#include "import/gltf/gltf_materials.h"
#include "import/gltf/keyframe_sampler.h"
#include "import/gltf/primitive_geometry.h"
#include "import/gltf/scene_graph.h"

#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>

namespace coddyac::cooker {
namespace {

using namespace gltf_detail;

enum class ChannelPath { translation, rotation, scale, weights };

struct Channel {
  int node = -1;
  ChannelPath path = ChannelPath::translation;
  KeyframeTrack track;
};

struct Clip {
  std::string name;
  std::vector<Channel> channels;
  double start = 0, end = 0;
};

struct SkinMatrices {
  std::vector<int> joints;
  std::vector<glm::dmat4> inverse_bind;
};

// Extensions that change nothing we import, or whose data we read anyway.
bool extension_supported(const std::string& name) {
  return name == "KHR_mesh_quantization" || name.rfind("KHR_materials_", 0) == 0;
}

Result<void> check_required_extensions(const tinygltf::Model& model) {
  std::string unsupported;
  for (const std::string& name : model.extensionsRequired) {
    if (extension_supported(name)) continue;
    unsupported += (unsupported.empty() ? "" : ", ") + name;
  }
  if (!unsupported.empty()) return make_error(ErrorCode::unsupported, "required glTF extension not supported: " + unsupported);
  return {};
}

Result<std::vector<SkinMatrices>> read_skins(const tinygltf::Model& model) {
  std::vector<SkinMatrices> skins;
  for (size_t s = 0; s < model.skins.size(); ++s) {
    const tinygltf::Skin& skin = model.skins[s];
    const std::string label = "skin " + std::to_string(s);
    SkinMatrices result;
    for (int joint : skin.joints) {
      if (joint < 0 || size_t(joint) >= model.nodes.size()) {
        return make_error(ErrorCode::corrupt, label + " names joint node " + std::to_string(joint) + ", which does not exist");
      }
      result.joints.push_back(joint);
    }
    result.inverse_bind.assign(skin.joints.size(), glm::dmat4(1.0));  // identity when absent
    if (skin.inverseBindMatrices >= 0) {
      auto matrices = read_accessor(model, skin.inverseBindMatrices, TINYGLTF_TYPE_MAT4, ComponentRule::float_only,
                                    "inverseBindMatrices of " + label);
      if (!matrices) return matrices.error();
      if (matrices->count < skin.joints.size()) {
        return make_error(ErrorCode::corrupt, label + ": " + std::to_string(matrices->count) + " inverse bind matrices for " +
                                                  std::to_string(skin.joints.size()) + " joints");
      }
      for (size_t j = 0; j < skin.joints.size(); ++j) {
        const double* m = matrices->element(uint32_t(j));
        if (!std::all_of(m, m + 16, [](double v) { return std::isfinite(v); })) {
          return make_error(ErrorCode::corrupt, label + ": inverse bind matrix " + std::to_string(j) + " is not finite");
        }
        result.inverse_bind[j] = glm::make_mat4(m);
      }
    }
    skins.push_back(std::move(result));
  }
  return skins;
}

Result<Channel> read_channel(const tinygltf::Model& model, const tinygltf::Animation& animation, size_t channel_index,
                             const std::string& label) {
  const tinygltf::AnimationChannel& source = animation.channels[channel_index];
  const std::string what = label + " channel " + std::to_string(channel_index);
  Channel channel;
  channel.node = source.target_node;
  if (source.target_path == "translation") channel.path = ChannelPath::translation;
  else if (source.target_path == "rotation") channel.path = ChannelPath::rotation;
  else if (source.target_path == "scale") channel.path = ChannelPath::scale;
  else if (source.target_path == "weights") channel.path = ChannelPath::weights;
  else return make_error(ErrorCode::unsupported, what + ": target path '" + source.target_path + "'");
  if (source.sampler < 0 || size_t(source.sampler) >= animation.samplers.size()) {
    return make_error(ErrorCode::corrupt, what + " names sampler " + std::to_string(source.sampler) + ", which does not exist");
  }
  const tinygltf::Node& node = model.nodes[size_t(channel.node)];
  uint32_t width = 3;
  int type = TINYGLTF_TYPE_VEC3;
  if (channel.path == ChannelPath::rotation) {
    width = 4;
    type = TINYGLTF_TYPE_VEC4;
  } else if (channel.path == ChannelPath::weights) {
    if (node.mesh < 0 || size_t(node.mesh) >= model.meshes.size() || model.meshes[size_t(node.mesh)].primitives.empty() ||
        model.meshes[size_t(node.mesh)].primitives.front().targets.empty()) {
      return make_error(ErrorCode::corrupt, what + " animates the weights of node " + std::to_string(channel.node) +
                                                ", which has no mesh with morph targets");
    }
    width = uint32_t(model.meshes[size_t(node.mesh)].primitives.front().targets.size());
    type = TINYGLTF_TYPE_SCALAR;
  }
  if (channel.path != ChannelPath::weights && !node.matrix.empty()) {
    return make_error(ErrorCode::corrupt, what + " animates node " + std::to_string(channel.node) + ", which has a matrix");
  }

  const tinygltf::AnimationSampler& sampler = animation.samplers[size_t(source.sampler)];
  KeyframeTrack& track = channel.track;
  track.width = width;
  track.quaternion = channel.path == ChannelPath::rotation;
  if (sampler.interpolation.empty() || sampler.interpolation == "LINEAR") track.interpolation = Interpolation::linear;
  else if (sampler.interpolation == "STEP") track.interpolation = Interpolation::step;
  else if (sampler.interpolation == "CUBICSPLINE") track.interpolation = Interpolation::cubic_spline;
  else return make_error(ErrorCode::corrupt, what + ": unknown interpolation '" + sampler.interpolation + "'");

  auto input = read_accessor(model, sampler.input, TINYGLTF_TYPE_SCALAR, ComponentRule::float_only, "input of " + what);
  if (!input) return input.error();
  track.times = std::move(input->values);
  for (size_t k = 0; k < track.times.size(); ++k) {
    if (!std::isfinite(track.times[k]) || (k > 0 && track.times[k] < track.times[k - 1])) {
      return make_error(ErrorCode::corrupt, what + ": keyframe time " + std::to_string(k) + " is not finite or decreases");
    }
  }
  auto output = read_accessor(model, sampler.output, type, ComponentRule::any, "output of " + what);
  if (!output) return output.error();
  const uint64_t per_key = track.interpolation == Interpolation::cubic_spline ? 3 : 1;
  const uint64_t expected = track.times.size() * per_key * (channel.path == ChannelPath::weights ? width : 1);
  if (output->count != expected) {
    return make_error(ErrorCode::corrupt, what + ": " + std::to_string(output->count) + " output values, expected " +
                                              std::to_string(expected) + " for " + std::to_string(track.times.size()) + " keyframes");
  }
  if (!std::all_of(output->values.begin(), output->values.end(), [](double v) { return std::isfinite(v); })) {
    return make_error(ErrorCode::corrupt, what + ": output values are not finite");
  }
  track.values = std::move(output->values);
  return channel;
}

Result<Clip> read_clip(const tinygltf::Model& model, size_t index, std::vector<std::string>& warnings) {
  const tinygltf::Animation& animation = model.animations[index];
  Clip clip;
  clip.name = animation.name.empty() ? "animation " + std::to_string(index) : animation.name;
  const std::string label = "animation " + std::to_string(index) + " ('" + clip.name + "')";
  bool any = false;
  for (size_t c = 0; c < animation.channels.size(); ++c) {
    const int node = animation.channels[c].target_node;
    if (node < 0 || size_t(node) >= model.nodes.size()) {
      if (node == -1) {  // no target node: an extension's target (e.g. KHR_animation_pointer)
        warnings.push_back(label + " channel " + std::to_string(c) + " has no target node: skipped");
        continue;
      }
      return make_error(ErrorCode::corrupt, label + " channel " + std::to_string(c) + " targets node " + std::to_string(node) +
                                                ", which does not exist");
    }
    auto channel = read_channel(model, animation, c, label);
    if (!channel) return channel.error();
    // Clips start at time 0 of the glTF timeline (the first keyframe may come later and hold
    // its value until then, as the spec says) and end at their last keyframe.
    clip.start = std::min(clip.start, channel->track.times.front());
    clip.end = std::max(clip.end, channel->track.times.back());
    any = true;
    clip.channels.push_back(std::move(channel.value()));
  }
  if (!any) warnings.push_back(label + " has no channel: one frame of the rest pose");
  return clip;
}

void apply_channel(const Channel& channel, double time, std::vector<NodePose>& poses, std::vector<double>& scratch) {
  scratch.resize(channel.track.width);
  sample_track(channel.track, time, scratch.data());
  NodePose& pose = poses[size_t(channel.node)];
  switch (channel.path) {
    case ChannelPath::translation: pose.translation = glm::dvec3(scratch[0], scratch[1], scratch[2]); break;
    case ChannelPath::rotation: pose.rotation = glm::dquat(scratch[3], scratch[0], scratch[1], scratch[2]); break;
    case ChannelPath::scale: pose.scale = glm::dvec3(scratch[0], scratch[1], scratch[2]); break;
    case ChannelPath::weights: pose.weights.assign(scratch.begin(), scratch.end()); break;
  }
}

// Bakes one frame of every mesh instance into `out` (vertex_count x 3 floats).
Result<void> bake_frame(const SceneGeometry& geometry, const std::vector<SkinMatrices>& skins, const std::vector<NodePose>& poses,
                        const std::vector<glm::dmat4>& world, const std::string& frame_label, float* out) {
  std::vector<glm::dmat4> joint_matrices;
  std::vector<double> morphed;
  for (const MeshInstance& instance : geometry.instances) {
    const std::vector<double>& node_weights = poses[size_t(instance.node)].weights;
    const std::vector<double>& weights = node_weights.size() == instance.target_count ? node_weights : instance.default_weights;
    if (instance.skin >= 0) {
      const SkinMatrices& skin = skins[size_t(instance.skin)];
      joint_matrices.resize(skin.joints.size());
      for (size_t j = 0; j < skin.joints.size(); ++j) joint_matrices[j] = world[size_t(skin.joints[j])] * skin.inverse_bind[j];
    }
    const glm::dmat4& node_world = world[size_t(instance.node)];
    for (const PrimitiveGeometry& primitive : instance.primitives) {
      morphed = primitive.positions;
      for (size_t t = 0; t < primitive.target_deltas.size(); ++t) {
        const std::vector<double>& deltas = primitive.target_deltas[t];
        if (deltas.empty() || weights[t] == 0) continue;
        for (size_t i = 0; i < morphed.size(); ++i) morphed[i] += weights[t] * deltas[i];
      }
      const bool skinned = instance.skin >= 0 && !primitive.influence_begin.empty();
      for (uint32_t v = 0; v < primitive.vertex_count; ++v) {
        const glm::dvec4 p(morphed[size_t(v) * 3], morphed[size_t(v) * 3 + 1], morphed[size_t(v) * 3 + 2], 1.0);
        glm::dvec3 q;
        if (skinned) {
          const uint32_t begin = primitive.influence_begin[v], end = primitive.influence_begin[v + 1];
          if (begin == end) {
            q = glm::dvec3(p);  // no weight: left at its bind position
          } else {
            glm::dvec3 sum(0.0);
            for (uint32_t i = begin; i < end; ++i) {
              sum += primitive.influence_weight[i] * glm::dvec3(joint_matrices[primitive.influence_joint[i]] * p);
            }
            q = sum;
          }
        } else {
          q = glm::dvec3(node_world * p);
        }
        float* dst = out + (size_t(primitive.first_vertex) + v) * 3;
        for (int c = 0; c < 3; ++c) {
          dst[c] = float(q[c]);
          if (!std::isfinite(dst[c])) {
            return make_error(ErrorCode::corrupt, frame_label + ": vertex " + std::to_string(primitive.first_vertex + v) +
                                                      " has a non-finite baked position");
          }
        }
      }
    }
  }
  return {};
}

uint32_t frame_count_of(double duration, double fps) { return uint32_t(std::floor(duration * fps + 1e-6)) + 1; }

}  // namespace

Result<SourceAnimation> import_gltf(const std::string& path, const GltfImportOptions& options) {
  if (!std::isfinite(options.frames_per_second) || options.frames_per_second <= 0 || options.frames_per_second > 1000) {
    return make_error(ErrorCode::invalid_argument, "frames_per_second must be in (0, 1000], not " + std::to_string(options.frames_per_second));
  }
  auto loaded = load_gltf_model(path, options.max_file_bytes, options.max_total_file_bytes);
  if (!loaded) return loaded.error();
  const tinygltf::Model& model = loaded->model;
  SourceAnimation result;
  result.warnings = std::move(loaded->warnings);
  CODDYAC_TRY(check_required_extensions(model));

  auto graph = build_scene_graph(model, options.scene, result.warnings);
  if (!graph) return graph.error();
  auto geometry = extract_scene_geometry(model, graph.value(), result.warnings);
  if (!geometry) return geometry.error();
  if (geometry->vertex_count == 0 || geometry->triangles.empty()) {
    return make_error(ErrorCode::corrupt, "'" + path + "': the scene has no triangle mesh");
  }
  auto skins = read_skins(model);
  if (!skins) return skins.error();

  // The clips: every animation, or the ones named (in the order named).
  std::vector<size_t> chosen;
  if (options.clip_names.empty()) {
    for (size_t a = 0; a < model.animations.size(); ++a) chosen.push_back(a);
  } else {
    std::string unknown;
    for (const std::string& name : options.clip_names) {
      auto it = std::find_if(model.animations.begin(), model.animations.end(),
                             [&](const tinygltf::Animation& a) { return a.name == name; });
      if (it == model.animations.end()) unknown += (unknown.empty() ? "'" : ", '") + name + "'";
      else chosen.push_back(size_t(it - model.animations.begin()));
    }
    if (!unknown.empty()) return make_error(ErrorCode::invalid_argument, "'" + path + "' has no animation named " + unknown);
  }
  std::vector<Clip> clips;
  for (size_t a : chosen) {
    auto clip = read_clip(model, a, result.warnings);
    if (!clip) return clip.error();
    clips.push_back(std::move(clip.value()));
  }
  if (clips.empty()) {
    result.warnings.push_back("'" + path + "' has no animation: imported as one frame (clip 'static')");
    clips.push_back(Clip{"static", {}, 0.0, 0.0});
  }

  const double fps = options.frames_per_second;
  const uint64_t floats_per_frame = uint64_t(geometry->vertex_count) * 3;
  uint64_t total_frames = 0;
  for (const Clip& clip : clips) {
    const double frames = (clip.end - clip.start) * fps;
    if (!(frames < double(options.max_position_bytes))) {
      return make_error(ErrorCode::limit_exceeded, "clip '" + clip.name + "' lasts " + std::to_string(clip.end - clip.start) +
                                                       " s: more frames than max_position_bytes allows");
    }
    total_frames += frame_count_of(clip.end - clip.start, fps);
  }
  if (total_frames * floats_per_frame * sizeof(float) > options.max_position_bytes) {
    return make_error(ErrorCode::limit_exceeded, "'" + path + "': " + std::to_string(total_frames) + " frames of " +
                                                     std::to_string(geometry->vertex_count) + " vertices exceed max_position_bytes (" +
                                                     std::to_string(options.max_position_bytes) + ")");
  }

  result.vertex_count = geometry->vertex_count;
  result.triangles = std::move(geometry->triangles);
  result.texcoords = std::move(geometry->texcoords);
  result.positions.resize(total_frames * floats_per_frame);
  std::vector<NodePose> poses;
  std::vector<glm::dmat4> world;
  std::vector<double> scratch;
  uint64_t global_frame = 0;
  for (const Clip& clip : clips) {
    const uint32_t frame_count = frame_count_of(clip.end - clip.start, fps);
    result.clips.push_back(SourceClip{clip.name, options.frames_per_second, frame_count});
    for (uint32_t f = 0; f < frame_count; ++f) {
      // The last frame lies exactly on the clip's end, even where the duration is no whole
      // number of frame intervals.
      const double time = f + 1 == frame_count && frame_count > 1 ? clip.end : clip.start + double(f) / fps;
      poses = graph->rest;
      for (const Channel& channel : clip.channels) apply_channel(channel, time, poses, scratch);
      compose_world_matrices(graph.value(), poses, world);
      const std::string label = "clip '" + clip.name + "' frame " + std::to_string(f);
      CODDYAC_TRY(bake_frame(geometry.value(), skins.value(), poses, world, label,
                             result.positions.data() + global_frame * floats_per_frame));
      ++global_frame;
    }
  }
  CODDYAC_TRY(import_materials(model, geometry->triangle_material, result));
  return result;
}

}  // namespace coddyac::cooker
