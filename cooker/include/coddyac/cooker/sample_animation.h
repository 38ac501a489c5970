// A built-in animated mesh for demos and tests (coddyac-make-sample): a waving flag with two
// holes, a twisting torus, a bending tentacle and two bouncing balls; about 2,900 vertices,
// several components, boundaries and a handle. Frames loop seamlessly.
#pragma once

#include <coddyac/cooker/source_animation.h>

#include <cstdint>

namespace coddyac::cooker {

// `frame_count` >= 1 frames of one clip "sample" at 30 frames per second. Deterministic.
SourceAnimation make_sample_animation(uint32_t frame_count = 96);

}  // namespace coddyac::cooker
