// glTF 2.0 import: morph targets, skins and node animation baked into a SourceAnimation.
#pragma once

#include <coddyac/cooker/source_animation.h>
#include <coddyac/result.h>

#include <cstdint>
#include <string>
#include <vector>

namespace coddyac::cooker {

struct GltfImportOptions {
  float frames_per_second = 30.0f;     // sampling rate of every clip (end time included)
  std::vector<std::string> clip_names; // empty: every animation becomes a clip
  int32_t scene = -1;                  // -1: the default scene (or scene 0)
  uint64_t max_file_bytes = 1ull << 30;  // the .gltf/.glb and each external buffer/image
  uint64_t max_total_file_bytes = 2ull << 30;  // all of them together (URIs may repeat a file)
  uint64_t max_position_bytes = 2ull << 30;  // the baked positions of all clips together
};

// Imports a .gltf or .glb. Every mesh instance of the scene is baked in scene space, all
// primitives into one mesh; vertices in depth-first node order (children in array order), each
// primitive's vertices in accessor order. External URIs must stay inside the asset's folder.
// Errors name the problem (bad JSON, accessor out of range, unsupported required extension, ...).
//
// Safe for untrusted files: every buffer, bufferView, accessor (dense and sparse) and index is
// checked against the bytes present; external URIs must be relative, stay inside the asset's
// folder and be at most max_file_bytes (max_total_file_bytes together); nothing throws; on error no
// partial result is returned.
//
// Clips: every animation in file order, or those in clip_names in that order (a name that no
// animation has is an error listing them). A clip spans [0, last keyframe] of its channels (from
// its first keyframe where that is negative); it has frame_count = floor(duration * fps + 1e-6) + 1 frames, frame f at
// start + f / fps, except the last, which is exactly at the end. A file without animation gives
// one frame of the rest pose, clip "static", with a warning.
//
// Baking follows glTF 2.0: node TRS/matrix composed parents first; morph targets (POSITION deltas,
// node or mesh default weights, animated weights) applied before skinning; skinned vertices are
// sum(weight x world(joint) x inverseBindMatrix) with weights of all JOINTS_n/WEIGHTS_n sets
// normalised, the skinned node's own transform ignored; other instances use their node's world
// matrix. Vertices are not welded: TEXCOORD_0 per vertex, material per triangle (a glTF default
// material is appended where a primitive has none), base colour images kept encoded (PNG/JPEG).
// Points and lines are skipped, strips and fans become lists (warnings say what was skipped).
//
// Threading: no shared state; concurrent calls on different files are safe.
Result<SourceAnimation> import_gltf(const std::string& path, const GltfImportOptions& options = {});

}  // namespace coddyac::cooker
