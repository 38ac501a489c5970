// A synthetic multi-clip segment source for the streaming tests: every decoded segment carries
// its own index in mean[0], decodes can be slowed down, gated (blocked until released) or made
// to fail, and the source counts concurrent decodes.
#pragma once

#include <coddyac/streamer.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <set>

namespace coddyac::test {

inline StreamLayout make_layout(uint32_t vertex_count, const std::vector<std::vector<uint32_t>>& clip_segment_frames,
                                uint32_t bases = 2, float fps = 10.0f) {
  StreamLayout layout;
  layout.vertex_count = vertex_count;
  for (uint32_t c = 0; c < clip_segment_frames.size(); ++c) {
    ClipInfo clip;
    clip.frames_per_second = fps;
    clip.first_segment = uint32_t(layout.segments.size());
    for (uint32_t frames : clip_segment_frames[c]) {
      layout.segments.push_back(SegmentInfo{c, clip.frame_count, frames, bases, 0});
      clip.frame_count += frames;
      clip.segment_count += 1;
    }
    layout.clips.push_back(clip);
  }
  return layout;
}

class SyntheticSource final : public SegmentSource {
 public:
  explicit SyntheticSource(StreamLayout layout) : layout_(std::move(layout)) {}
  const StreamLayout& layout() const override { return layout_; }

  Result<DecodedSegment> decode(uint32_t segment) const override {
    const int now = ++in_decode_;
    int peak = peak_concurrent_.load();
    while (now > peak && !peak_concurrent_.compare_exchange_weak(peak, now)) {}
    decodes_.fetch_add(1);
    {
      std::unique_lock lock(gate_mutex_);
      blocked_ += gated_.count(segment) ? 1 : 0;
      gate_changed_.notify_all();
      gate_changed_.wait(lock, [&] { return !gated_.count(segment); });
    }
    --in_decode_;
    if (failing_.count(segment)) return make_error(ErrorCode::corrupt, "synthetic failure");
    const SegmentInfo& info = layout_.segments[segment];
    DecodedSegment out;
    out.vertex_count = layout_.vertex_count;
    out.frame_count = info.frame_count;
    out.basis_count = info.basis_count;
    out.coefficients.assign(size_t(out.vertex_count) * out.basis_count, 0.5f);
    out.basis.assign(size_t(out.basis_count) * 3 * out.frame_count, 0.25f);
    out.mean.assign(3 * size_t(out.frame_count), 0.0f);
    if (!out.mean.empty()) out.mean.front() = float(segment);
    return out;
  }

  // Decodes of a gated segment block until ungate(); blocked_count() tells how many are waiting.
  void gate(uint32_t segment) {
    std::lock_guard lock(gate_mutex_);
    gated_.insert(segment);
  }
  void ungate_all() {
    std::lock_guard lock(gate_mutex_);
    gated_.clear();
    gate_changed_.notify_all();
  }
  void wait_until_blocked(int count) const {
    std::unique_lock lock(gate_mutex_);
    gate_changed_.wait(lock, [&] { return blocked_ >= count; });
  }
  void fail(uint32_t segment) { failing_.insert(segment); }  // before the streamer starts

  int decodes() const { return decodes_.load(); }
  int peak_concurrent() const { return peak_concurrent_.load(); }

 private:
  StreamLayout layout_;
  std::set<uint32_t> failing_;
  mutable std::atomic<int> decodes_{0}, in_decode_{0}, peak_concurrent_{0};
  mutable std::mutex gate_mutex_;
  mutable std::condition_variable gate_changed_;
  std::set<uint32_t> gated_;
  mutable int blocked_ = 0;
};

}  // namespace coddyac::test
