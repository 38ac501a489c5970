// geometry_bench: rate-distortion and speed of the geometry codec on the shared OBJ sequences
// (chicken, cow, horse; skipped when absent) and generated sheets (7k x 200 frames; 16k x 222 and
// 36k x 400 on request, the cook-time reference sizes).
//
// The mesh goes through the real Edgebreaker codec first (encode_connectivity then
// decode_connectivity), so the coefficients are predicted along the order an asset stores.
// Prints, per sequence and KG error target: chosen K and steps, geometry and connectivity bytes,
// bits per vertex per frame (geometry alone and with the connectivity), the measured KG error,
// the encode time with 2 threads (wall, and process CPU time), and the full decode time per
// vertex-frame (decode_geometry + DecodedSegment::reconstruct_frames of every frame, thread CPU
// time, best of 7; and with 2 threads, wall time).
#include <coddyac/connectivity.h>
#include <coddyac/cooker/connectivity_encoder.h>
#include <coddyac/cooker/geometry_encoder.h>

#include "shared_sequence.h"
#include "geometry/geometry_decoder.h"
#include "geometry/segment_reconstruct.h"
#include "geometry/geometry_test_meshes.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

using namespace coddyac;

namespace {

struct Sequence {
  std::string name;
  uint32_t vertex_count = 0;
  uint32_t frame_count = 0;
  std::vector<uint32_t> triangles;
  std::vector<float> positions;  // frame-major
};

std::optional<Sequence> load_sequence(const std::string& folder, const std::string& name) {
  auto animation = bench::load_shared_sequence(folder, name);
  if (!animation) return std::nullopt;
  Sequence seq;
  seq.name = name;
  seq.vertex_count = animation->vertex_count;
  seq.frame_count = animation->total_frames();
  seq.triangles = std::move(animation->triangles);
  seq.positions = std::move(animation->positions);
  return seq;
}

// The product's order: the mesh through the real Edgebreaker codec, exactly as an asset stores it.
struct RealConnectivity {
  DecodedConnectivity decoded;
  size_t bytes = 0;
};
std::optional<RealConnectivity> edgebreaker_connectivity(const std::vector<uint32_t>& triangles,
                                                         uint32_t vertex_count) {
  auto encoded = cooker::encode_connectivity(triangles, vertex_count);
  if (!encoded) {
    std::printf("  connectivity encode failed: %s\n", encoded.error().describe().c_str());
    return std::nullopt;
  }
  auto decoded = decode_connectivity(*encoded);
  if (!decoded) {
    std::printf("  connectivity decode failed: %s\n", decoded.error().describe().c_str());
    return std::nullopt;
  }
  return RealConnectivity{std::move(*decoded), encoded->size()};
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// CPU time of the calling thread: the machine is shared, wall time would count other jobs.
double thread_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

int g_decode_reps = 7;
cooker::RowFit g_row_fit = cooker::RowFit::where_it_pays;  // --fast-decode: never

void run(const Sequence& seq, const std::vector<double>& targets) {
  auto real = edgebreaker_connectivity(seq.triangles, seq.vertex_count);
  if (!real) return;
  const DecodedConnectivity& connectivity = real->decoded;
  cooker::SegmentFrames frames{seq.vertex_count, seq.frame_count, seq.positions};
  const double vertex_frames = double(seq.vertex_count) * seq.frame_count;
  const double connectivity_bits = 8.0 * double(real->bytes);
  std::printf("\n%s: %u vertices, %u frames, %zu triangles; connectivity %zu bytes (%.4f bpfv)\n",
              seq.name.c_str(), seq.vertex_count, seq.frame_count, seq.triangles.size() / 3, real->bytes,
              connectivity_bits / vertex_frames);
  std::printf("  target%%     K    D (rel)     Q (rel)   geom bytes  conn bytes  bpfv geom  bpfv total    KG%%  "
              "encode s (cpu s)  decode ns/vf 1 thread (entropy + reconstruct all frames; reconstruct_frame each)  2 threads (wall)\n");
  auto plan = geometry::build_vertex_prediction(connectivity);
  if (!plan) return;
  for (double target : targets) {
    auto start = std::chrono::steady_clock::now();
    timespec cpu0{}, cpu1{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu0);
    cooker::GeometryEncodeOptions options;
    options.threads = 2;
    options.row_fit = g_row_fit;
    auto encoded = cooker::encode_geometry_for_error(frames, connectivity, target, options);
    double encode_s = seconds_since(start);
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu1);
    double encode_cpu = double(cpu1.tv_sec - cpu0.tv_sec) + 1e-9 * double(cpu1.tv_nsec - cpu0.tv_nsec);
    if (!encoded) {
      std::printf("  %6.2f  encode failed: %s\n", target, encoded.error().describe().c_str());
      continue;
    }
    std::vector<float> out(size_t(seq.vertex_count) * 3);
    std::vector<float> all(size_t(seq.vertex_count) * 3 * seq.frame_count);
    // Full decode = entropy decoding + reconstruction of every frame (geometry::reconstruct_frames,
    // all at once), on this thread's CPU time (best of several runs); the parts also shown apart,
    // and the frame-by-frame reconstruct_frame for reference.
    const int reps = g_decode_reps;
    double best_decode = 1e30, best_reconstruct = 1e30, best_per_frame = 1e30;
    for (int r = 0; r < reps; ++r) {
      double t0 = thread_seconds();
      auto decoded = decode_geometry(encoded->bytes, *plan);
      if (!decoded) {
        std::printf("  decode failed: %s\n", decoded.error().describe().c_str());
        return;
      }
      double t1 = thread_seconds();
      decoded->reconstruct_frames(0, seq.frame_count, all);
      double t2 = thread_seconds();
      for (uint32_t f = 0; f < seq.frame_count; ++f) decoded->reconstruct_frame(f, out);
      double t3 = thread_seconds();
      best_decode = std::min(best_decode, t1 - t0);
      best_reconstruct = std::min(best_reconstruct, t2 - t1);
      best_per_frame = std::min(best_per_frame, t3 - t2);
    }
    const double best = best_decode + best_reconstruct;
    // Two threads: decode_geometry with threads = 2 (a thread per stream), then the frames split
    // in two halves reconstructed concurrently. Wall time (best of the runs): on a shared machine
    // this is the noisiest number.
    double best_two = 1e30;
    for (int r = 0; r < reps; ++r) {
      auto t0 = std::chrono::steady_clock::now();
      GeometryLimits limits;
      limits.threads = 2;
      auto decoded = decode_geometry(encoded->bytes, *plan, limits);
      if (!decoded) return;
      const uint32_t half = seq.frame_count / 2;
      std::thread second([&] {
        decoded->reconstruct_frames(half, seq.frame_count - half,
                                    std::span<float>(all).subspan(size_t(half) * seq.vertex_count * 3));
      });
      decoded->reconstruct_frames(0, half, all);
      second.join();
      best_two = std::min(best_two, seconds_since(t0));
    }
    const double bits = 8.0 * double(encoded->bytes.size());
    std::printf("  %6.2f  %4u  %10.3e  %10.3e  %10zu  %10zu  %9.3f  %10.3f  %6.3f  %7.3f (%6.3f)  %8.2f (%.2f + %.2f; per frame %.2f)  %6.2f\n",
                target, encoded->params.basis_count, encoded->params.coefficient_step, encoded->params.basis_step,
                encoded->bytes.size(), real->bytes, bits / vertex_frames, (bits + connectivity_bits) / vertex_frames,
                encoded->kg_error_percent, encode_s, encode_cpu, best * 1e9 / vertex_frames,
                best_decode * 1e9 / vertex_frames, best_reconstruct * 1e9 / vertex_frames,
                best_per_frame * 1e9 / vertex_frames, best_two * 1e9 / vertex_frames);
    std::fflush(stdout);
  }
}

Sequence generated_sheet(uint32_t width, uint32_t height, uint32_t frame_count) {
  test::GridMesh mesh = test::make_grid(width, height);
  Sequence seq;
  seq.name = "generated sheet " + std::to_string(width) + "x" + std::to_string(height);
  seq.vertex_count = mesh.vertex_count;
  seq.frame_count = frame_count;
  seq.triangles = mesh.triangles;
  seq.positions = test::animate_grid(mesh, frame_count, 2e-4f);
  return seq;
}

}  // namespace

// Usage: geometry_bench [--targets=0.1,0.2,...] [--decode-reps=7] [--fast-decode] [names...];
// --fast-decode: without the row fit (GeometryEncodeOptions::row_fit). Names: chickenCrossing pcow
// horse-gallop generated (default: all four), generated16k and generated36k (cook-time sizes, only
// when named).
int main(int argc, char** argv) {
  std::vector<double> targets = {0.1, 0.2, 0.5, 1.0};
  std::vector<std::string> only;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--fast-decode") {
      g_row_fit = cooker::RowFit::never;
      continue;
    }
    if (arg.rfind("--decode-reps=", 0) == 0) {  // more runs of the decode, for profiling
      g_decode_reps = std::max(1, std::stoi(arg.substr(14)));
      continue;
    }
    if (arg.rfind("--targets=", 0) == 0) {
      targets.clear();
      std::stringstream list(arg.substr(10));
      for (std::string item; std::getline(list, item, ',');) targets.push_back(std::stod(item));
      continue;
    }
    only.push_back(arg);
  }
  auto wanted = [&](const std::string& name) {
    return std::find(only.begin(), only.end(), name) != only.end();
  };
  const std::pair<const char*, const char*> assets[] = {
      {"seq-chickenCrossing", "chickenCrossing"}, {"seq-pcow", "pcow"}, {"seq-horse-gallop", "horse-gallop"}};
  for (const auto& [folder, name] : assets) {
    if (!only.empty() && !wanted(name)) continue;
    auto seq = load_sequence(folder, name);
    if (!seq) {
      std::printf("\n%s: not present (skipped)\n", name);
      continue;
    }
    run(*seq, targets);
  }
  if (only.empty() || wanted("generated")) run(generated_sheet(100, 70, 200), targets);
  if (wanted("generated16k")) run(generated_sheet(160, 100, 222), targets);
  if (wanted("generated36k")) run(generated_sheet(200, 180, 400), targets);
  return 0;
}
