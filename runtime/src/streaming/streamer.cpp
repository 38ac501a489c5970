// The Streamer: one decode thread, a priority list of wanted segments, a byte budget and an LRU
// of unused segments. All shared state is guarded by one mutex that is never held while decoding,
// so the render thread's acquire() only ever waits for bookkeeping (at most linear in the number
// of segments), never for a decode.
#include <coddyac/streamer.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <limits>
#include <mutex>
#include <new>
#include <string>
#include <thread>

namespace coddyac {
namespace {

constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
constexpr double kLongestTimedWait = 365.0 * 24 * 3600;  // seconds

Result<void> check_layout(const StreamLayout& layout) {
  for (uint32_t c = 0; c < layout.clips.size(); ++c) {
    const ClipInfo& clip = layout.clips[c];
    const std::string name = "clip " + std::to_string(c);
    if (!(std::isfinite(clip.frames_per_second) && clip.frames_per_second > 0.0f))
      return make_error(ErrorCode::invalid_argument, name + ": frames per second must be positive");
    if (uint64_t(clip.first_segment) + clip.segment_count > layout.segments.size())
      return make_error(ErrorCode::invalid_argument, name + ": segment range beyond the segment table");
    uint64_t next_frame = 0;
    for (uint32_t s = clip.first_segment; s < clip.first_segment + clip.segment_count; ++s) {
      const SegmentInfo& segment = layout.segments[s];
      if (segment.clip != c || segment.first_frame != next_frame || segment.frame_count == 0)
        return make_error(ErrorCode::invalid_argument,
                          name + ": segment " + std::to_string(s) + " does not continue the clip's frames");
      next_frame += segment.frame_count;
    }
    if (next_frame != clip.frame_count)
      return make_error(ErrorCode::invalid_argument, name + ": segments cover " + std::to_string(next_frame) +
                                                         " frames, the clip has " + std::to_string(clip.frame_count));
  }
  return {};
}

}  // namespace

struct Streamer::State {
  std::shared_ptr<const SegmentSource> source;
  StreamerOptions options;

  mutable std::mutex mutex;
  std::condition_variable wake;  // the decode thread waits on it
  std::condition_variable idle;  // wait_idle() waits on it

  struct Slot {
    std::shared_ptr<const DecodedSegment> data;  // null: not resident
    uint64_t last_use = 0;
    int32_t wanted_rank = -1;  // position in `wanted`, -1 if no instance needs it
    bool failed = false;       // decode failed while wanted: not retried until it leaves `wanted`
    bool over_budget = false;  // did not fit: retried when the wanted set changes
  };
  std::vector<Slot> slots;
  std::vector<uint32_t> wanted;  // priority order
  uint32_t in_flight = kNone;
  uint64_t clock = 0;
  bool stop = false;
  Stats stats;

  std::thread worker;

  const StreamLayout& layout() const { return source->layout(); }

  // The first wanted segment the thread should decode, or kNone.
  uint32_t next_to_decode() const {
    for (uint32_t segment : wanted) {
      const Slot& slot = slots[segment];
      if (!slot.data && !slot.failed && !slot.over_budget && segment != in_flight) return segment;
    }
    return kNone;
  }

  void drop(uint32_t segment) {
    Slot& slot = slots[segment];
    stats.resident_bytes -= layout().decoded_bytes(segment);
    stats.resident_segments -= 1;
    slot.data.reset();
    stats.evicted += 1;
  }

  // Evicts until `bytes` more fit the budget: unused segments first (least recently used), then
  // wanted segments ranked after `rank` (furthest in the future first). False if it cannot fit,
  // and then it evicts nothing (a segment that stays out must not cost others their place).
  bool make_room(uint64_t bytes, int32_t rank) {
    const uint64_t budget = options.memory_budget_bytes;
    if (bytes > budget) return false;
    if (stats.resident_bytes + bytes <= budget) return true;
    uint64_t evictable = 0;
    for (uint32_t s = 0; s < slots.size(); ++s)
      if (slots[s].data && (slots[s].wanted_rank < 0 || slots[s].wanted_rank > rank)) evictable += layout().decoded_bytes(s);
    if (stats.resident_bytes - evictable + bytes > budget) return false;
    while (stats.resident_bytes + bytes > budget) {
      uint32_t victim = kNone;
      for (uint32_t s = 0; s < slots.size(); ++s) {
        const Slot& slot = slots[s];
        if (!slot.data || slot.wanted_rank >= 0) continue;
        if (victim == kNone || slot.last_use < slots[victim].last_use) victim = s;
      }
      if (victim == kNone) {
        for (uint32_t s = 0; s < slots.size(); ++s) {
          const Slot& slot = slots[s];
          if (!slot.data || slot.wanted_rank <= rank) continue;
          if (victim == kNone || slot.wanted_rank > slots[victim].wanted_rank) victim = s;
        }
      }
      if (victim == kNone) return false;  // not reached: the victims were counted above
      drop(victim);
    }
    return true;
  }

  void insert(uint32_t segment, std::shared_ptr<const DecodedSegment> data) {
    Slot& slot = slots[segment];
    slot.data = std::move(data);
    slot.last_use = ++clock;
    stats.resident_bytes += layout().decoded_bytes(segment);
    stats.resident_segments += 1;
    stats.peak_resident_bytes = std::max(stats.peak_resident_bytes, stats.resident_bytes);
  }

  // The source's decode(); an exception it throws (a source written with exceptions, or
  // bad_alloc) becomes an error: one escaping the decode thread would end the process.
  Result<DecodedSegment> decode_without_throwing(uint32_t segment) const {
    try {
      return source->decode(segment);
    } catch (const std::bad_alloc&) {
      return make_error(ErrorCode::out_of_memory, "out of memory while decoding");
    } catch (const std::exception& e) {
      return make_error(ErrorCode::internal, std::string("the segment source threw: ") + e.what());
    } catch (...) {
      return make_error(ErrorCode::internal, "the segment source threw");
    }
  }

  void run() {
    std::unique_lock lock(mutex);
    while (!stop) {
      const uint32_t segment = next_to_decode();
      if (segment == kNone) {
        idle.notify_all();
        wake.wait(lock);
        continue;
      }
      const uint64_t bytes = layout().decoded_bytes(segment);
      if (!make_room(bytes, slots[segment].wanted_rank)) {
        slots[segment].over_budget = true;
        stats.over_budget += 1;
        continue;
      }
      in_flight = segment;
      lock.unlock();
      Result<DecodedSegment> decoded = decode_without_throwing(segment);
      std::shared_ptr<const DecodedSegment> data;
      if (decoded) {
        try {
          data = std::make_shared<const DecodedSegment>(std::move(decoded.value()));
        } catch (const std::bad_alloc&) {
          decoded = make_error(ErrorCode::out_of_memory, "no memory for the decoded segment");
        }
      }
      lock.lock();
      in_flight = kNone;
      if (stop) {
        stats.abandoned += 1;
        break;
      }
      Slot& slot = slots[segment];
      if (!decoded) {
        if (slot.wanted_rank >= 0) slot.failed = true;
        stats.decode_failures += 1;
        stats.last_error = "segment " + std::to_string(segment) + ": " + decoded.error().describe();
        continue;
      }
      if (slot.data) continue;  // decode_now() made it resident meanwhile
      const bool shape_ok = data->vertex_count == layout().vertex_count &&
                            data->frame_count == layout().segments[segment].frame_count &&
                            data->basis_count == layout().segments[segment].basis_count;
      if (!shape_ok) {
        if (slot.wanted_rank >= 0) slot.failed = true;
        stats.decode_failures += 1;
        stats.last_error = "segment " + std::to_string(segment) + ": decoded shape differs from the layout";
        continue;
      }
      // Wanted no more (a seek happened meanwhile), or the budget changed hands: drop it.
      if (slot.wanted_rank < 0 || !make_room(bytes, slot.wanted_rank)) {
        stats.abandoned += 1;
        continue;
      }
      insert(segment, std::move(data));
      stats.decoded += 1;
    }
    idle.notify_all();
  }
};

Result<std::unique_ptr<Streamer>> Streamer::create(std::shared_ptr<const SegmentSource> source,
                                                   const StreamerOptions& options) {
  if (!source) return make_error(ErrorCode::invalid_argument, "streamer: null segment source");
  CODDYAC_TRY(check_layout(source->layout()));
  auto state = std::make_unique<State>();
  state->source = std::move(source);
  state->options = options;
  state->slots.resize(state->layout().segments.size());
  State* raw = state.get();
  std::unique_ptr<Streamer> streamer(new Streamer(std::move(state)));
  raw->worker = std::thread([raw] { raw->run(); });
  return streamer;
}

Streamer::Streamer(std::unique_ptr<State> state) : state_(std::move(state)) {}

Streamer::~Streamer() {
  {
    std::lock_guard lock(state_->mutex);
    state_->stop = true;
  }
  state_->wake.notify_all();
  if (state_->worker.joinable()) state_->worker.join();
}

void Streamer::set_positions(std::span<const PlaybackPosition> positions) {
  const StreamLayout& layout = state_->layout();
  // Merge the instances' lists by rank: everyone's current segment before anyone's prefetch.
  std::vector<std::vector<uint32_t>> lists;
  lists.reserve(positions.size());
  size_t longest = 0;
  for (const PlaybackPosition& position : positions) {
    lists.push_back(segments_in_window(layout, position, state_->options.prefetch_seconds));
    longest = std::max(longest, lists.back().size());
  }
  std::vector<uint32_t> wanted;
  std::vector<uint8_t> seen(layout.segments.size(), 0);
  for (size_t rank = 0; rank < longest; ++rank)
    for (const std::vector<uint32_t>& list : lists)
      if (rank < list.size() && !seen[list[rank]]) {
        seen[list[rank]] = 1;
        wanted.push_back(list[rank]);
      }

  std::lock_guard lock(state_->mutex);
  State& s = *state_;
  const bool changed = wanted != s.wanted;
  ++s.clock;
  for (uint32_t segment : s.wanted) s.slots[segment].wanted_rank = -1;
  for (uint32_t i = 0; i < wanted.size(); ++i) {
    State::Slot& slot = s.slots[wanted[i]];
    slot.wanted_rank = int32_t(i);
    slot.last_use = s.clock;
  }
  for (uint32_t segment = 0; segment < s.slots.size(); ++segment) {
    State::Slot& slot = s.slots[segment];
    if (slot.wanted_rank < 0) slot.failed = false;
    if (changed) slot.over_budget = false;
    if (slot.wanted_rank < 0 && slot.data && !s.options.keep_unused) s.drop(segment);
  }
  s.wanted = std::move(wanted);
  s.stats.wanted_segments = uint32_t(s.wanted.size());
  if (changed) s.wake.notify_one();
}

std::shared_ptr<const DecodedSegment> Streamer::acquire(uint32_t segment) {
  std::lock_guard lock(state_->mutex);
  State& s = *state_;
  if (segment >= s.slots.size() || !s.slots[segment].data) {
    s.stats.acquire_misses += 1;
    return nullptr;
  }
  s.stats.acquire_hits += 1;
  s.slots[segment].last_use = ++s.clock;
  return s.slots[segment].data;
}

std::shared_ptr<const DecodedSegment> Streamer::peek(uint32_t segment) const {
  std::lock_guard lock(state_->mutex);
  if (segment >= state_->slots.size()) return nullptr;
  return state_->slots[segment].data;
}

Result<std::shared_ptr<const DecodedSegment>> Streamer::decode_now(uint32_t segment) {
  if (segment >= state_->layout().segments.size())
    return make_error(ErrorCode::invalid_argument, "segment " + std::to_string(segment) + " out of range");
  if (std::shared_ptr<const DecodedSegment> resident = peek(segment)) return resident;  // not a render-thread acquire
  Result<DecodedSegment> decoded = state_->decode_without_throwing(segment);
  if (!decoded) return decoded.error();
  const StreamLayout& layout = state_->layout();
  if (decoded->vertex_count != layout.vertex_count || decoded->frame_count != layout.segments[segment].frame_count ||
      decoded->basis_count != layout.segments[segment].basis_count)
    return make_error(ErrorCode::corrupt, "segment " + std::to_string(segment) + ": decoded shape differs from the layout");
  auto data = std::make_shared<const DecodedSegment>(std::move(decoded.value()));
  std::lock_guard lock(state_->mutex);
  State& s = *state_;
  if (s.slots[segment].data) return s.slots[segment].data;
  const int32_t rank = s.slots[segment].wanted_rank >= 0 ? s.slots[segment].wanted_rank : std::numeric_limits<int32_t>::max();
  // Kept resident if it fits, and if it is wanted or unused segments are kept.
  if ((rank != std::numeric_limits<int32_t>::max() || s.options.keep_unused) &&
      s.make_room(layout.decoded_bytes(segment), rank)) {
    s.insert(segment, data);
    // make_room may have evicted wanted segments ranked after this one: the thread decodes them
    // again (asleep, it would not know).
    s.wake.notify_one();
  }
  return data;
}

bool Streamer::wait_idle(double timeout_seconds) {
  std::unique_lock lock(state_->mutex);
  State& s = *state_;
  auto done = [&] { return s.stop || (s.in_flight == kNone && s.next_to_decode() == kNone); };
  // Beyond a year (or infinite) waits without a deadline: the conversion of such a duration to
  // the clock's integer nanoseconds would overflow.
  if (timeout_seconds > kLongestTimedWait) {
    s.idle.wait(lock, done);
    return true;
  }
  return s.idle.wait_for(lock, std::chrono::duration<double>(std::max(0.0, timeout_seconds)), done);  // NaN: 0
}

Streamer::Stats Streamer::stats() const {
  std::lock_guard lock(state_->mutex);
  return state_->stats;
}

const StreamLayout& Streamer::layout() const { return state_->layout(); }
const StreamerOptions& Streamer::options() const { return state_->options; }

}  // namespace coddyac
