// The time model of streamer.h: wrapping/clamping, the frames a time blends (also across a
// segment boundary), and the segments a prefetch window covers in either direction.
#include <coddyac/streamer.h>

#include <gtest/gtest.h>

#include "streaming/synthetic_source.h"

#include <algorithm>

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
}

}  // namespace
}  // namespace coddyac
