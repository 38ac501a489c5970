// Streaming decode: a background thread that decodes the segments that playing instances will
// need next, so that the render thread never waits on the decoder.
//
// The Streamer works on an abstract SegmentSource (anything that can describe its clips and
// segments and decode a segment on request), so it can be tested with synthetic data; the
// AssetSegmentSource adapter below plays a coddyac::Asset.
//
// Time model (shared with the Vulkan player, see sample_clip()):
//   frame position  = time_seconds * frames_per_second, in [0, frame_count - 1]
//   clip duration   = (frame_count - 1) / frames_per_second  (the last frame is the end time)
//   looping         : time wraps into [0, duration); otherwise it is clamped to [0, duration].
// A fractional frame position is a blend of two frames, which may lie in two segments.
//
// Threading: every public method of Streamer may be called from any thread (typically the render
// thread calls set_positions() and acquire() each frame). The decode thread is owned by the
// Streamer: the destructor asks it to stop and joins it. A decode that is in flight at that
// moment runs to its end (SegmentSource::decode cannot be interrupted) and its result is
// dropped; no callback runs after the destructor returns.
#pragma once

#include <coddyac/asset.h>
#include <coddyac/result.h>
#include <coddyac/segment.h>

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace coddyac {

// What a source plays: its clips and segments (the same tables as an Asset's).
struct StreamLayout {
  uint32_t vertex_count = 0;          // rows of every decoded segment
  std::vector<ClipInfo> clips;        // first_segment/segment_count index into `segments`
  std::vector<SegmentInfo> segments;  // the segments of a clip are consecutive, in frame order

  // Bytes a decoded segment occupies (coefficients + basis + mean as floats): what the memory
  // budget counts. 0 for an index out of range.
  uint64_t decoded_bytes(uint32_t segment) const {
    if (segment >= segments.size()) return 0;
    const SegmentInfo& s = segments[segment];
    const uint64_t k = s.basis_count, f = s.frame_count;
    return (uint64_t(vertex_count) * k + k * 3 * f + 3 * f) * sizeof(float);
  }
};

// A source of decoded segments. layout() must not change after the source is handed to a
// Streamer. decode() is called from the Streamer's decode thread and from decode_now() callers,
// possibly at the same time: it must be thread-safe (const and reentrant). An exception it throws
// is caught and counts as a failed decode (ErrorCode::internal, or out_of_memory for bad_alloc).
class SegmentSource {
 public:
  virtual ~SegmentSource() = default;
  virtual const StreamLayout& layout() const = 0;
  virtual Result<DecodedSegment> decode(uint32_t segment) const = 0;
};

// Plays a coddyac::Asset. Header-only so that the streaming library does not link the asset
// library; a program that constructs it links coddyac_asset (coddyac::runtime).
class AssetSegmentSource final : public SegmentSource {
 public:
  // Decodes the topology once (needed to decode every segment). Errors come from the asset.
  static Result<std::shared_ptr<AssetSegmentSource>> create(Asset asset) {
    Result<Topology> topology = asset.decode_topology();
    if (!topology) return topology.error();
    return std::shared_ptr<AssetSegmentSource>(
        new AssetSegmentSource(std::move(asset), std::make_shared<const Topology>(std::move(topology.value()))));
  }
  // With a topology decoded already (`topology` must be this asset's, not null).
  static std::shared_ptr<AssetSegmentSource> create(Asset asset, std::shared_ptr<const Topology> topology) {
    return std::shared_ptr<AssetSegmentSource>(new AssetSegmentSource(std::move(asset), std::move(topology)));
  }

  const StreamLayout& layout() const override { return layout_; }
  Result<DecodedSegment> decode(uint32_t segment) const override { return (asset_.*decode_)(segment, *topology_); }

  const Asset& asset() const { return asset_; }
  const std::shared_ptr<const Topology>& topology() const { return topology_; }

 private:
  AssetSegmentSource(Asset asset, std::shared_ptr<const Topology> topology)
      : asset_(std::move(asset)), topology_(std::move(topology)), decode_(&Asset::decode_segment) {
    layout_.vertex_count = asset_.vertex_count();
    layout_.clips = asset_.clips();
    layout_.segments = asset_.segments();
  }
  Asset asset_;
  std::shared_ptr<const Topology> topology_;
  StreamLayout layout_;
  // Bound in the constructor, so that only code which creates the adapter references the asset
  // library (a compiler may speculatively inline decode() wherever SegmentSource::decode is called).
  Result<DecodedSegment> (Asset::*decode_)(uint32_t, const Topology&) const = nullptr;
};

// Where one playing instance is. `speed` scales time when the player advances it (negative plays
// backwards) and tells the streamer in which direction and how far to prefetch (|speed| counted up
// to 10^6; NaN as 0: the current segments only).
struct PlaybackPosition {
  uint32_t clip = 0;
  double time_seconds = 0.0;
  float speed = 1.0f;
  bool loop = true;
};

// The two frames a playback position blends: position = mix(frame0 of segment0, frame1 of
// segment1, weight). frame0/frame1 are frames within their segment. segment1 == segment0 when
// the blend does not cross a segment boundary; weight is 0 on an exact frame.
struct FrameSample {
  uint32_t segment0 = 0;
  uint32_t frame0 = 0;
  uint32_t segment1 = 0;
  uint32_t frame1 = 0;
  float weight = 0.0f;
};

// Maps a time of a clip to the frames to blend, following the time model above. Fails only for a
// clip index out of range or a clip without frames or with a broken segment table.
Result<FrameSample> sample_clip(const StreamLayout& layout, uint32_t clip, double time_seconds, bool loop);

// Wraps or clamps a time into the clip's range as the time model says (0 for a bad clip or a NaN
// time; an infinite time is clamped to the start or the end when not looping, 0 when looping).
double normalize_clip_time(const StreamLayout& layout, uint32_t clip, double time_seconds, bool loop);

// The segments `position` needs now and within the next `window_seconds` of playback in the
// direction of its speed (wrapping around for a looping clip), nearest first, no duplicates.
// Always holds the segments of the current sample. Empty for an invalid position.
std::vector<uint32_t> segments_in_window(const StreamLayout& layout, const PlaybackPosition& position,
                                         double window_seconds);

struct StreamerOptions {
  // Decoded bytes (StreamLayout::decoded_bytes) the streamer may keep resident. Segments needed
  // by some instance come first (nearest in time first); unused segments are kept as a cache and
  // evicted least recently used. A segment that does not fit is not decoded (counted in
  // Stats::over_budget) - the budget must hold at least the current segments of every instance.
  // Segments handed out by acquire() stay alive while the caller holds them, outside the budget.
  uint64_t memory_budget_bytes = 256ull << 20;
  // How far ahead (in seconds of playback, scaled by |speed|) to decode.
  double prefetch_seconds = 1.0;
  // Keep unused segments resident as a cache (true) or drop them as soon as no instance needs
  // them (false).
  bool keep_unused = true;
};

class Streamer {
 public:
  struct Stats {
    uint64_t acquire_hits = 0;     // acquire() found the segment resident
    uint64_t acquire_misses = 0;   // acquire() returned null: not decoded (yet)
    uint64_t decoded = 0;          // segments decoded by the thread
    uint64_t decode_failures = 0;  // decode() returned an error (the segment is not retried
                                   // until it leaves and re-enters the wanted set)
    uint64_t evicted = 0;          // resident segments dropped (LRU or no longer wanted)
    uint64_t abandoned = 0;        // decodes whose result was dropped (shutdown, no longer wanted)
    uint64_t over_budget = 0;      // wanted segments skipped because they did not fit the budget
    uint64_t resident_bytes = 0;   // now
    uint64_t peak_resident_bytes = 0;
    uint32_t resident_segments = 0;
    uint32_t wanted_segments = 0;  // in the window of some instance
    std::string last_error;        // describe() of the last decode failure
  };

  // Starts the decode thread. Fails on a null source or a source whose layout is inconsistent.
  static Result<std::unique_ptr<Streamer>> create(std::shared_ptr<const SegmentSource> source,
                                                  const StreamerOptions& options = {});
  ~Streamer();  // stops the thread and joins it (see the threading note above)
  Streamer(const Streamer&) = delete;
  Streamer& operator=(const Streamer&) = delete;

  // Replaces the playback positions of all instances (any number, any clip). Cheap: computes
  // the wanted segments and wakes the thread; never waits for a decode. A seek is simply a new
  // position: segments that fall out of every window become unused (evictable).
  void set_positions(std::span<const PlaybackPosition> positions);

  // The resident segment, or null when it is not decoded (yet); never waits. Counts a hit or a
  // miss. The returned segment is immutable and stays valid while the caller holds it.
  std::shared_ptr<const DecodedSegment> acquire(uint32_t segment);
  // Like acquire() but counts nothing (for polling whether a segment became ready).
  std::shared_ptr<const DecodedSegment> peek(uint32_t segment) const;

  // Decodes on the calling thread (blocking) and makes the segment resident if it fits the budget
  // (and is wanted, or unused segments are kept); for tools and for a first frame that must be
  // shown at once. Counts no acquire hit or miss.
  Result<std::shared_ptr<const DecodedSegment>> decode_now(uint32_t segment);

  // Blocks until every wanted segment is resident, failed or over budget, or until the timeout
  // (seconds; above a year or infinite: no timeout; NaN or negative: none). Returns true when
  // idle. For tools and tests (a game never calls it on the render thread).
  bool wait_idle(double timeout_seconds);

  Stats stats() const;
  const StreamLayout& layout() const;
  const StreamerOptions& options() const;

  struct State;

 private:
  explicit Streamer(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace coddyac
