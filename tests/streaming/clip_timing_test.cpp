// The time model of streamer.h: wrapping/clamping, the frames a time blends (also across a
// segment boundary), and the segments a prefetch window covers in either direction.
#include <coddyac/streamer.h>

#include <gtest/gtest.h>

#include "streaming/synthetic_source.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace coddyac {
namespace {

// One clip of 4 segments of 10 frames at 10 fps: duration (40 - 1) / 10 = 3.9 s.
const StreamLayout kLayout = test::make_layout(4, {{10, 10, 10, 10}, {5}});

TEST(ClipTiming, LoopingWrapsAndOnceClamps) {
  EXPECT_DOUBLE_EQ(normalize_clip_time(kLayout, 0, 1.0, true), 1.0);
  EXPECT_NEAR(normalize_clip_time(kLayout, 0, 3.9 + 0.5, true), 0.5, 1e-12);
  EXPECT_NEAR(normalize_clip_time(kLayout, 0, -0.5, true), 3.4, 1e-12);
  EXPECT_DOUBLE_EQ(normalize_clip_time(kLayout, 0, 10.0, false), 3.9);
  EXPECT_DOUBLE_EQ(normalize_clip_time(kLayout, 0, -1.0, false), 0.0);
  EXPECT_DOUBLE_EQ(normalize_clip_time(kLayout, 7, 1.0, true), 0.0) << "bad clip";
  const double infinity = std::numeric_limits<double>::infinity();
  EXPECT_DOUBLE_EQ(normalize_clip_time(kLayout, 0, infinity, false), 3.9) << "the end";
  EXPECT_DOUBLE_EQ(normalize_clip_time(kLayout, 0, -infinity, false), 0.0);
  EXPECT_DOUBLE_EQ(normalize_clip_time(kLayout, 0, infinity, true), 0.0);
  EXPECT_DOUBLE_EQ(normalize_clip_time(kLayout, 0, std::nan(""), false), 0.0);
}

TEST(ClipTiming, SampleBlendsNeighbourFramesAcrossSegments) {
  Result<FrameSample> exact = sample_clip(kLayout, 0, 1.2, false);
  ASSERT_TRUE(exact.ok());
  EXPECT_EQ(exact->segment0, 1u);
  EXPECT_EQ(exact->frame0, 2u);
  EXPECT_NEAR(exact->weight, 0.0f, 1e-5f);

  Result<FrameSample> boundary = sample_clip(kLayout, 0, 0.925, false);  // frame 9.25
  ASSERT_TRUE(boundary.ok());
  EXPECT_EQ(boundary->segment0, 0u);
  EXPECT_EQ(boundary->frame0, 9u);
  EXPECT_EQ(boundary->segment1, 1u);
  EXPECT_EQ(boundary->frame1, 0u);
  EXPECT_NEAR(boundary->weight, 0.25f, 1e-5f);

  Result<FrameSample> end = sample_clip(kLayout, 0, 100.0, false);
  ASSERT_TRUE(end.ok());
  EXPECT_EQ(end->segment0, 3u);
  EXPECT_EQ(end->frame0, 9u);
  EXPECT_EQ(end->weight, 0.0f);

  Result<FrameSample> second_clip = sample_clip(kLayout, 1, 0.15, false);
  ASSERT_TRUE(second_clip.ok());
  EXPECT_EQ(second_clip->segment0, 4u);
  EXPECT_EQ(second_clip->frame0, 1u);

  EXPECT_FALSE(sample_clip(kLayout, 2, 0.0, false).ok());
  StreamLayout broken = kLayout;
  broken.segments[2].first_frame = 25;  // frames 20..24 belong to no segment
  EXPECT_FALSE(sample_clip(broken, 0, 2.2, false).ok());
}

TEST(ClipTiming, WindowFollowsDirectionAndWraps) {
  using V = std::vector<uint32_t>;
  EXPECT_EQ(segments_in_window(kLayout, {0, 0.1, 1.0f, true}, 0.0), V({0}));
  EXPECT_EQ(segments_in_window(kLayout, {0, 0.1, 1.0f, true}, 1.5), V({0, 1}));  // frames 1..16
  EXPECT_EQ(segments_in_window(kLayout, {0, 0.6, 1.0f, true}, 1.5), V({0, 1, 2}));  // frames 6..21
  EXPECT_EQ(segments_in_window(kLayout, {0, 0.6, 2.0f, true}, 1.5), V({0, 1, 2, 3})) << "speed scales the window";
  EXPECT_EQ(segments_in_window(kLayout, {0, 3.5, 1.0f, true}, 1.0), V({3, 0})) << "wraps when looping";
  EXPECT_EQ(segments_in_window(kLayout, {0, 3.5, 1.0f, false}, 1.0), V({3})) << "stops at the end otherwise";
  EXPECT_EQ(segments_in_window(kLayout, {0, 1.5, -1.0f, true}, 1.0), V({1, 0})) << "backwards";
  EXPECT_EQ(segments_in_window(kLayout, {0, 0.2, -1.0f, true}, 1.0), V({0, 3})) << "backwards wrap";
  EXPECT_EQ(segments_in_window(kLayout, {0, 0.95, 1.0f, true}, 0.0), V({0, 1})) << "the blend partner";
  EXPECT_EQ(segments_in_window(kLayout, {0, 0.0, 1.0f, true}, 1e9), V({0, 1, 2, 3})) << "no duplicates";
  EXPECT_TRUE(segments_in_window(kLayout, {5, 0.0, 1.0f, true}, 1.0).empty());
  EXPECT_EQ(segments_in_window(kLayout, {0, 0.1, std::nanf(""), true}, 1.0), V({0})) << "NaN speed: standing still";
  // The next lap starts at this lap's last frame: from frame 38.5, 1.04 s reach frame 9.9 of the
  // next lap, which blends in segment 1.
  EXPECT_EQ(segments_in_window(kLayout, {0, 3.85, 1.0f, true}, 1.04), V({3, 0, 1})) << "second segment of the next lap";
}

// Property: every segment that playback samples within the window (stepped finely through it,
// in either direction, looping or not) is in segments_in_window's answer, once.
TEST(ClipTiming, WindowHoldsEverySegmentPlaybackSamples) {
  const StreamLayout layout = test::make_layout(4, {{10, 3, 7, 1, 10}, {1}, {6, 6}});
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 3000; ++trial) {
    PlaybackPosition position;
    position.clip = rng() % 3;
    position.loop = rng() % 2 == 0;
    position.speed = float((rng() % 2 ? 1.0 : -1.0) * (0.25 + 2.0 * unit(rng)));
    position.time_seconds = -5.0 + 15.0 * unit(rng);
    const double window = 3.0 * unit(rng);
    const std::vector<uint32_t> wanted = segments_in_window(layout, position, window);
    std::vector<uint32_t> sorted = wanted;
    std::sort(sorted.begin(), sorted.end());
    ASSERT_TRUE(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end()) << "duplicates";
    const double played = window * std::fabs(position.speed);
    const double direction = position.speed < 0.0f ? -1.0 : 1.0;
    const double start = normalize_clip_time(layout, position.clip, position.time_seconds, position.loop);
    for (double t = 0.0; t <= played; t += 0.002) {
      Result<FrameSample> sample = sample_clip(layout, position.clip, start + direction * t, position.loop);
      ASSERT_TRUE(sample.ok());
      for (uint32_t segment : {sample->segment0, sample->segment1})
        ASSERT_TRUE(std::find(wanted.begin(), wanted.end(), segment) != wanted.end())
            << "clip " << position.clip << " time " << position.time_seconds << " speed " << position.speed << " loop "
            << position.loop << " window " << window << ": segment " << segment << " played at +" << t << " s";
    }
  }
}

}  // namespace
}  // namespace coddyac
