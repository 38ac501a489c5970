// glTF materials as the cooker keeps them: base colour factor and base colour texture, the
// texture's image as its encoded PNG/JPEG bytes (never decoded here).
#pragma once

#include <coddyac/cooker/source_animation.h>
#include <coddyac/result.h>

#include <tiny_gltf.h>

#include <cstdint>
#include <string>
#include <vector>

namespace coddyac::cooker::gltf_detail {

// Fills out.materials, out.images and out.triangle_material from the glTF material index of
// every triangle (-1: the glTF default material, appended when used). Only images used as a
// base colour texture are kept.
Result<void> import_materials(const tinygltf::Model& model, const std::vector<int32_t>& gltf_triangle_material,
                              SourceAnimation& out);

}  // namespace coddyac::cooker::gltf_detail
