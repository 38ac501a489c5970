#include <coddyac/cooker/sample_animation.h>

#include <array>
#include <cmath>
#include <functional>

namespace coddyac::cooker {

namespace {

constexpr double kPi = 3.14159265358979323846;
using Vec3 = std::array<double, 3>;

// One component: a (u, v) parameter grid and a function placing each grid point at a phase.
struct Part {
  uint32_t columns, rows;  // grid points
  bool wrap_u = false, wrap_v = false;
  std::function<bool(uint32_t, uint32_t)> keep_quad;  // false: a hole
  std::function<Vec3(double u, double v, double phase)> place;
};

void add_part(const Part& part, uint32_t frame_count, SourceAnimation& out) {
  const uint32_t base = out.vertex_count;
  const uint32_t cu = part.wrap_u ? part.columns : part.columns - 1;
  const uint32_t cv = part.wrap_v ? part.rows : part.rows - 1;
  // Vertices used by a kept quad only (holes leave no isolated vertices).
  std::vector<int64_t> index(size_t(part.columns) * part.rows, -1);
  std::vector<uint32_t> quads;
  for (uint32_t j = 0; j < cv; ++j) {
    for (uint32_t i = 0; i < cu; ++i) {
      if (part.keep_quad && !part.keep_quad(i, j)) continue;
      uint32_t i1 = (i + 1) % part.columns, j1 = (j + 1) % part.rows;
      uint32_t corners[4] = {j * part.columns + i, j * part.columns + i1, j1 * part.columns + i1, j1 * part.columns + i};
      quads.insert(quads.end(), corners, corners + 4);
      for (uint32_t c : corners) index[c] = 0;
    }
  }
  std::vector<uint32_t> grid_points;
  for (size_t g = 0; g < index.size(); ++g) {
    if (index[g] == 0) {
      index[g] = base + int64_t(grid_points.size());
      grid_points.push_back(uint32_t(g));
    }
  }
  for (size_t q = 0; q < quads.size(); q += 4) {
    uint32_t a = uint32_t(index[quads[q]]), b = uint32_t(index[quads[q + 1]]);
    uint32_t c = uint32_t(index[quads[q + 2]]), d = uint32_t(index[quads[q + 3]]);
    out.triangles.insert(out.triangles.end(), {a, b, c, a, c, d});
  }
  const uint32_t added = uint32_t(grid_points.size());
  const uint32_t old_count = out.vertex_count;
  out.vertex_count += added;
  // Re-lay positions: frames are vertex_count x 3 each, so grow every frame.
  std::vector<float> positions(size_t(frame_count) * out.vertex_count * 3);
  for (uint32_t f = 0; f < frame_count; ++f) {
    if (old_count > 0) {
      std::copy_n(out.positions.begin() + std::ptrdiff_t(size_t(f) * old_count * 3), size_t(old_count) * 3,
                  positions.begin() + std::ptrdiff_t(size_t(f) * out.vertex_count * 3));
    }
    double phase = 2.0 * kPi * f / frame_count;
    for (uint32_t k = 0; k < added; ++k) {
      uint32_t g = grid_points[k];
      double u = double(g % part.columns) / (part.wrap_u ? part.columns : part.columns - 1);
      double v = double(g / part.columns) / (part.wrap_v ? part.rows : part.rows - 1);
      Vec3 p = part.place(u, v, phase);
      for (int a = 0; a < 3; ++a) positions[(size_t(f) * out.vertex_count + old_count + k) * 3 + a] = float(p[a]);
    }
  }
  out.positions = std::move(positions);
}

}  // namespace

SourceAnimation make_sample_animation(uint32_t frame_count) {
  if (frame_count == 0) frame_count = 1;
  SourceAnimation out;

  // A flag on a pole, waving, with two holes cut into it.
  Part flag{48, 28, false, false, nullptr, nullptr};
  flag.keep_quad = [](uint32_t i, uint32_t j) {
    bool hole1 = i >= 10 && i < 16 && j >= 8 && j < 14;
    bool hole2 = i >= 28 && i < 36 && j >= 15 && j < 21;
    return !hole1 && !hole2;
  };
  flag.place = [](double u, double v, double phase) {
    double x = u * 2.4, y = 0.6 + v * 1.4;
    double amplitude = 0.25 * u;  // the pole side does not move
    double z = amplitude * std::sin(4.0 * u * kPi - phase) + 0.06 * u * std::sin(3.0 * v * kPi + 2.0 * phase);
    return Vec3{x - 1.2 - 0.05 * u * std::cos(phase), y - 0.08 * u * u * (1 + std::sin(phase)), z};
  };
  add_part(flag, frame_count, out);

  // A torus that twists about its ring and bobs: a handle (genus 1).
  Part torus{40, 16, true, true, nullptr, nullptr};
  torus.place = [](double u, double v, double phase) {
    double a = 2 * kPi * u, b = 2 * kPi * v + 0.8 * std::sin(a * 2 + phase);
    double R = 0.55, r = 0.18 + 0.04 * std::sin(3 * a - 2 * phase);
    double x = (R + r * std::cos(b)) * std::cos(a), y = (R + r * std::cos(b)) * std::sin(a), z = r * std::sin(b);
    double tilt = 0.5 * std::sin(phase);
    Vec3 p{x, y * std::cos(tilt) - z * std::sin(tilt), y * std::sin(tilt) + z * std::cos(tilt)};
    return Vec3{p[0] + 1.9, p[1] + 1.2 + 0.15 * std::sin(2 * phase), p[2]};
  };
  add_part(torus, frame_count, out);

  // A tentacle: an open tube that bends and tapers.
  Part tentacle{16, 40, true, false, nullptr, nullptr};
  tentacle.place = [](double u, double v, double phase) {
    double a = 2 * kPi * u;
    double radius = 0.16 * (1.0 - 0.8 * v);
    double bend = 1.1 * v * v * std::sin(phase + 2.0 * v);
    double length = 1.6 * v;
    double cx = 0.3 + std::sin(bend) * length * 0.6, cy = length * std::cos(bend * 0.5), cz = 0.3 * v * std::cos(phase);
    return Vec3{cx + radius * std::cos(a), cy - 0.8, cz + radius * std::sin(a)};
  };
  add_part(tentacle, frame_count, out);

  // Two balls bouncing out of phase (latitude-longitude spheres, closed).
  for (int ball = 0; ball < 2; ++ball) {
    Part sphere{14, 10, true, false, nullptr, nullptr};
    double offset = ball * kPi;
    double cx = ball == 0 ? -0.6 : 0.9;
    sphere.place = [offset, cx](double u, double v, double phase) {
      double a = 2 * kPi * u, b = kPi * (0.06 + 0.88 * v);
      double h = std::fabs(std::sin(phase + offset));
      double squash = 1.0 - 0.25 * (1.0 - h) * (1.0 - h);
      double r = 0.17;
      return Vec3{cx + r * std::sin(b) * std::cos(a) / std::sqrt(squash), -0.95 + 0.9 * h + r * std::cos(b) * squash,
                  0.7 + r * std::sin(b) * std::sin(a) / std::sqrt(squash)};
    };
    add_part(sphere, frame_count, out);
  }

  out.clips.push_back(SourceClip{"sample", 30.0f, frame_count});
  return out;
}

}  // namespace coddyac::cooker
