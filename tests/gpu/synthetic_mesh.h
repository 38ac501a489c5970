// Synthetic animated grids in decoded (PCA) form, for the GPU tests and benchmarks: a W x H grid
// whose first two coefficients are the rest position and whose first two bases rotate it over
// time, plus random small bases; render vertices duplicate the first column (a UV seam).
#pragma once

#include <coddyac/asset.h>
#include <coddyac/segment.h>
#include <coddyac/streamer.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

namespace coddyac::test {

struct SyntheticAsset {
  Topology topology;
  StreamLayout layout;
  std::vector<DecodedSegment> segments;
  double size = 1.0;  // bounding diagonal of the rest grid (the scale of error bounds)
};

inline Topology make_grid_topology(uint32_t width, uint32_t height) {
  Topology t;
  t.vertex_count = width * height;
  auto id = [&](uint32_t x, uint32_t y) { return y * width + x; };
  for (uint32_t y = 0; y + 1 < height; ++y)
    for (uint32_t x = 0; x + 1 < width; ++x) {
      const uint32_t a = id(x, y), b = id(x + 1, y), c = id(x + 1, y + 1), d = id(x, y + 1);
      t.triangles.insert(t.triangles.end(), {a, b, c, a, c, d});
    }
  for (uint32_t v = 0; v < t.vertex_count; ++v) t.render_to_vertex.push_back(v);
  // The seam: column 0 gets a second render vertex used by the triangles of the first cell column.
  std::vector<uint32_t> seam_copy(t.vertex_count, ~0u);
  for (uint32_t y = 0; y < height; ++y) {
    seam_copy[id(0, y)] = uint32_t(t.render_to_vertex.size());
    t.render_to_vertex.push_back(id(0, y));
  }
  for (size_t i = 0; i < t.triangles.size(); i += 3) {
    const bool first_column = (i / 6) % (width - 1) == 0;
    for (size_t c = 0; c < 3; ++c) {
      const uint32_t v = t.triangles[i + c];
      t.render_triangles.push_back(first_column && seam_copy[v] != ~0u ? seam_copy[v] : v);
    }
  }
  t.material_ranges.push_back(MaterialRange{0, 0, uint32_t(t.render_triangles.size() / 3)});
  t.materials.push_back(Material{});
  return t;
}

inline DecodedSegment make_grid_segment(uint32_t width, uint32_t height, uint32_t frames, uint32_t bases,
                                        uint32_t first_frame, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  DecodedSegment s;
  s.vertex_count = width * height;
  s.frame_count = frames;
  s.basis_count = bases;
  s.coefficients.assign(size_t(s.vertex_count) * bases, 0.0f);
  s.basis.assign(size_t(bases) * 3 * frames, 0.0f);
  s.mean.assign(3 * size_t(frames), 0.0f);
  for (uint32_t v = 0; v < s.vertex_count; ++v)
    for (uint32_t k = 0; k < bases; ++k) {
      const float x = float(v % width) / float(width - 1), y = float(v / width) / float(height - 1);
      s.coefficients[size_t(v) * bases + k] = k == 0 ? x : k == 1 ? y : unit(rng);
    }
  for (uint32_t f = 0; f < frames; ++f) {
    const float angle = 0.05f * float(first_frame + f);
    for (uint32_t k = 0; k < bases; ++k) {
      float* b = &s.basis[size_t(k) * 3 * frames + 3 * f];
      if (k == 0) { b[0] = std::cos(angle); b[1] = std::sin(angle); b[2] = 0.0f; }
      else if (k == 1) { b[0] = -std::sin(angle); b[1] = std::cos(angle); b[2] = 0.0f; }
      else for (int a = 0; a < 3; ++a) b[a] = 0.02f * unit(rng);
    }
    s.mean[3 * f] = 0.01f * float(first_frame + f);
    s.mean[3 * f + 1] = -0.5f;
    s.mean[3 * f + 2] = 0.25f * unit(rng);
  }
  return s;
}

// Clips given as lists of (frames, bases) per segment.
struct SegmentShape { uint32_t frames; uint32_t bases; };

inline SyntheticAsset make_synthetic_asset(uint32_t width, uint32_t height,
                                           const std::vector<std::vector<SegmentShape>>& clips, uint32_t seed = 7) {
  SyntheticAsset out;
  out.topology = make_grid_topology(width, height);
  out.layout.vertex_count = out.topology.vertex_count;
  for (uint32_t c = 0; c < clips.size(); ++c) {
    ClipInfo clip;
    clip.name = "clip" + std::to_string(c);
    clip.frames_per_second = 30.0f;
    clip.first_segment = uint32_t(out.layout.segments.size());
    for (const SegmentShape& shape : clips[c]) {
      SegmentInfo info;
      info.clip = c;
      info.first_frame = clip.frame_count;
      info.frame_count = shape.frames;
      info.basis_count = shape.bases;
      out.layout.segments.push_back(info);
      out.segments.push_back(make_grid_segment(width, height, shape.frames, shape.bases, clip.frame_count,
                                               seed + uint32_t(out.segments.size())));
      clip.frame_count += shape.frames;
      clip.segment_count += 1;
    }
    out.layout.clips.push_back(clip);
  }
  out.size = std::sqrt(2.0);
  return out;
}

// A SegmentSource over in-memory segments (decode = copy).
class MemorySegmentSource final : public SegmentSource {
 public:
  MemorySegmentSource(StreamLayout layout, std::vector<DecodedSegment> segments)
      : layout_(std::move(layout)), segments_(std::move(segments)) {}
  const StreamLayout& layout() const override { return layout_; }
  Result<DecodedSegment> decode(uint32_t segment) const override {
    if (segment >= segments_.size()) return make_error(ErrorCode::invalid_argument, "no such segment");
    return segments_[segment];
  }

 private:
  StreamLayout layout_;
  std::vector<DecodedSegment> segments_;
};

// Reference reconstruction in double precision (independent of the runtime's CPU path).
inline std::vector<double> reference_frame(const DecodedSegment& s, uint32_t frame, uint32_t basis_limit = ~0u) {
  std::vector<double> p(size_t(s.vertex_count) * 3);
  const uint32_t k_used = std::min(basis_limit, s.basis_count);
  for (uint32_t v = 0; v < s.vertex_count; ++v)
    for (uint32_t a = 0; a < 3; ++a) {
      double sum = s.mean[3 * frame + a];
      for (uint32_t k = 0; k < k_used; ++k)
        sum += double(s.coefficients[size_t(v) * s.basis_count + k]) * s.basis[size_t(k) * 3 * s.frame_count + 3 * frame + a];
      p[3 * v + a] = sum;
    }
  return p;
}

}  // namespace coddyac::test
