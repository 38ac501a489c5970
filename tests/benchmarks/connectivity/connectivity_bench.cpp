// Connectivity codec benchmark: bits per triangle (total, traversal only, vertex map) and encode /
// decode speed on one core (thread CPU time, best of several runs), on the chicken and horse rest meshes (when ../shared/assets is there)
// and on a generated 200k-triangle sphere with holes. Prints a table; asserts nothing.
#include "common/test_assets.h"
#include "connectivity/connectivity_test_support.h"

#include <coddyac/connectivity.h>
#include <coddyac/cooker/connectivity_encoder.h>

#include <unistd.h>

#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace {

using coddyac::test::Mesh;

Mesh load_rest_mesh(const std::string& folder, const std::string& name) {
  const std::filesystem::path archive = coddyac::test::assets_dir() / folder / (name + ".tar.xz");
  Mesh mesh;
  if (!std::filesystem::exists(archive)) return mesh;
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("coddyac_connectivity_bench_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string command = "tar xJf '" + archive.string() + "' -C '" + dir.string() + "' --occurrence=1 '" +
                              name + ".obj' 2>/dev/null";
  if (std::system(command.c_str()) == 0) mesh = coddyac::test::read_obj_faces(dir / (name + ".obj"));
  std::filesystem::remove_all(dir);
  return mesh;
}

// CPU time of this thread: the speed of one core even when the machine is shared.
double thread_seconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return double(now.tv_sec) + double(now.tv_nsec) * 1e-9;
}

void run(const char* label, const Mesh& mesh) {
  if (mesh.triangle_count() == 0) {
    std::printf("%-22s (absent, skipped)\n", label);
    return;
  }
  coddyac::cooker::ConnectivityStats stats;
  std::vector<uint8_t> bytes;
  // Repeat to at least ~0.3 s of work for stable timings; keep the best run.
  double best_encode = 1e30, best_decode = 1e30;
  int repeats = std::max(3, int(2'000'000 / std::max(1u, mesh.triangle_count())));
  for (int i = 0; i < repeats; ++i) {
    const double start = thread_seconds();
    auto encoded = coddyac::cooker::encode_connectivity(mesh.triangles, mesh.vertex_count, &stats);
    best_encode = std::min(best_encode, thread_seconds() - start);
    if (!encoded.ok()) {
      std::printf("%-22s encode failed: %s\n", label, encoded.error().describe().c_str());
      return;
    }
    bytes = std::move(encoded.value());
  }
  bool exact = false;
  for (int i = 0; i < repeats; ++i) {
    const double start = thread_seconds();
    auto decoded = coddyac::decode_connectivity(bytes);
    best_decode = std::min(best_decode, thread_seconds() - start);
    if (!decoded.ok()) {
      std::printf("%-22s decode failed: %s\n", label, decoded.error().describe().c_str());
      return;
    }
    if (i == 0) exact = bool(coddyac::test::same_triangles_under_map(mesh.triangles, *decoded));
  }
  const double tris = mesh.triangle_count();
  std::printf("%-22s %9u %7.3f %9.3f %9.3f %10.1f %10.1f %s\n", label, mesh.triangle_count(),
              stats.bits_per_triangle, stats.traversal_bytes * 8.0 / tris, stats.vertex_map_bytes * 8.0 / tris,
              tris / best_encode * 1e-6, tris / best_decode * 1e-6, exact ? "exact" : "MISMATCH");
}

}  // namespace

int main() {
  std::printf("%-22s %9s %7s %9s %9s %10s %10s\n", "mesh", "triangles", "bits/t", "travers.", "vtx map",
              "enc Mt/s", "dec Mt/s");
  run("chickenCrossing", load_rest_mesh("seq-chickenCrossing", "chickenCrossing"));
  run("horse-gallop", load_rest_mesh("seq-horse-gallop", "horse-gallop"));
  run("pcow", load_rest_mesh("seq-pcow", "pcow"));
  // 200k-triangle sphere with 40 holes (removed triangle patches).
  Mesh sphere = coddyac::test::make_sphere(400, 251);
  std::mt19937 rng(11);
  coddyac::test::punch_holes(sphere, 40, rng);
  run("sphere 200k + holes", sphere);
  Mesh shuffled = sphere;
  coddyac::test::shuffle_mesh(shuffled, rng);
  run("same, shuffled order", shuffled);
  return 0;
}
