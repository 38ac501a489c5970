#include "import/gltf/keyframe_sampler.h"

#include <algorithm>
#include <cmath>

namespace coddyac::cooker::gltf_detail {
namespace {

// Relative: a float32 key time is within 2^-24 of the time it stands for; 1e-6 also absorbs the
// sampled frame times' own rounding (and matches the frame count's tolerance, gltf_import.cpp).
constexpr double kKeyTolerance = 1e-6;

// The value of keyframe k (for CUBICSPLINE, the middle of its triple).
const double* key_value(const KeyframeTrack& track, size_t k) {
  if (track.interpolation == Interpolation::cubic_spline) return track.values.data() + (k * 3 + 1) * track.width;
  return track.values.data() + k * track.width;
}

void normalize_quaternion(double* q) {
  const double length = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (length > 0 && std::isfinite(length)) {
    for (int i = 0; i < 4; ++i) q[i] /= length;
  } else {
    q[0] = q[1] = q[2] = 0;
    q[3] = 1;
  }
}

// Spherical interpolation along the shorter arc; nearly parallel quaternions fall back to a
// normalised lerp, where slerp's sin(theta) denominator loses precision.
void slerp(const double* a, const double* b_in, double s, double* out) {
  double b[4] = {b_in[0], b_in[1], b_in[2], b_in[3]};
  double cosine = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
  if (cosine < 0) {
    for (double& c : b) c = -c;
    cosine = -cosine;
  }
  double wa = 1 - s, wb = s;
  if (cosine < 0.9995) {
    const double theta = std::acos(std::min(cosine, 1.0));
    const double sine = std::sin(theta);
    wa = std::sin((1 - s) * theta) / sine;
    wb = std::sin(s * theta) / sine;
  }
  for (int i = 0; i < 4; ++i) out[i] = wa * a[i] + wb * b[i];
  normalize_quaternion(out);
}

}  // namespace

void sample_track(const KeyframeTrack& track, double t, double* out) {
  const size_t keys = track.times.size();
  const uint32_t width = track.width;
  auto copy_key = [&](size_t k) { std::copy_n(key_value(track, k), width, out); };
  // Key times are float32: a key meant for a frame's time can sit a rounding step after it (30
  // fps: 21 of 31 keys). For STEP, keys within kKeyTolerance (relative) of t count as reached, or
  // the channel would show the previous key on those frames. The interpolating modes need no
  // tolerance (either side of such a key gives the same value to a rounding step).
  const double reached =
      track.interpolation == Interpolation::step ? t + kKeyTolerance * std::max(1.0, std::fabs(t)) : t;
  if (keys == 1 || reached <= track.times.front()) {
    copy_key(0);
  } else if (reached >= track.times.back()) {
    copy_key(keys - 1);
  } else {
    // k: the last keyframe reached, so times[k] <= t (within the tolerance) < times[k + 1].
    const size_t k = size_t(std::upper_bound(track.times.begin(), track.times.end(), reached) - track.times.begin()) - 1;
    const double t0 = track.times[k], t1 = track.times[k + 1];
    const double interval = t1 - t0;
    const double s = std::max(0.0, (t - t0) / interval);  // t may sit just before a key reached
    switch (track.interpolation) {
      case Interpolation::step: copy_key(k); break;
      case Interpolation::linear: {
        const double* a = key_value(track, k);
        const double* b = key_value(track, k + 1);
        if (track.quaternion) {
          slerp(a, b, s, out);
        } else {
          for (uint32_t i = 0; i < width; ++i) out[i] = a[i] + s * (b[i] - a[i]);
        }
        break;
      }
      case Interpolation::cubic_spline: {
        const double* v0 = key_value(track, k);
        const double* out_tangent0 = v0 + width;
        const double* v1 = key_value(track, k + 1);
        const double* in_tangent1 = v1 - width;
        const double s2 = s * s, s3 = s2 * s;
        const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
        for (uint32_t i = 0; i < width; ++i) {
          out[i] = h00 * v0[i] + h10 * interval * out_tangent0[i] + h01 * v1[i] + h11 * interval * in_tangent1[i];
        }
        break;
      }
    }
  }
  if (track.quaternion) normalize_quaternion(out);
}

}  // namespace coddyac::cooker::gltf_detail
