// The time model of streamer.h: clip time -> frames to blend, and the segments a playback
// position needs within a prefetch window.
#include <coddyac/streamer.h>

#include <algorithm>
#include <cmath>

namespace coddyac {
namespace {

bool clip_is_playable(const StreamLayout& layout, uint32_t clip) {
  if (clip >= layout.clips.size()) return false;
  const ClipInfo& info = layout.clips[clip];
  return info.frame_count > 0 && info.segment_count > 0 && std::isfinite(info.frames_per_second) &&
         info.frames_per_second > 0.0f && uint64_t(info.first_segment) + info.segment_count <= layout.segments.size();
}

double clip_duration(const ClipInfo& info) { return double(info.frame_count - 1) / info.frames_per_second; }

// The frame position (in frames, fractional) of a normalized time.
double frame_position(const ClipInfo& info, double time_seconds) {
  const double x = time_seconds * info.frames_per_second;
  return std::clamp(x, 0.0, double(info.frame_count - 1));
}

// Index into layout.segments of the segment holding `frame` of the clip, or -1.
int64_t find_segment(const StreamLayout& layout, const ClipInfo& info, uint32_t frame) {
  // Segments of a clip are in frame order: binary search on first_frame.
  uint32_t lo = 0, hi = info.segment_count;
  while (hi - lo > 1) {
    const uint32_t mid = lo + (hi - lo) / 2;
    if (layout.segments[info.first_segment + mid].first_frame <= frame) lo = mid; else hi = mid;
  }
  const SegmentInfo& s = layout.segments[info.first_segment + lo];
  if (frame < s.first_frame || frame - s.first_frame >= s.frame_count) return -1;
  return int64_t(info.first_segment) + lo;
}

}  // namespace

double normalize_clip_time(const StreamLayout& layout, uint32_t clip, double time_seconds, bool loop) {
  if (!clip_is_playable(layout, clip) || std::isnan(time_seconds)) return 0.0;
  const double duration = clip_duration(layout.clips[clip]);
  if (duration <= 0.0) return 0.0;
  if (!loop) return std::clamp(time_seconds, 0.0, duration);  // +-infinity: the end or the start
  if (!std::isfinite(time_seconds)) return 0.0;
  double t = std::fmod(time_seconds, duration);
  if (t < 0.0) t += duration;
  if (t >= duration) t = 0.0;  // fmod rounding of a negative value just below a multiple
  return t;
}

Result<FrameSample> sample_clip(const StreamLayout& layout, uint32_t clip, double time_seconds, bool loop) {
  if (clip >= layout.clips.size())
    return make_error(ErrorCode::invalid_argument,
                      "clip " + std::to_string(clip) + " out of range (" + std::to_string(layout.clips.size()) + " clips)");
  if (!clip_is_playable(layout, clip))
    return make_error(ErrorCode::corrupt, "clip " + std::to_string(clip) + " has no frames or a bad segment range");
  const ClipInfo& info = layout.clips[clip];
  const double x = frame_position(info, normalize_clip_time(layout, clip, time_seconds, loop));
  const uint32_t f0 = uint32_t(std::floor(x));
  const uint32_t f1 = std::min(f0 + 1, info.frame_count - 1);
  const int64_t s0 = find_segment(layout, info, f0);
  const int64_t s1 = find_segment(layout, info, f1);
  if (s0 < 0 || s1 < 0)
    return make_error(ErrorCode::corrupt, "clip " + std::to_string(clip) + ": no segment holds frame " +
                                              std::to_string(s0 < 0 ? f0 : f1));
  FrameSample sample;
  sample.segment0 = uint32_t(s0);
  sample.segment1 = uint32_t(s1);
  sample.frame0 = f0 - layout.segments[sample.segment0].first_frame;
  sample.frame1 = f1 - layout.segments[sample.segment1].first_frame;
  sample.weight = f1 == f0 ? 0.0f : float(x - f0);
  return sample;
}

std::vector<uint32_t> segments_in_window(const StreamLayout& layout, const PlaybackPosition& position,
                                         double window_seconds) {
  std::vector<uint32_t> out;
  Result<FrameSample> sample = sample_clip(layout, position.clip, position.time_seconds, position.loop);
  if (!sample) return out;
  const ClipInfo& info = layout.clips[position.clip];
  auto add = [&](uint32_t segment) {
    if (std::find(out.begin(), out.end(), segment) == out.end()) out.push_back(segment);
  };
  add(sample->segment0);
  add(sample->segment1);

  const double x = frame_position(info, normalize_clip_time(layout, position.clip, position.time_seconds, position.loop));
  double span = std::isfinite(window_seconds) ? std::max(0.0, window_seconds) : 0.0;
  const double speed = std::fabs(double(position.speed));
  span *= info.frames_per_second * (speed < 1e6 ? speed : std::isnan(speed) ? 0.0 : 1e6);  // NaN: standing still
  const bool forward = !(position.speed < 0.0f);

  // Walk from the current segment towards the direction of play, in unwrapped frame
  // coordinates, until the window ends (or every segment of the clip is in).
  const uint32_t first = info.first_segment, count = info.segment_count;
  uint32_t local = sample->segment0 - first;
  if (forward) {
    const double needed_until = x + span + 1.0;  // +1: the blend partner of the last frame
    // `next`: where the segment after `local` starts. The next lap's frame 0 is this lap's last
    // frame (the end time is the start of the next lap), so across a wrap it starts a frame early.
    double next = double(layout.segments[first + local].first_frame) + layout.segments[first + local].frame_count;
    while (out.size() < count) {
      const bool wraps = local + 1 == count;
      if (wraps && !position.loop) break;
      if (wraps) next -= 1.0;
      if (next > needed_until) break;
      local = wraps ? 0 : local + 1;
      add(first + local);
      next += layout.segments[first + local].frame_count;
    }
  } else {
    const double needed_from = x - span - 1.0;
    double end = double(layout.segments[first + local].first_frame);
    while (out.size() < count && end >= needed_from) {
      if (local == 0) {
        if (!position.loop) break;
        local = count - 1;
      } else {
        --local;
      }
      add(first + local);
      end -= layout.segments[first + local].frame_count;
    }
  }
  return out;
}

}  // namespace coddyac
