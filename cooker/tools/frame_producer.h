// How coddyac-decode gets the frames of a clip. The CPU reconstruction is here; a GPU one (for a
// `--gpu` option, e.g. over coddyac::vk::reconstruct_clip_gpu) fits the same signature and can be
// chosen in decode_main.cpp without touching the rest of the tool.
#pragma once

#include <coddyac/asset.h>
#include <coddyac/result.h>

#include <cstdint>
#include <functional>
#include <vector>

namespace coddyac::tools {

// All frames of `clip`: frame_count x vertex_count x 3 floats, welded vertex order.
using ClipReconstructor =
    std::function<Result<std::vector<float>>(const Asset& asset, const Topology& topology, uint32_t clip)>;

// Decodes each segment of the clip and evaluates the PCA form on the CPU.
Result<std::vector<float>> reconstruct_clip_cpu(const Asset& asset, const Topology& topology, uint32_t clip);

}  // namespace coddyac::tools
