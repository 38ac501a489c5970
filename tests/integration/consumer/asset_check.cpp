// asset_check IN.cmp OUT.f32: a program that uses only the installed CPU runtime (coddyac::Asset),
// built by the integration tests once with find_package(coddyac) and once with pkg-config.
// It decodes every frame of every clip, in source vertex order, and writes them as float32
// (frames x source vertices x 3, the layout of `coddyac-decode --frames`), so the test can compare
// its output byte for byte with the installed tool's.
#include <coddyac/asset.h>

#include <cmath>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: asset_check IN.cmp OUT.f32\n");
    return 2;
  }
  auto fail = [](const std::string& what) {
    std::fprintf(stderr, "asset_check: %s\n", what.c_str());
    return 1;
  };
  coddyac::Result<coddyac::Asset> asset = coddyac::Asset::open_file(argv[1]);
  if (!asset) return fail(asset.error().describe());
  coddyac::Result<coddyac::Topology> topology = asset->decode_topology();
  if (!topology) return fail(topology.error().describe());

  std::FILE* out = std::fopen(argv[2], "wb");
  if (!out) return fail(std::string("cannot write ") + argv[2]);
  uint32_t frames = 0;
  for (const coddyac::ClipInfo& clip : asset->clips()) {
    for (uint32_t s = clip.first_segment; s < clip.first_segment + clip.segment_count; ++s) {
      coddyac::Result<coddyac::DecodedSegment> segment = asset->decode_segment(s, *topology);
      if (!segment) return fail(segment.error().describe());
      // Every frame of the segment at once, in source vertex order (the batched reconstruction).
      std::vector<float> positions(size_t(segment->frame_count) * topology->source_vertex_count() * 3);
      if (auto r = coddyac::reconstruct_source_frames(*topology, *segment, 0, segment->frame_count, positions); !r)
        return fail(r.error().describe());
      for (float p : positions)
        if (!std::isfinite(p)) return fail("a reconstructed position is not finite");
      if (std::fwrite(positions.data(), sizeof(float), positions.size(), out) != positions.size())
        return fail("write failed");
      frames += segment->frame_count;
    }
  }
  if (std::fclose(out) != 0) return fail("write failed");
  std::printf("%s: %zu clip(s), %u frames, %u source vertices, %u triangles\n", argv[1], asset->clips().size(),
              frames, topology->source_vertex_count(), asset->triangle_count());
  return 0;
}
