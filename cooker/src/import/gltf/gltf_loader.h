// Loading a .gltf/.glb into a tinygltf::Model without trusting tinygltf with the file system.
//
// The main file is read here (size limit, GLB header checked against the bytes present); external
// buffers and images go through file-system callbacks that only open regular files inside the
// asset's folder and no larger than max_file_bytes. Image bytes are kept encoded (no decoding):
// images stored in a bufferView are left for the caller to read with its own range checks.
#pragma once

#include <coddyac/result.h>

#include <tiny_gltf.h>

#include <cstdint>
#include <string>
#include <vector>

namespace coddyac::cooker::gltf_detail {

struct LoadedModel {
  tinygltf::Model model;
  std::vector<std::string> warnings;
};

Result<LoadedModel> load_gltf_model(const std::string& path, uint64_t max_file_bytes, uint64_t max_total_bytes);

}  // namespace coddyac::cooker::gltf_detail
