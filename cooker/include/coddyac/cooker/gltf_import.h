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
};

// Imports a .gltf or .glb. Every mesh instance of the scene is baked in scene space, all
// primitives into one mesh; vertices in depth-first node order (children in array order), each
// primitive's vertices in accessor order. External URIs must stay inside the asset's folder.
// Errors name the problem (bad JSON, accessor out of range, unsupported required extension, ...).
Result<SourceAnimation> import_gltf(const std::string& path, const GltfImportOptions& options = {});

}  // namespace coddyac::cooker
