// Evaluation of one glTF animation sampler at a time, as glTF 2.0 defines its interpolations:
// STEP holds the previous keyframe; LINEAR lerps (slerps unit quaternions, shortest path);
// CUBICSPLINE is the cubic Hermite spline with in/out tangents scaled by the keyframe interval,
// quaternions normalised afterwards. Before the first keyframe the first value holds, after the
// last the last one.
#pragma once

#include <cstdint>
#include <vector>

namespace coddyac::cooker::gltf_detail {

enum class Interpolation { linear, step, cubic_spline };

struct KeyframeTrack {
  Interpolation interpolation = Interpolation::linear;
  bool quaternion = false;   // width 4, (x, y, z, w): slerp for LINEAR, normalised results
  uint32_t width = 0;        // values per keyframe (3, 4, or the number of morph targets)
  std::vector<double> times;   // strictly increasing, finite
  // LINEAR/STEP: times.size() x width. CUBICSPLINE: times.size() x 3 x width, per keyframe
  // the in-tangent, the value, the out-tangent.
  std::vector<double> values;
};

// Writes track.width values at time `t` to `out`. The track must be consistent (sizes as above).
void sample_track(const KeyframeTrack& track, double t, double* out);

}  // namespace coddyac::cooker::gltf_detail
