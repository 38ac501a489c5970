// How coddyac-decode gets the frames of a clip: on the CPU (DecodedSegment evaluation) or through
// the runtime's Vulkan reconstruction (--gpu), so the two paths can be compared from the command line.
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

struct GpuReconstructorOptions {
  bool fp16 = false;        // half-precision storage of coefficients and basis
  bool validation = false;  // Vulkan validation layer; any message fails the decode
};

// The runtime's compute-shader path on the first Vulkan device (lavapipe included). Fails when the
// tools were built without the Vulkan module or no device is available.
Result<ClipReconstructor> make_gpu_reconstructor(const GpuReconstructorOptions& options);

}  // namespace coddyac::tools
