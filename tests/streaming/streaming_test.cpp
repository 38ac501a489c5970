// The Streamer under concurrency (built with ThreadSanitizer in CI). Properties: instances that
// seek at random while the decode thread runs always get either nothing or the right segment;
// the resident bytes never exceed the budget; prefetched segments are handed out while the
// decode thread is stuck in a decode (acquire never waits on decoding); shutdown with a decode
// in flight joins cleanly; failures are reported, not retried in a loop.
#include <coddyac/streamer.h>

#include <gtest/gtest.h>

#include "streaming/synthetic_source.h"

#include <limits>
#include <random>
#include <stdexcept>
#include <thread>

namespace coddyac {
namespace {

using test::SyntheticSource;

std::unique_ptr<Streamer> make_streamer(std::shared_ptr<const SegmentSource> source, const StreamerOptions& options = {}) {
  Result<std::unique_ptr<Streamer>> created = Streamer::create(std::move(source), options);
  EXPECT_TRUE(created.ok()) << (created ? "" : created.error().describe());
  return created ? std::move(created.value()) : nullptr;
}

TEST(Streamer, PrefetchedWindowBecomesResident) {
  auto source = std::make_shared<SyntheticSource>(test::make_layout(50, {{8, 8, 8, 8, 8}}));
  StreamerOptions options;
  options.prefetch_seconds = 1.0;  // 10 frames at 10 fps
  std::unique_ptr<Streamer> streamer = make_streamer(source, options);
  ASSERT_TRUE(streamer);
  const PlaybackPosition position{0, 0.5, 1.0f, true};
  streamer->set_positions(std::span(&position, 1));
  ASSERT_TRUE(streamer->wait_idle(10.0));
  // Frames 5..15 and the blend partner 16: segments 0, 1 and 2.
  const std::vector<uint32_t> window = segments_in_window(streamer->layout(), position, options.prefetch_seconds);
  EXPECT_EQ(window, std::vector<uint32_t>({0, 1, 2}));
  for (uint32_t segment : window) {
    std::shared_ptr<const DecodedSegment> data = streamer->acquire(segment);
    ASSERT_TRUE(data) << "segment " << segment;
    EXPECT_EQ(data->mean[0], float(segment));
  }
  EXPECT_FALSE(streamer->peek(3)) << "outside the window";
  EXPECT_FALSE(streamer->peek(4)) << "outside the window";
  const Streamer::Stats stats = streamer->stats();
  EXPECT_EQ(stats.decoded, window.size());
  EXPECT_EQ(stats.acquire_misses, 0u);
  EXPECT_EQ(source->peak_concurrent(), 1);
}

TEST(Streamer, RandomSeeksOfManyInstancesRespectTheBudget) {
  // Three clips, 18 segments; the budget holds 6 of them.
  auto layout = test::make_layout(200, {{6, 6, 6, 6, 6, 6, 6, 6}, {4, 4, 4, 4, 4}, {10, 10, 10, 10, 10}}, 3);
  auto source = std::make_shared<SyntheticSource>(layout);
  uint64_t largest = 0;
  for (uint32_t s = 0; s < layout.segments.size(); ++s) largest = std::max(largest, layout.decoded_bytes(s));
  StreamerOptions options;
  options.memory_budget_bytes = 6 * largest;
  options.prefetch_seconds = 0.5;
  std::unique_ptr<Streamer> streamer = make_streamer(source, options);
  ASSERT_TRUE(streamer);

  std::mt19937 rng(1234);
  std::vector<PlaybackPosition> positions(4);
  for (int step = 0; step < 400; ++step) {
    for (PlaybackPosition& p : positions) {
      if (rng() % 16 == 0) {  // seek (and sometimes switch clip or direction)
        p.clip = rng() % 3;
        p.time_seconds = std::uniform_real_distribution<double>(0.0, 5.0)(rng);
        p.speed = rng() % 4 == 0 ? -1.0f : 1.0f;
      } else {
        p.time_seconds += 0.05 * p.speed;
      }
    }
    streamer->set_positions(positions);
    for (const PlaybackPosition& p : positions) {
      Result<FrameSample> sample = sample_clip(layout, p.clip, p.time_seconds, p.loop);
      ASSERT_TRUE(sample.ok());
      for (uint32_t segment : {sample->segment0, sample->segment1}) {
        std::shared_ptr<const DecodedSegment> data = streamer->acquire(segment);
        if (!data) continue;  // not ready yet: the caller shows its previous frame
        ASSERT_EQ(data->mean[0], float(segment));
        ASSERT_EQ(data->frame_count, layout.segments[segment].frame_count);
      }
    }
    ASSERT_LE(streamer->stats().resident_bytes, options.memory_budget_bytes);
    if (step % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(streamer->wait_idle(10.0));
  const Streamer::Stats stats = streamer->stats();
  EXPECT_LE(stats.peak_resident_bytes, options.memory_budget_bytes);
  EXPECT_GT(stats.decoded, 0u);
  EXPECT_GT(stats.acquire_hits, 0u);
  EXPECT_EQ(stats.decode_failures, 0u);
  // Once idle, every wanted segment of the final positions is resident (they fit the budget).
  for (const PlaybackPosition& p : positions) {
    Result<FrameSample> sample = sample_clip(layout, p.clip, p.time_seconds, p.loop);
    ASSERT_TRUE(sample.ok());
    EXPECT_TRUE(streamer->peek(sample->segment0));
  }
}

TEST(Streamer, AcquireNeverWaitsOnAnInFlightDecode) {
  auto layout = test::make_layout(30, {{5, 5, 5, 5}});
  auto source = std::make_shared<SyntheticSource>(layout);
  StreamerOptions options;
  options.prefetch_seconds = 0.4;  // segments 0 and 1 from t = 0
  std::unique_ptr<Streamer> streamer = make_streamer(source, options);
  ASSERT_TRUE(streamer);
  PlaybackPosition position{0, 0.0, 1.0f, false};
  streamer->set_positions(std::span(&position, 1));
  ASSERT_TRUE(streamer->wait_idle(10.0));
  ASSERT_TRUE(streamer->peek(0) && streamer->peek(1));

  // Move on: segment 2 is now wanted, and its decode blocks inside the source.
  source->gate(2);
  position.time_seconds = 0.8;
  streamer->set_positions(std::span(&position, 1));
  source->wait_until_blocked(1);
  // The decode thread is stuck; the prefetched segment is still handed out (a wait here would
  // deadlock the test), the missing one is reported as a miss.
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(streamer->acquire(1));
  EXPECT_FALSE(streamer->acquire(2));
  EXPECT_EQ(streamer->stats().acquire_misses, 1u);
  EXPECT_FALSE(streamer->wait_idle(0.0));
  source->ungate_all();
  ASSERT_TRUE(streamer->wait_idle(10.0));
  EXPECT_TRUE(streamer->acquire(2));
}

TEST(Streamer, ShutdownWithDecodeInFlightJoins) {
  auto layout = test::make_layout(30, {{5, 5, 5}});
  auto source = std::make_shared<SyntheticSource>(layout);
  source->gate(0);
  {
    std::unique_ptr<Streamer> streamer = make_streamer(source);
    ASSERT_TRUE(streamer);
    const PlaybackPosition position{0, 0.0, 1.0f, true};
    streamer->set_positions(std::span(&position, 1));
    source->wait_until_blocked(1);
    // Release the decode from another thread while the destructor is already waiting.
    std::thread releaser([&] {
      // Long enough for the destructor to have set `stop` on a loaded machine (were it later, the
      // thread would go on to the next segment and the count below be 2 or 3).
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      source->ungate_all();
    });
    streamer.reset();  // joins: returns only after the in-flight decode ended
    releaser.join();
  }
  EXPECT_EQ(source->decodes(), 1) << "nothing decoded after shutdown began";
}

TEST(Streamer, SegmentsBeyondTheBudgetAreSkippedAndUnusedOnesEvicted) {
  auto layout = test::make_layout(100, {{10, 10, 10, 10}});
  auto source = std::make_shared<SyntheticSource>(layout);
  StreamerOptions options;
  options.memory_budget_bytes = 2 * layout.decoded_bytes(0);
  options.prefetch_seconds = 10.0;  // wants all four
  std::unique_ptr<Streamer> streamer = make_streamer(source, options);
  ASSERT_TRUE(streamer);
  PlaybackPosition position{0, 0.0, 1.0f, false};
  streamer->set_positions(std::span(&position, 1));
  ASSERT_TRUE(streamer->wait_idle(10.0));
  Streamer::Stats stats = streamer->stats();
  EXPECT_EQ(stats.resident_segments, 2u);
  EXPECT_GT(stats.over_budget, 0u);
  EXPECT_TRUE(streamer->peek(0) && streamer->peek(1)) << "nearest first";

  // Seek to the end without prefetch: the old segments become unused and make room.
  streamer.reset();
  options.prefetch_seconds = 0.0;
  streamer = make_streamer(source, options);
  position.time_seconds = 0.0;
  streamer->set_positions(std::span(&position, 1));
  ASSERT_TRUE(streamer->wait_idle(10.0));
  position.time_seconds = 1.5;
  streamer->set_positions(std::span(&position, 1));
  ASSERT_TRUE(streamer->wait_idle(10.0));
  position.time_seconds = 3.5;
  streamer->set_positions(std::span(&position, 1));
  ASSERT_TRUE(streamer->wait_idle(10.0));
  stats = streamer->stats();
  EXPECT_TRUE(streamer->peek(3));
  EXPECT_TRUE(streamer->peek(1)) << "kept as cache (budget 2)";
  EXPECT_FALSE(streamer->peek(0)) << "least recently used, evicted";
  EXPECT_GE(stats.evicted, 1u);
  EXPECT_LE(stats.peak_resident_bytes, options.memory_budget_bytes);
}

TEST(Streamer, FailedDecodeIsReportedOnce) {
  auto layout = test::make_layout(10, {{5, 5}});
  auto source = std::make_shared<SyntheticSource>(layout);
  source->fail(1);
  StreamerOptions options;
  options.prefetch_seconds = 2.0;
  std::unique_ptr<Streamer> streamer = make_streamer(source, options);
  ASSERT_TRUE(streamer);
  const PlaybackPosition position{0, 0.0, 1.0f, false};
  for (int i = 0; i < 5; ++i) {
    streamer->set_positions(std::span(&position, 1));
    ASSERT_TRUE(streamer->wait_idle(10.0));
  }
  const Streamer::Stats stats = streamer->stats();
  EXPECT_EQ(stats.decode_failures, 1u);
  EXPECT_NE(stats.last_error.find("synthetic failure"), std::string::npos);
  EXPECT_TRUE(streamer->peek(0));
  EXPECT_FALSE(streamer->peek(1));
  EXPECT_FALSE(streamer->decode_now(1).ok());
  EXPECT_TRUE(streamer->decode_now(0).ok());
}

TEST(Streamer, SegmentThatCannotFitEvictsNothing) {
  // Small A, large X, small B; the budget holds X alone, or A and B, but not A and X.
  auto layout = test::make_layout(10, {{1, 40, 1}});
  auto source = std::make_shared<SyntheticSource>(layout);
  StreamerOptions options;
  options.memory_budget_bytes = layout.decoded_bytes(1) + layout.decoded_bytes(0) / 2;
  options.prefetch_seconds = 10.0;
  std::unique_ptr<Streamer> streamer = make_streamer(source, options);
  ASSERT_TRUE(streamer);
  PlaybackPosition position{0, 4.1, 1.0f, false};  // the last frame: B alone
  streamer->set_positions(std::span(&position, 1));
  ASSERT_TRUE(streamer->wait_idle(10.0));
  ASSERT_TRUE(streamer->peek(2));
  position.time_seconds = 0.0;  // wants A, X, B in that order
  streamer->set_positions(std::span(&position, 1));
  ASSERT_TRUE(streamer->wait_idle(10.0));
  EXPECT_TRUE(streamer->peek(0));
  EXPECT_FALSE(streamer->peek(1)) << "does not fit beside A";
  EXPECT_TRUE(streamer->peek(2)) << "kept: evicting it would not have made room for X";
  const Streamer::Stats stats = streamer->stats();
  EXPECT_EQ(stats.evicted, 0u);
  EXPECT_GE(stats.over_budget, 1u);
  EXPECT_EQ(source->decodes(), 2) << "B decoded once";
  // The same for decode_now: X is handed out, but does not push B out.
  ASSERT_TRUE(streamer->decode_now(1).ok());
  EXPECT_TRUE(streamer->peek(0) && streamer->peek(2));
  EXPECT_FALSE(streamer->peek(1));
}

TEST(Streamer, DecodeNowKeepsAnUnwantedSegmentOnlyWhenUnusedOnesAreKept) {
  auto layout = test::make_layout(10, {{5, 5}});
  for (bool keep_unused : {false, true}) {
    auto source = std::make_shared<SyntheticSource>(layout);
    StreamerOptions options;
    options.keep_unused = keep_unused;
    std::unique_ptr<Streamer> streamer = make_streamer(source, options);
    ASSERT_TRUE(streamer);
    ASSERT_TRUE(streamer->decode_now(1).ok());
    EXPECT_EQ(bool(streamer->peek(1)), keep_unused);
    EXPECT_EQ(streamer->stats().acquire_misses + streamer->stats().acquire_hits, 0u) << "decode_now is not an acquire";
  }
}

TEST(Streamer, WaitIdleWithoutTimeoutWaits) {
  auto layout = test::make_layout(10, {{5, 5}});
  auto source = std::make_shared<SyntheticSource>(layout);
  source->gate(0);
  std::unique_ptr<Streamer> streamer = make_streamer(source);
  ASSERT_TRUE(streamer);
  const PlaybackPosition position{0, 0.0, 1.0f, false};
  streamer->set_positions(std::span(&position, 1));
  source->wait_until_blocked(1);
  std::thread releaser([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    source->ungate_all();
  });
  // An infinite (or very long) timeout must wait, not overflow the clock into the past.
  EXPECT_TRUE(streamer->wait_idle(std::numeric_limits<double>::infinity()));
  EXPECT_TRUE(streamer->peek(0));
  EXPECT_TRUE(streamer->wait_idle(1e30));
  EXPECT_TRUE(streamer->wait_idle(std::numeric_limits<double>::quiet_NaN())) << "idle already";
  releaser.join();
}

// A source that throws instead of returning an error.
class ThrowingSource final : public SegmentSource {
 public:
  explicit ThrowingSource(StreamLayout layout) : inner_(std::move(layout)) {}
  const StreamLayout& layout() const override { return inner_.layout(); }
  Result<DecodedSegment> decode(uint32_t segment) const override {
    if (segment == 1) throw std::runtime_error("thrown by the source");
    return inner_.decode(segment);
  }

 private:
  SyntheticSource inner_;
};

TEST(Streamer, ExceptionFromTheSourceIsAFailedDecode) {
  auto source = std::make_shared<ThrowingSource>(test::make_layout(10, {{5, 5}}));
  StreamerOptions options;
  options.prefetch_seconds = 2.0;
  std::unique_ptr<Streamer> streamer = make_streamer(source, options);
  ASSERT_TRUE(streamer);
  const PlaybackPosition position{0, 0.0, 1.0f, false};
  streamer->set_positions(std::span(&position, 1));
  ASSERT_TRUE(streamer->wait_idle(10.0));
  const Streamer::Stats stats = streamer->stats();
  EXPECT_EQ(stats.decode_failures, 1u);
  EXPECT_NE(stats.last_error.find("thrown by the source"), std::string::npos) << stats.last_error;
  EXPECT_TRUE(streamer->peek(0));
  Result<std::shared_ptr<const DecodedSegment>> now = streamer->decode_now(1);
  ASSERT_FALSE(now.ok());
  EXPECT_EQ(now.error().code, ErrorCode::internal);
}

TEST(Streamer, RefusesInconsistentLayouts) {
  auto layout = test::make_layout(10, {{5, 5}});
  layout.segments[1].first_frame = 6;
  EXPECT_FALSE(Streamer::create(std::make_shared<SyntheticSource>(layout)).ok());
  layout = test::make_layout(10, {{5, 5}});
  layout.clips[0].frame_count = 11;
  EXPECT_FALSE(Streamer::create(std::make_shared<SyntheticSource>(layout)).ok());
  layout = test::make_layout(10, {{5, 5}});
  layout.clips[0].segment_count = 3;
  EXPECT_FALSE(Streamer::create(std::make_shared<SyntheticSource>(layout)).ok());
  EXPECT_FALSE(Streamer::create(nullptr).ok());
}

}  // namespace
}  // namespace coddyac
