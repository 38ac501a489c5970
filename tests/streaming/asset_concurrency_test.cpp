// One Asset used from several threads at once (asset.h: its const methods may be), and a Streamer
// playing it: every concurrent decode gives the bytes a lone decode gives. Built with
// ThreadSanitizer in CI (the streaming label), which checks the decoders' shared state (the
// asset's mapping, the per-thread scratch, the shared prediction plan) for races.
#include <coddyac/asset.h>
#include <coddyac/streamer.h>

#include <gtest/gtest.h>

#include <string>
#include <thread>
#include <vector>

namespace coddyac {
namespace {

// A committed asset of two clips and three segments (the fuzz seeds' textured_two_clips.cmp).
const std::string kAssetPath = std::string(CODDYAC_SOURCE_DIR) + "/tests/fuzz/corpus/asset/textured_two_clips.cmp";

TEST(AssetConcurrency, SegmentsDecodedFromSeveralThreadsMatchALoneDecode) {
  Result<Asset> asset = Asset::open_file(kAssetPath);
  ASSERT_TRUE(asset.ok()) << asset.error().describe();
  Result<Topology> topology = asset->decode_topology();
  ASSERT_TRUE(topology.ok()) << topology.error().describe();
  const uint32_t segments = uint32_t(asset->segments().size());
  ASSERT_GE(segments, 2u);
  std::vector<DecodedSegment> alone;
  for (uint32_t s = 0; s < segments; ++s) {
    Result<DecodedSegment> decoded = asset->decode_segment(s, *topology);
    ASSERT_TRUE(decoded.ok()) << decoded.error().describe();
    alone.push_back(std::move(*decoded));
  }
  constexpr int kThreads = 4;
  std::vector<int> mismatches(kThreads, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int round = 0; round < 3; ++round)
        for (uint32_t i = 0; i < segments; ++i) {
          const uint32_t s = (i + uint32_t(t)) % segments;  // threads on different segments at once
          Result<DecodedSegment> decoded = asset->decode_segment(s, *topology);
          if (!decoded || decoded->coefficients != alone[s].coefficients || decoded->basis != alone[s].basis ||
              decoded->mean != alone[s].mean)
            ++mismatches[size_t(t)];
        }
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (int t = 0; t < kThreads; ++t) EXPECT_EQ(mismatches[size_t(t)], 0) << "thread " << t;
}

TEST(AssetConcurrency, StreamerPlaysTheAssetWhileAnotherThreadDecodes) {
  Result<Asset> asset = Asset::open_file(kAssetPath);
  ASSERT_TRUE(asset.ok()) << asset.error().describe();
  Result<std::shared_ptr<AssetSegmentSource>> source = AssetSegmentSource::create(*asset);
  ASSERT_TRUE(source.ok()) << source.error().describe();
  StreamerOptions options;
  options.prefetch_seconds = 10.0;  // every segment of the clip
  Result<std::unique_ptr<Streamer>> streamer = Streamer::create(*source, options);
  ASSERT_TRUE(streamer.ok()) << streamer.error().describe();
  std::thread other([&] {
    for (uint32_t s = 0; s < (*source)->layout().segments.size(); ++s) EXPECT_TRUE((*streamer)->decode_now(s).ok());
  });
  for (uint32_t clip = 0; clip < (*source)->layout().clips.size(); ++clip) {
    const PlaybackPosition position{clip, 0.0, 1.0f, true};
    (*streamer)->set_positions(std::span(&position, 1));
    ASSERT_TRUE((*streamer)->wait_idle(60.0));
    const ClipInfo& info = (*source)->layout().clips[clip];
    for (uint32_t s = info.first_segment; s < info.first_segment + info.segment_count; ++s)
      EXPECT_TRUE((*streamer)->peek(s)) << "clip " << clip << " segment " << s;
  }
  other.join();
  EXPECT_EQ((*streamer)->stats().decode_failures, 0u);
}

}  // namespace
}  // namespace coddyac
