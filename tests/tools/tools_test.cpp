// The tools end to end, as a user runs them: make-sample -> cook -> decode/info, on the built-in
// sample and the shared real sequences. Checks the documented contract: frames come back in
// source order within the KG error the stats report, stats are consistent with the file, output
// is byte-identical for any thread count, and bad input fails with status 1 leaving no output.
#include "common/test_assets.h"

#include <coddyac/asset.h>
#include <coddyac/cooker/container_writer.h>
#include <coddyac/cooker/cook.h>
#include <coddyac/cooker/obj_import.h>
#include <coddyac/cooker/sample_animation.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <unistd.h>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <vector>

namespace {

namespace fs = std::filesystem;

struct ToolRun {
  int status = -1;
  std::string output;
};

std::string quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') {
      out.append("'\\''");
    } else {
      out += c;
    }
  }
  out += '\'';
  return out;
}

ToolRun run(const std::string& tool, const std::vector<std::string>& args) {
  std::string command = quote(tool);
  for (const std::string& arg : args) command.append(" ").append(quote(arg));
  command += " 2>&1";
  ToolRun result;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return result;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) result.output.append(buffer, n);
  int status = pclose(pipe);
  result.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::vector<uint8_t> read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}

std::vector<float> read_floats(const fs::path& path) {
  std::vector<uint8_t> bytes = read_bytes(path);
  std::vector<float> out(bytes.size() / 4);
  std::memcpy(out.data(), bytes.data(), out.size() * 4);
  return out;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The number after "key": in a JSON text (NaN when absent).
double json_field(const std::string& json, const std::string& key) {
  std::smatch match;
  std::regex pattern("\"" + key + "\": *(-?[0-9.eE+-]+)");
  if (!std::regex_search(json, match, pattern)) return std::nan("");
  return std::stod(match[1]);
}

// 100 |P - P'| / |P - per-frame centroid of P|, computed here independently of the cooker.
double kg_error(const std::vector<float>& original, const std::vector<float>& decoded, size_t vertices) {
  const size_t frames = original.size() / (vertices * 3);
  double error = 0, spread = 0;
  for (size_t f = 0; f < frames; ++f) {
    const float* p = original.data() + f * vertices * 3;
    const float* q = decoded.data() + f * vertices * 3;
    double centroid[3] = {0, 0, 0};
    for (size_t v = 0; v < vertices; ++v) {
      for (int k = 0; k < 3; ++k) centroid[k] += p[v * 3 + k];
    }
    for (double& c : centroid) c /= double(vertices);
    for (size_t i = 0; i < vertices * 3; ++i) {
      error += (double(p[i]) - q[i]) * (double(p[i]) - q[i]);
      spread += (p[i] - centroid[i % 3]) * (p[i] - centroid[i % 3]);
    }
  }
  return 100.0 * std::sqrt(error / spread);
}

class ToolsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = "coddyac_tools_";
    name.append(info->name()).append("_").append(std::to_string(getpid()));
    dir_ = fs::temp_directory_path() / name;
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path make_sample(uint32_t frames) {
    fs::path out = dir_ / "sample";
    ToolRun r = run(CODDYAC_MAKE_SAMPLE_TOOL, {out.string(), "--frames", std::to_string(frames)});
    EXPECT_EQ(r.status, 0) << r.output;
    return out;
  }

  // Files in `folder` whose names contain ".tmp-": leftovers of an interrupted write.
  static size_t temporary_files(const fs::path& folder) {
    size_t count = 0;
    for (const auto& entry : fs::directory_iterator(folder)) count += entry.path().filename().string().find(".tmp-") != std::string::npos;
    return count;
  }

  // Cooks `input`, decodes it and checks the round trip against the cooker's own dump of its input.
  void cook_and_check(const fs::path& input, const std::vector<std::string>& options, uint32_t expected_vertices,
                      uint32_t expected_frames) {
    fs::path cmp = dir_ / "out.cmp", stats = dir_ / "stats.json", dump = dir_ / "dump.f32", frames = dir_ / "frames.f32";
    std::vector<std::string> args = {input.string(), "-o", cmp.string(), "--stats", stats.string(), "--dump-frames",
                                     dump.string(), "--quiet"};
    args.insert(args.end(), options.begin(), options.end());
    ToolRun cooked = run(CODDYAC_COOK_TOOL, args);
    ASSERT_EQ(cooked.status, 0) << cooked.output;
    ToolRun decoded = run(CODDYAC_DECODE_TOOL, {cmp.string(), "--frames", frames.string()});
    ASSERT_EQ(decoded.status, 0) << decoded.output;

    std::string json = read_text(stats);
    for (const char* key : {"vertices", "triangles", "frames", "bases", "bytes_total", "bytes_connectivity",
                            "bytes_geometry", "bpfv", "connectivity_bits_per_triangle", "kg_error_percent", "max_error",
                            "cook_seconds", "welded_vertices", "render_vertices"}) {
      EXPECT_FALSE(std::isnan(json_field(json, key))) << key << " missing in\n" << json;
    }
    const double vertices = json_field(json, "vertices"), frame_count = json_field(json, "frames");
    EXPECT_EQ(vertices, expected_vertices);
    EXPECT_EQ(frame_count, expected_frames);
    EXPECT_EQ(json_field(json, "bytes_total"), double(fs::file_size(cmp)));
    EXPECT_LT(json_field(json, "bytes_connectivity") + json_field(json, "bytes_geometry"), json_field(json, "bytes_total"));
    EXPECT_NEAR(json_field(json, "bpfv"), fs::file_size(cmp) * 8.0 / (vertices * frame_count), 1e-9);
    EXPECT_LE(json_field(json, "welded_vertices"), vertices);

    std::vector<float> original = read_floats(dump), reconstructed = read_floats(frames);
    ASSERT_EQ(original.size(), size_t(expected_vertices) * expected_frames * 3);
    ASSERT_EQ(reconstructed.size(), original.size());
    double kg = kg_error(original, reconstructed, expected_vertices);
    double reported = json_field(json, "kg_error_percent");
    EXPECT_NEAR(kg, reported, 1e-4 + 1e-3 * reported) << "independent KG vs stats";
    double max_error = 0;
    for (size_t i = 0; i < original.size(); i += 3) {
      double e = 0;
      for (int k = 0; k < 3; ++k) e += (double(original[i + k]) - reconstructed[i + k]) * (double(original[i + k]) - reconstructed[i + k]);
      max_error = std::max(max_error, std::sqrt(e));
    }
    EXPECT_NEAR(max_error, json_field(json, "max_error"), 1e-5 + 1e-3 * max_error);
    last_kg_ = kg;
    last_json_ = json;

    ToolRun info = run(CODDYAC_INFO_TOOL, {cmp.string(), "--json"});
    ASSERT_EQ(info.status, 0) << info.output;
    for (const char* chunk : {"\"MESH\"", "\"TOPO\"", "\"CLIP\"", "\"GEOM\"", "\"SMAP\"", "\"RATR\"", "\"MATL\""}) {
      EXPECT_NE(info.output.find(chunk), std::string::npos) << chunk;
    }
  }

  fs::path dir_;
  double last_kg_ = 0;
  std::string last_json_;
};


uint32_t sample_vertices(uint32_t frames) { return coddyac::cooker::make_sample_animation(frames).vertex_count; }

// Property: the sample cooks within the target error and decodes (frames and OBJ) in source order.
TEST_F(ToolsTest, SampleRoundTrip) {
  fs::path sample = make_sample(24);
  cook_and_check(sample, {"--error", "0.5"}, sample_vertices(24), 24);
  EXPECT_LE(last_kg_, 0.5 * 1.0001);

  fs::path objs = dir_ / "decoded";
  ToolRun decoded = run(CODDYAC_DECODE_TOOL, {(dir_ / "out.cmp").string(), "--obj", objs.string()});
  ASSERT_EQ(decoded.status, 0) << decoded.output;
  size_t files = 0;
  for (const auto& entry : fs::directory_iterator(objs)) files += entry.path().extension() == ".obj";
  EXPECT_EQ(files, 24u);
  // The decoded OBJs cook again (same connectivity in every frame, source vertex count kept).
  ToolRun recooked = run(CODDYAC_COOK_TOOL, {objs.string(), "-o", (dir_ / "again.cmp").string(), "--quiet",
                                         "--stats", (dir_ / "again.json").string()});
  ASSERT_EQ(recooked.status, 0) << recooked.output;
  EXPECT_EQ(json_field(read_text(dir_ / "again.json"), "vertices"), sample_vertices(24));
  EXPECT_EQ(json_field(read_text(dir_ / "again.json"), "triangles"), json_field(last_json_, "triangles"));
}

// Property: a target below what float data allows still cooks (the closest file) and the tool
// says that the target was not met; a reachable target gives no such warning.
TEST_F(ToolsTest, UnreachableTargetIsReported) {
  fs::path sample = make_sample(12);
  ToolRun tight =
      run(CODDYAC_COOK_TOOL, {sample.string(), "-o", (dir_ / "tight.cmp").string(), "--error", "0.000001", "--quiet"});
  ASSERT_EQ(tight.status, 0) << tight.output;  // --quiet: the warning still shows
  EXPECT_NE(tight.output.find("warning: KG error"), std::string::npos) << tight.output;
  EXPECT_NE(tight.output.find("above the target 1e-06%"), std::string::npos) << tight.output;
  ToolRun loose = run(CODDYAC_COOK_TOOL, {sample.string(), "-o", (dir_ / "loose.cmp").string(), "--error", "0.5"});
  ASSERT_EQ(loose.status, 0) << loose.output;
  EXPECT_EQ(loose.output.find("warning"), std::string::npos) << loose.output;
}

// Property: explicit rate parameters and several segments per clip round-trip; each segment is
// listed with its own K, and the segments tile the clip.
TEST_F(ToolsTest, MultiSegmentExplicitBases) {
  fs::path sample = make_sample(40);
  cook_and_check(sample, {"--bases", "6", "--segment-frames", "16", "--coef-step", "0.0005"}, sample_vertices(40), 40);
  ToolRun info = run(CODDYAC_INFO_TOOL, {(dir_ / "out.cmp").string(), "--json"});
  ASSERT_EQ(info.status, 0);
  std::regex segment("\\{\"clip\": 0, \"first_frame\": ([0-9]+), \"frames\": ([0-9]+), \"bases\": ([0-9]+)");
  std::vector<std::pair<int, int>> segments;
  for (auto it = std::sregex_iterator(info.output.begin(), info.output.end(), segment); it != std::sregex_iterator(); ++it) {
    segments.emplace_back(std::stoi((*it)[1]), std::stoi((*it)[2]));
    EXPECT_LE(std::stoi((*it)[3]), 6);
  }
  ASSERT_EQ(segments.size(), 3u) << info.output;
  EXPECT_EQ(segments[0], std::make_pair(0, 16));
  EXPECT_EQ(segments[1], std::make_pair(16, 16));
  EXPECT_EQ(segments[2], std::make_pair(32, 8));
  // A text listing works too.
  ToolRun text = run(CODDYAC_INFO_TOOL, {(dir_ / "out.cmp").string()});
  EXPECT_EQ(text.status, 0);
  EXPECT_NE(text.output.find("GEOM"), std::string::npos);
}

// Property: `coddyac-decode --gpu` (the runtime's Vulkan compute reconstruction, on lavapipe here,
// validation layer on) gives the CPU reference frames within 1e-5 of the model's size, for a
// multi-segment asset; fp16 storage stays within its coarser bound.
TEST_F(ToolsTest, GpuDecodeMatchesCpuDecode) {
  const char* lavapipe = "/usr/share/vulkan/icd.d/lvp_icd.x86_64.json";
  if (fs::exists(lavapipe)) setenv("VK_ICD_FILENAMES", lavapipe, 0);  // else whatever device there is
  fs::path sample = make_sample(40);
  fs::path cmp = dir_ / "gpu.cmp";
  ToolRun cooked = run(CODDYAC_COOK_TOOL, {sample.string(), "-o", cmp.string(), "--segment-frames", "16", "--quiet"});
  ASSERT_EQ(cooked.status, 0) << cooked.output;
  ToolRun cpu = run(CODDYAC_DECODE_TOOL, {cmp.string(), "--frames", (dir_ / "cpu.f32").string()});
  ASSERT_EQ(cpu.status, 0) << cpu.output;
  ToolRun gpu = run(CODDYAC_DECODE_TOOL, {cmp.string(), "--gpu", "--validate", "--frames", (dir_ / "gpu.f32").string()});
  if (gpu.status != 0 && gpu.output.find("built without the Vulkan module") != std::string::npos) {
    GTEST_SKIP() << gpu.output;
  }
  ASSERT_EQ(gpu.status, 0) << gpu.output;
  ToolRun half = run(CODDYAC_DECODE_TOOL, {cmp.string(), "--gpu", "--fp16", "--validate", "--frames",
                                           (dir_ / "half.f32").string()});
  ASSERT_EQ(half.status, 0) << half.output;

  std::vector<float> reference = read_floats(dir_ / "cpu.f32"), on_gpu = read_floats(dir_ / "gpu.f32"),
                     on_gpu_half = read_floats(dir_ / "half.f32");
  ASSERT_EQ(on_gpu.size(), reference.size());
  ASSERT_EQ(on_gpu_half.size(), reference.size());
  float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
  for (size_t i = 0; i < reference.size(); ++i) {
    lo[i % 3] = std::min(lo[i % 3], reference[i]);
    hi[i % 3] = std::max(hi[i % 3], reference[i]);
  }
  const double size = std::sqrt(double(hi[0] - lo[0]) * (hi[0] - lo[0]) + double(hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                double(hi[2] - lo[2]) * (hi[2] - lo[2]));
  double worst = 0, worst_half = 0;
  for (size_t i = 0; i < reference.size(); ++i) {
    worst = std::max(worst, std::abs(double(on_gpu[i]) - reference[i]));
    worst_half = std::max(worst_half, std::abs(double(on_gpu_half[i]) - reference[i]));
  }
  EXPECT_LE(worst, 1e-5 * size);
  EXPECT_LE(worst_half, 2e-3 * size);
  // Options that only make sense with --gpu are refused without it.
  EXPECT_EQ(run(CODDYAC_DECODE_TOOL, {cmp.string(), "--fp16", "--frames", (dir_ / "x.f32").string()}).status, 2);
}

// Property: the same input and options give byte-identical files for 1 and 2 threads.
TEST_F(ToolsTest, OutputIndependentOfThreads) {
  fs::path sample = make_sample(20);
  std::vector<std::vector<uint8_t>> files;
  for (const char* threads : {"1", "2"}) {
    fs::path out = dir_ / (std::string("t") + threads + ".cmp");
    ToolRun r = run(CODDYAC_COOK_TOOL, {sample.string(), "-o", out.string(), "--threads", threads, "--quiet",
                                    "--segment-frames", "8"});
    ASSERT_EQ(r.status, 0) << r.output;
    files.push_back(read_bytes(out));
  }
  EXPECT_FALSE(files[0].empty());
  EXPECT_TRUE(files[0] == files[1]);
}

// Property: bad input fails with status 1 and a message naming the problem (the first bad frame,
// also when several threads read the frames), and leaves no output.
TEST_F(ToolsTest, BadInputFailsWithoutOutput) {
  fs::path out = dir_ / "bad.cmp";
  auto expect_failure = [&](const fs::path& input, const std::string& message_part) {
    for (const char* threads : {"1", "3"}) {
      ToolRun r = run(CODDYAC_COOK_TOOL, {input.string(), "-o", out.string(), "--quiet", "--threads", threads});
      EXPECT_EQ(r.status, 1) << r.output;
      EXPECT_NE(r.output.find("coddyac-cook: error: "), std::string::npos) << r.output;
      EXPECT_NE(r.output.find(message_part), std::string::npos) << threads << " threads: " << r.output;
      EXPECT_FALSE(fs::exists(out));
      EXPECT_EQ(temporary_files(dir_), 0u);
    }
  };
  expect_failure(dir_ / "missing", "missing");

  auto frame_set = [&](const std::string& name) {
    fs::path folder = dir_ / name;
    fs::create_directories(folder);
    for (int f = 1; f <= 3; ++f) {
      std::ofstream(folder / (std::to_string(f) + ".obj")) << "v 0 0 0\nv 1 0 " << f << "\nv 0 1 0\nv 1 1 1\nf 1 2 3\nf 2 4 3\n";
    }
    return folder;
  };
  fs::path vertex_count = frame_set("count");
  std::ofstream(vertex_count / "10.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  expect_failure(vertex_count, "count/10.obj: 3 vertices, expected 4");

  fs::path faces = frame_set("faces");
  std::ofstream(faces / "2.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 1\nf 1 2 3\nf 3 4 2\n";
  expect_failure(faces, "faces/2.obj: faces differ");

  fs::path nan = frame_set("nan");
  std::ofstream(nan / "3.obj") << "v 0 0 0\nv 1 nan 0\nv 0 1 0\nv 1 1 1\nf 1 2 3\nf 2 4 3\n";
  expect_failure(nan, "nan/3.obj:2: coordinate 'nan' is not finite");

  fs::path garbage = frame_set("garbage");
  std::ofstream(garbage / "2.obj") << "v 0 0 0\nv 1 0 zero\nv 0 1 0\nv 1 1 1\nf 1 2 3\nf 2 4 3\n";
  expect_failure(garbage, "garbage/2.obj:2: 'zero' is not a number");
  std::ofstream(garbage / "3.obj") << "v 0 0 0\nv 1 nan 0\nv 0 1 0\nv 1 1 1\nf 1 2 3\nf 2 4 3\n";
  expect_failure(garbage, "garbage/2.obj:2: 'zero' is not a number");  // 3.obj is bad too, later

  fs::path empty = dir_ / "empty";
  fs::create_directories(empty);
  expect_failure(empty, "no .obj files");

  // Bad usage: status 2 with the usage text.
  ToolRun usage = run(CODDYAC_COOK_TOOL, {frame_set("usage").string()});
  EXPECT_EQ(usage.status, 2);
  EXPECT_NE(usage.output.find("usage: coddyac-cook"), std::string::npos);
  EXPECT_EQ(run(CODDYAC_COOK_TOOL, {frame_set("usage2").string(), "-o", out.string(), "--error", "1", "--bases", "4"}).status, 2);
  EXPECT_EQ(run(CODDYAC_DECODE_TOOL, {}).status, 2);
  EXPECT_EQ(run(CODDYAC_INFO_TOOL, {"--bogus"}).status, 2);
  EXPECT_EQ(run(CODDYAC_MAKE_SAMPLE_TOOL, {}).status, 2);
}

// Property: coordinates below the float range read as 0, above it are refused with that reason;
// frames beyond the position budget are refused before they are read. ".OBJ" files and "vt u"
// lines (v defaults to 0) are read.
TEST_F(ToolsTest, CoordinateRangeAndSizeLimits) {
  fs::path tiny = dir_ / "tiny";
  fs::create_directories(tiny);
  for (int f = 1; f <= 3; ++f)
    std::ofstream(tiny / (std::to_string(f) + ".OBJ")) << "v 1e-50 0 0\nv 1 0 -1e-400\nv 0 1 " << f
                                                       << "\nvt 0.5\nf 1/1 2/1 3/1\n";
  fs::path out = dir_ / "tiny.cmp", dump = dir_ / "tiny.f32";
  ToolRun r = run(CODDYAC_COOK_TOOL, {tiny.string(), "-o", out.string(), "--dump-frames", dump.string(), "--quiet"});
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(read_floats(dump).size(), 3u * 3 * 3);
  EXPECT_EQ(read_floats(dump)[0], 0.0f);

  std::ofstream(tiny / "2.OBJ") << "v 0 0 0\nv 1 0 1e39\nv 0 1 0\nvt 0.5\nf 1/1 2/1 3/1\n";
  r = run(CODDYAC_COOK_TOOL, {tiny.string(), "-o", (dir_ / "big.cmp").string(), "--quiet"});
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("tiny/2.OBJ:2: coordinate '1e39' is beyond the float range"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "big.cmp"));

  coddyac::cooker::ObjSequenceOptions options;
  options.max_position_bytes = 2 * 3 * 3 * sizeof(float);  // two frames of three vertices
  fs::path three = dir_ / "three";
  fs::create_directories(three);
  for (int f = 1; f <= 3; ++f) std::ofstream(three / (std::to_string(f) + ".obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  auto imported = coddyac::cooker::import_obj_sequence(three.string(), options);
  ASSERT_FALSE(imported.ok());
  EXPECT_EQ(imported.error().code, coddyac::ErrorCode::limit_exceeded);
}

// Property: an OBJ sequence's texture coordinates reach the asset, each source vertex its own
// (they had all come out 0); a vertex with two of them (a seam the format cannot split) drops
// them with a warning.
TEST_F(ToolsTest, ObjTextureCoordinatesReachTheAsset) {
  const float uv[4][2] = {{0.125f, 0.25f}, {0.75f, 0.0f}, {1.0f, 0.875f}, {0.5f, 0.5f}};
  auto write_frames = [&](const fs::path& folder, const char* faces) {
    fs::create_directories(folder);
    for (int f = 1; f <= 2; ++f) {
      std::ofstream obj(folder / (std::to_string(f) + ".obj"));
      obj << "v 0 0 0\nv 1 0 " << f << "\nv 1 1 0\nv 0 1 0\n";
      for (const auto& t : uv) obj << "vt " << t[0] << " " << t[1] << "\n";
      obj << faces;
    }
  };
  const fs::path quad = dir_ / "quad";
  write_frames(quad, "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n");
  auto imported = coddyac::cooker::import_obj_sequence(quad.string());
  ASSERT_TRUE(imported.ok()) << imported.error().describe();
  ASSERT_EQ(imported->texcoords.size(), 8u);
  for (int v = 0; v < 4; ++v) {
    EXPECT_EQ(imported->texcoords[2 * v], uv[v][0]) << "vertex " << v;
    EXPECT_EQ(imported->texcoords[2 * v + 1], uv[v][1]) << "vertex " << v;
  }
  const fs::path cmp = dir_ / "quad.cmp";
  ToolRun cooked = run(CODDYAC_COOK_TOOL, {quad.string(), "-o", cmp.string(), "--quiet"});
  ASSERT_EQ(cooked.status, 0) << cooked.output;
  auto asset = coddyac::Asset::open_file(cmp.string());
  ASSERT_TRUE(asset.ok()) << asset.error().describe();
  auto topology = asset->decode_topology();
  ASSERT_TRUE(topology.ok()) << topology.error().describe();
  ASSERT_EQ(topology->texcoords.size(), size_t(topology->render_vertex_count()) * 2);
  for (uint32_t s = 0; s < 4; ++s) {
    const uint32_t r = topology->source_to_render[s];
    EXPECT_EQ(topology->texcoords[2 * r], uv[s][0]) << "source vertex " << s;
    EXPECT_EQ(topology->texcoords[2 * r + 1], uv[s][1]) << "source vertex " << s;
  }

  const fs::path seam = dir_ / "seam";
  write_frames(seam, "f 1/1 2/2 3/3\nf 1/4 3/3 4/4\n");
  auto seamed = coddyac::cooker::import_obj_sequence(seam.string());
  ASSERT_TRUE(seamed.ok()) << seamed.error().describe();
  EXPECT_TRUE(seamed->texcoords.empty());
  EXPECT_TRUE(std::any_of(seamed->warnings.begin(), seamed->warnings.end(),
                          [](const std::string& w) { return w.find("several texture coordinates") != std::string::npos; }));
}

// Property: frames are read in natural numeric order of their names (2.obj before 10.obj), not in
// byte order; the frame data itself says which file it came from.
TEST_F(ToolsTest, FramesAreReadInNaturalOrder) {
  const fs::path folder = dir_ / "numbered";
  fs::create_directories(folder);
  const int numbers[] = {10, 2, 1, 100, 9};
  for (int n : numbers) std::ofstream(folder / (std::to_string(n) + ".obj")) << "v " << n << " 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  auto imported = coddyac::cooker::import_obj_sequence(folder.string());
  ASSERT_TRUE(imported.ok()) << imported.error().describe();
  ASSERT_EQ(imported->clips.at(0).frame_count, 5u);
  const float expected[] = {1, 2, 9, 10, 100};
  for (uint32_t f = 0; f < 5; ++f) EXPECT_EQ(imported->frame_positions(f)[0], expected[f]) << "frame " << f;
}

// Property: decode --obj replaces a folder of .obj frames, but never one that holds anything else.
TEST_F(ToolsTest, DecodeObjNeverReplacesAFolderWithOtherFiles) {
  fs::path sample = make_sample(4);
  const fs::path cmp = dir_ / "s.cmp";
  ASSERT_EQ(run(CODDYAC_COOK_TOOL, {sample.string(), "-o", cmp.string(), "--quiet"}).status, 0);
  const fs::path mine = dir_ / "mine";
  fs::create_directories(mine);
  std::ofstream(mine / "notes.txt") << "keep me";
  ToolRun r = run(CODDYAC_DECODE_TOOL, {cmp.string(), "--obj", mine.string()});
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("holds files other than .obj"), std::string::npos) << r.output;
  EXPECT_EQ(read_text(mine / "notes.txt"), "keep me");
  // A folder of frames from an earlier decode is replaced.
  const fs::path frames = dir_ / "frames";
  ASSERT_EQ(run(CODDYAC_DECODE_TOOL, {cmp.string(), "--obj", frames.string()}).status, 0);
  ASSERT_EQ(run(CODDYAC_DECODE_TOOL, {cmp.string(), "--obj", frames.string()}).status, 0);
}

// Property: outputs that would overwrite the input or each other are refused as usage errors
// (nothing written); a failure at the last output leaves the earlier ones unwritten too.
TEST_F(ToolsTest, OutputsNeverClobberInputOrEachOther) {
  fs::path sample = make_sample(6);
  fs::path out = dir_ / "out.cmp";
  ToolRun same = run(CODDYAC_COOK_TOOL, {sample.string(), "-o", out.string(), "--stats", out.string(), "--quiet"});
  EXPECT_EQ(same.status, 2) << same.output;
  EXPECT_NE(same.output.find("name the same file"), std::string::npos) << same.output;
  fs::path first_frame;
  for (const auto& entry : fs::directory_iterator(sample))
    if (entry.path().extension() == ".obj") first_frame = entry.path();
  const std::vector<uint8_t> frame_bytes = read_bytes(first_frame);
  ToolRun into = run(CODDYAC_COOK_TOOL, {sample.string(), "-o", first_frame.string(), "--quiet"});
  EXPECT_EQ(into.status, 2) << into.output;
  EXPECT_EQ(read_bytes(first_frame), frame_bytes);
  EXPECT_FALSE(fs::exists(out));

  ToolRun late = run(CODDYAC_COOK_TOOL, {sample.string(), "-o", out.string(), "--stats", (dir_ / "no" / "s.json").string(),
                                         "--dump-frames", (dir_ / "d.f32").string(), "--quiet"});
  EXPECT_EQ(late.status, 1) << late.output;
  EXPECT_FALSE(fs::exists(out)) << "staged, not renamed";
  EXPECT_FALSE(fs::exists(dir_ / "d.f32"));
  EXPECT_EQ(temporary_files(dir_), 0u);
}

// Property: --stats is valid JSON (UTF-8) whatever bytes the clip name holds.
TEST_F(ToolsTest, StatsAreUtf8WhateverTheClipName) {
  fs::path sample = make_sample(4);
  fs::path stats = dir_ / "s.json";
  ToolRun r = run(CODDYAC_COOK_TOOL, {sample.string(), "-o", (dir_ / "o.cmp").string(), "--stats", stats.string(),
                                      "--clip", "caf\xc3\xa9 \xff\xc0\xaf" "end", "--quiet"});
  ASSERT_EQ(r.status, 0) << r.output;
  ToolRun info = run(CODDYAC_INFO_TOOL, {(dir_ / "o.cmp").string(), "--json"});
  ASSERT_EQ(info.status, 0) << info.output;
  EXPECT_NE(info.output.find("caf\xc3\xa9 \\ufffd\\ufffd\\ufffdend"), std::string::npos) << info.output;
  EXPECT_EQ(info.output.find('\xff'), std::string::npos);
}

// Property: clips whose names map to the same folder are decoded into folders of their own.
TEST_F(ToolsTest, ClipFoldersNeverMerge) {
  coddyac::cooker::SourceAnimation animation = coddyac::cooker::make_sample_animation(4);
  ASSERT_EQ(animation.clips.size(), 1u);
  animation.positions.insert(animation.positions.end(), animation.positions.begin(), animation.positions.end());
  animation.clips[0].name = "a b";
  animation.clips.push_back(animation.clips[0]);
  animation.clips[1].name = "a_b";
  coddyac::cooker::CookOptions options;
  auto cooked = coddyac::cooker::cook_animation(animation, options);
  ASSERT_TRUE(cooked.ok()) << cooked.error().describe();
  ASSERT_TRUE(coddyac::cooker::write_file_atomically((dir_ / "two.cmp").string(), cooked->bytes).ok());
  fs::path objs = dir_ / "objs";
  ToolRun r = run(CODDYAC_DECODE_TOOL, {(dir_ / "two.cmp").string(), "--obj", objs.string()});
  ASSERT_EQ(r.status, 0) << r.output;
  size_t folders = 0;
  for (const auto& entry : fs::directory_iterator(objs)) {
    ++folders;
    size_t frames = 0;
    for (const auto& file : fs::directory_iterator(entry.path())) frames += file.path().extension() == ".obj";
    EXPECT_EQ(frames, 4u) << entry.path();
  }
  EXPECT_EQ(folders, 2u);
}

// Property: a damaged or truncated .cmp is refused by decode (status 1, no output) and info.
TEST_F(ToolsTest, DamagedFilesRefused) {
  fs::path sample = make_sample(12);
  fs::path cmp = dir_ / "good.cmp";
  ASSERT_EQ(run(CODDYAC_COOK_TOOL, {sample.string(), "-o", cmp.string(), "--quiet"}).status, 0);
  std::vector<uint8_t> good = read_bytes(cmp);
  ASSERT_GT(good.size(), 1000u);
  fs::path frames = dir_ / "frames.f32", objs = dir_ / "objs";
  // A few positions across the file: header, table of contents, tables, topology, geometry.
  for (size_t position : {size_t(9), size_t(70), good.size() / 4, good.size() / 2, good.size() - 3}) {
    for (bool truncate : {false, true}) {
      std::vector<uint8_t> bad = good;
      if (truncate) {
        bad.resize(position);
      } else {
        bad[position] ^= 0x10;
      }
      fs::path damaged = dir_ / "damaged.cmp";
      std::ofstream(damaged, std::ios::binary).write(reinterpret_cast<const char*>(bad.data()), std::streamsize(bad.size()));
      ToolRun decoded = run(CODDYAC_DECODE_TOOL, {damaged.string(), "--frames", frames.string()});
      EXPECT_EQ(decoded.status, 1) << position << " " << decoded.output;
      EXPECT_FALSE(fs::exists(frames));
      ToolRun as_obj = run(CODDYAC_DECODE_TOOL, {damaged.string(), "--obj", objs.string()});
      EXPECT_EQ(as_obj.status, 1);
      EXPECT_FALSE(fs::exists(objs));
      EXPECT_EQ(run(CODDYAC_INFO_TOOL, {damaged.string()}).status, 1);
      EXPECT_EQ(temporary_files(dir_), 0u);
    }
  }
}

// The shared real sequences: unpacked into the test's folder, cooked, decoded, compared.
class SequenceTest : public ToolsTest {
 protected:
  void check(const std::string& folder, const std::string& name, uint32_t vertices, uint32_t frames,
             const std::vector<std::string>& options) {
    std::string relative = folder + "/" + name + ".tar.xz";
    if (!coddyac::test::has_asset(relative)) GTEST_SKIP() << coddyac::test::missing_asset_message(relative);
    fs::path unpacked = dir_ / "unpacked";
    fs::create_directories(unpacked);
    std::string command = "tar xJf ";
    command.append(quote((coddyac::test::assets_dir() / relative).string())).append(" -C ").append(quote(unpacked.string()));
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
    fs::path sequence = unpacked / name;
    ASSERT_TRUE(fs::is_directory(sequence)) << sequence;
    cook_and_check(sequence, options, vertices, frames);
    std::printf("[ %s ] %s\n", name.c_str(), last_json_.c_str());
  }
};

// Property (each sequence): cooking at a target error gives frames within that error when
// decoded, measured independently here, with consistent stats.
TEST_F(SequenceTest, ChickenCrossing) {
  check("seq-chickenCrossing", "chickenCrossing", 3030, 400, {"--error", "1.0", "--segment-frames", "100", "--threads", "2"});
  EXPECT_LE(last_kg_, 1.0 * 1.0001);
}
TEST_F(SequenceTest, Cow) {
  check("seq-pcow", "pcow", 2904, 204, {"--error", "0.5", "--threads", "2"});
  EXPECT_LE(last_kg_, 0.5 * 1.0001);
  EXPECT_EQ(json_field(last_json_, "period_frames"), 0.0) << "the cow's motion does not repeat";
}
// Property: a textured, skinned glTF cooks and decodes in its source vertex order within the
// error the stats report, which meets the target over source vertices although UV seams weigh
// some welded vertices more; its seams give more render than welded vertices, and the image is
// embedded.
TEST_F(ToolsTest, GltfCesiumMan) {
  const std::string relative = "gltf-CesiumMan/glTF-Binary/CesiumMan.glb";
  if (!coddyac::test::has_asset(relative)) GTEST_SKIP() << coddyac::test::missing_asset_message(relative);
  cook_and_check(coddyac::test::assets_dir() / relative, {"--error", "0.5"}, 3273, 61);
  EXPECT_LE(last_kg_, 0.5 * 1.0001);
  EXPECT_GT(json_field(last_json_, "render_vertices"), json_field(last_json_, "welded_vertices"));
  EXPECT_GT(json_field(last_json_, "bytes_images"), 0);
  ToolRun info = run(CODDYAC_INFO_TOOL, {(dir_ / "out.cmp").string()});
  EXPECT_NE(info.output.find("IMAG"), std::string::npos) << info.output;
}

// Also: horse's 48 frames are two 24-frame gallop cycles, which the cooker finds (its basis and
// mean are then predicted one cycle back).
TEST_F(SequenceTest, HorseGallop) {
  check("seq-horse-gallop", "horse-gallop", 8431, 48, {"--error", "0.5", "--threads", "2"});
  EXPECT_LE(last_kg_, 0.5 * 1.0001);
  EXPECT_EQ(json_field(last_json_, "period_frames"), 24.0);
}

}  // namespace
