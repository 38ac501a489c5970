// Replays the fuzzers' inputs through the fuzz harnesses (tests/fuzz/fuzz_harness.h): every
// committed seed of tests/fuzz/corpus/<target>/ is accepted all the way through (so the corpora
// stay meaningful as the format evolves), and every crash the fuzzers found, committed under
// tests/reliability/regressions/<target>/, is now refused with an error instead of a crash.
#include <coddyac/cooker/connectivity_encoder.h>

#include "fuzz/fuzz_harness.h"
#include "fuzz/gltf_harness.h"
#include "gltf/gltf_writer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <cstdio>
#include <string>
#include <vector>

namespace coddyac {
namespace {

namespace fs = std::filesystem;

std::vector<uint8_t> read_bytes(const fs::path& path) {
  std::vector<uint8_t> bytes;
  if (std::FILE* in = std::fopen(path.c_str(), "rb")) {
    uint8_t buffer[4096];
    size_t got = 0;
    while ((got = std::fread(buffer, 1, sizeof(buffer), in)) > 0) bytes.insert(bytes.end(), buffer, buffer + got);
    std::fclose(in);
  }
  return bytes;
}

std::vector<fs::path> files_in(const fs::path& folder) {
  std::vector<fs::path> files;
  if (fs::is_directory(folder)) {
    for (const auto& entry : fs::directory_iterator(folder)) {
      if (entry.is_regular_file() && entry.path().filename() != "README.md") files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

const DecodedConnectivity& geometry_connectivity() {
  static const DecodedConnectivity connectivity = [] {
    const fuzz::FuzzMesh mesh = fuzz::geometry_fuzz_mesh();
    auto bytes = cooker::encode_connectivity(mesh.triangles, mesh.vertex_count);
    EXPECT_TRUE(bytes.ok());
    auto decoded = decode_connectivity(bytes.ok() ? *bytes : std::vector<uint8_t>{});
    EXPECT_TRUE(decoded.ok());
    return decoded.ok() ? std::move(decoded.value()) : DecodedConnectivity{};
  }();
  return connectivity;
}

// Runs one input through the harness of `target`; true when accepted all the way through.
bool run(const std::string& target, const std::vector<uint8_t>& bytes) {
  static const test::TempDir gltf_dir;
  const uint8_t* data = bytes.data();
  if (target == "asset") return fuzz::run_asset_input(data, bytes.size());
  if (target == "connectivity") return fuzz::run_connectivity_input(data, bytes.size());
  if (target == "geometry") return fuzz::run_geometry_input(data, bytes.size(), geometry_connectivity());
  if (target == "gltf") return fuzz::run_gltf_input(data, bytes.size(), gltf_dir.path().string());
  ADD_FAILURE() << "unknown fuzz target " << target;
  return false;
}

const char* const kTargets[] = {"asset", "connectivity", "geometry", "gltf"};

TEST(FuzzReplay, EveryCommittedSeedIsAccepted) {
  // Property: each seed corpus exists, and each of its files decodes (imports) without error.
  for (const char* target : kTargets) {
    const auto files = files_in(fs::path(CODDYAC_SOURCE_DIR) / "tests/fuzz/corpus" / target);
    EXPECT_GE(files.size(), 3u) << "corpus of " << target;
    for (const fs::path& file : files) EXPECT_TRUE(run(target, read_bytes(file))) << file;
  }
}

TEST(FuzzReplay, EveryRegressionInputIsRefusedWithoutACrash) {
  // Property: each input that once crashed a fuzz target now gives an error (a crash kills this
  // test). Empty until the fuzzers find something; the seeds test above keeps this binary honest.
  size_t replayed = 0;
  for (const char* target : kTargets) {
    for (const fs::path& file : files_in(fs::path(CODDYAC_SOURCE_DIR) / "tests/reliability/regressions" / target)) {
      EXPECT_FALSE(run(target, read_bytes(file))) << file << " was accepted";
      ++replayed;
    }
  }
  std::printf("[ info ] %zu regression inputs replayed\n", replayed);
}

}  // namespace
}  // namespace coddyac
