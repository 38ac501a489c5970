// The glTF fuzz target's work on one input (see fuzz_harness.h): the bytes are written to
// `folder`/input.glb (when they start with the "glTF" magic) or input.gltf and imported from
// there, so external URIs resolve inside that folder. Limits are lowered so that a legal but huge
// animation (a clip lasting a year) is refused by the importer's own limit instead of tripping the
// fuzzer's memory limit.
#pragma once

#include <coddyac/cooker/gltf_import.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace coddyac::fuzz {

inline bool run_gltf_input(const uint8_t* data, size_t size, const std::string& folder) {
  const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const std::string path = folder + (binary ? "/input.glb" : "/input.gltf");
  std::FILE* out = std::fopen(path.c_str(), "wb");
  if (!out) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, out) != size) std::abort();
  std::fclose(out);

  cooker::GltfImportOptions options;
  options.max_file_bytes = 1u << 20;
  options.max_position_bytes = 64u << 20;
  auto animation = cooker::import_gltf(path, options);
  std::remove(path.c_str());
  if (!animation) return false;
  if (animation->positions.size() != size_t(animation->total_frames()) * animation->vertex_count * 3) std::abort();
  if (animation->triangles.size() % 3 != 0) std::abort();
  for (uint32_t index : animation->triangles) {
    if (index >= animation->vertex_count) std::abort();
  }
  return true;
}

}  // namespace coddyac::fuzz
