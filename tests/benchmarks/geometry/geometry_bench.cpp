// geometry_bench: rate-distortion and speed of the geometry codec on the shared OBJ sequences
// (chicken, cow, horse; skipped when absent) and a generated 7k-vertex x 200-frame sheet.
//
// Prints, per sequence and KG error target: chosen K and steps, bytes, bits per vertex per frame
// (geometry only, and with the connectivity at an estimated 2 bits per triangle until the
// Edgebreaker codec is there), the measured KG error, the encode time (2 threads) and the full
// decode time (decode_geometry + reconstruct_frame for every frame) per vertex-frame.
//
// The connectivity handed to the codec is a breadth-first triangle traversal (every triangle
// after the first of a component shares an edge with an earlier one) with vertices numbered by
// first appearance: the same kind of order the Edgebreaker decoder returns.
#include <coddyac/cooker/geometry_encoder.h>

#include "geometry/geometry_decoder.h"
#include "geometry/geometry_test_meshes.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

namespace fs = std::filesystem;
using namespace coddyac;

namespace {

struct Sequence {
  std::string name;
  uint32_t vertex_count = 0;
  uint32_t frame_count = 0;
  std::vector<uint32_t> triangles;
  std::vector<float> positions;  // frame-major
};

// Minimal OBJ reading: "v x y z" and "f a b c" (a, a/t, a/t/n; 1-based), polygons fanned.
bool read_obj(const fs::path& path, std::vector<float>& positions, std::vector<uint32_t>* triangles) {
  std::ifstream in(path);
  if (!in) return false;
  std::string line;
  while (std::getline(in, line)) {
    if (line.size() > 2 && line[0] == 'v' && line[1] == ' ') {
      float x, y, z;
      if (std::sscanf(line.c_str() + 2, "%f %f %f", &x, &y, &z) == 3) positions.insert(positions.end(), {x, y, z});
    } else if (triangles && line.size() > 2 && line[0] == 'f' && line[1] == ' ') {
      std::istringstream s(line.substr(2));
      std::string token;
      std::vector<uint32_t> face;
      while (s >> token) face.push_back(uint32_t(std::stoul(token)) - 1);
      for (size_t i = 2; i < face.size(); ++i) triangles->insert(triangles->end(), {face[0], face[i - 1], face[i]});
    }
  }
  return true;
}

std::optional<Sequence> load_sequence(const std::string& folder, const std::string& name) {
  fs::path archive = fs::path(CODDYAC_ASSETS_DIR) / folder / (name + ".tar.xz");
  if (const char* env = std::getenv("CODDYAC_ASSETS"); env && *env) archive = fs::path(env) / folder / (name + ".tar.xz");
  if (!fs::exists(archive)) return std::nullopt;
  fs::path dir = fs::temp_directory_path() / "coddyac_geometry_bench" / name;
  if (!fs::exists(dir / name)) {
    fs::create_directories(dir);
    std::string command = "tar xJf '" + archive.string() + "' -C '" + dir.string() + "'";
    if (std::system(command.c_str()) != 0) return std::nullopt;
  }
  std::vector<std::pair<long, fs::path>> frames;
  for (const auto& entry : fs::directory_iterator(dir / name))
    if (entry.path().extension() == ".obj") frames.push_back({std::stol(entry.path().stem().string()), entry.path()});
  std::sort(frames.begin(), frames.end());
  Sequence seq;
  seq.name = name;
  for (size_t f = 0; f < frames.size(); ++f) {
    std::vector<float> p;
    if (!read_obj(frames[f].second, p, f == 0 ? &seq.triangles : nullptr)) return std::nullopt;
    if (f == 0) seq.vertex_count = uint32_t(p.size() / 3);
    if (p.size() != size_t(seq.vertex_count) * 3) return std::nullopt;
    seq.positions.insert(seq.positions.end(), p.begin(), p.end());
  }
  seq.frame_count = uint32_t(frames.size());
  return seq;
}

// Breadth-first triangle order over shared edges, vertices renumbered by first appearance.
DecodedConnectivity traversal_connectivity(const std::vector<uint32_t>& triangles, uint32_t vertex_count) {
  const size_t T = triangles.size() / 3;
  std::unordered_map<uint64_t, std::vector<uint32_t>> edge_triangles;
  auto key = [](uint32_t a, uint32_t b) { return a < b ? (uint64_t(a) << 32) | b : (uint64_t(b) << 32) | a; };
  for (size_t t = 0; t < T; ++t)
    for (int i = 0; i < 3; ++i)
      edge_triangles[key(triangles[3 * t + i], triangles[3 * t + (i + 1) % 3])].push_back(uint32_t(t));
  std::vector<uint8_t> visited(T, 0);
  std::vector<uint32_t> order;
  for (size_t seed = 0; seed < T; ++seed) {
    if (visited[seed]) continue;
    visited[seed] = 1;
    size_t head = order.size();
    order.push_back(uint32_t(seed));
    while (head < order.size()) {
      uint32_t t = order[head++];
      for (int i = 0; i < 3; ++i)
        for (uint32_t n : edge_triangles[key(triangles[3 * t + i], triangles[3 * t + (i + 1) % 3])])
          if (!visited[n]) {
            visited[n] = 1;
            order.push_back(n);
          }
    }
  }
  std::vector<uint32_t> ordered;
  for (uint32_t t : order) ordered.insert(ordered.end(), {triangles[3 * t], triangles[3 * t + 1], triangles[3 * t + 2]});
  return test::make_connectivity(ordered, vertex_count);
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void run(const Sequence& seq, const std::vector<double>& targets) {
  DecodedConnectivity connectivity = traversal_connectivity(seq.triangles, seq.vertex_count);
  cooker::SegmentFrames frames{seq.vertex_count, seq.frame_count, seq.positions};
  const double vertex_frames = double(seq.vertex_count) * seq.frame_count;
  const double connectivity_bits = 2.0 * double(seq.triangles.size() / 3);
  std::printf("\n%s: %u vertices, %u frames, %zu triangles\n", seq.name.c_str(), seq.vertex_count, seq.frame_count,
              seq.triangles.size() / 3);
  std::printf("  target%%     K    D (rel)     Q (rel)      bytes  bpfv geom  bpfv +conn   KG%%    encode s  decode ns/vf\n");
  for (double target : targets) {
    auto start = std::chrono::steady_clock::now();
    cooker::GeometryEncodeOptions options;
    options.threads = 2;
    auto encoded = cooker::encode_geometry_for_error(frames, connectivity, target, options);
    double encode_s = seconds_since(start);
    if (!encoded) {
      std::printf("  %6.2f  encode failed: %s\n", target, encoded.error().describe().c_str());
      continue;
    }
    auto plan = geometry::build_vertex_prediction(connectivity);
    std::vector<float> out(size_t(seq.vertex_count) * 3);
    // Full decode = entropy decoding + reconstruction of every frame; both also shown apart.
    const int reps = 5;
    double best_decode = 1e30, best_reconstruct = 1e30;
    for (int r = 0; r < reps; ++r) {
      auto t0 = std::chrono::steady_clock::now();
      auto decoded = decode_geometry(encoded->bytes, *plan);
      if (!decoded) {
        std::printf("  decode failed: %s\n", decoded.error().describe().c_str());
        return;
      }
      best_decode = std::min(best_decode, seconds_since(t0));
      auto t1 = std::chrono::steady_clock::now();
      for (uint32_t f = 0; f < seq.frame_count; ++f) decoded->reconstruct_frame(f, out);
      best_reconstruct = std::min(best_reconstruct, seconds_since(t1));
    }
    const double best = best_decode + best_reconstruct;
    const double bits = 8.0 * double(encoded->bytes.size());
    std::printf("  %6.2f  %4u  %10.3e  %10.3e  %9zu  %9.3f  %10.3f  %6.3f  %8.3f  %10.2f (%.2f + %.2f)\n", target,
                encoded->params.basis_count, encoded->params.coefficient_step, encoded->params.basis_step,
                encoded->bytes.size(), bits / vertex_frames, (bits + connectivity_bits) / vertex_frames,
                encoded->kg_error_percent, encode_s, best * 1e9 / vertex_frames,
                best_decode * 1e9 / vertex_frames, best_reconstruct * 1e9 / vertex_frames);
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<double> targets = {0.1, 0.2, 0.5, 1.0};
  std::vector<std::string> only;
  for (int i = 1; i < argc; ++i) only.push_back(argv[i]);
  auto wanted = [&](const std::string& name) {
    return only.empty() || std::find(only.begin(), only.end(), name) != only.end();
  };
  const std::pair<const char*, const char*> assets[] = {
      {"seq-chickenCrossing", "chickenCrossing"}, {"seq-pcow", "pcow"}, {"seq-horse-gallop", "horse-gallop"}};
  for (const auto& [folder, name] : assets) {
    if (!wanted(name)) continue;
    auto seq = load_sequence(folder, name);
    if (!seq) {
      std::printf("\n%s: not present (skipped)\n", name);
      continue;
    }
    run(*seq, targets);
  }
  if (wanted("generated")) {
    test::GridMesh mesh = test::make_grid(100, 70);
    Sequence seq;
    seq.name = "generated sheet 100x70";
    seq.vertex_count = mesh.vertex_count;
    seq.frame_count = 200;
    seq.triangles = mesh.triangles;
    seq.positions = test::animate_grid(mesh, 200, 2e-4f);
    run(seq, targets);
  }
  return 0;
}
