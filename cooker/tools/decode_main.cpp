// coddyac-decode: a .cmp asset back to frames (raw float32 or OBJ files), in source vertex order.
#include <coddyac/asset.h>
#include <coddyac/cooker/container_writer.h>
#include <coddyac/cooker/obj_export.h>

#include "frame_producer.h"
#include "tool_support.h"

#include <bit>
#include <cstdio>
#include <cstring>
#include <new>
#include <set>
#include <string>
#include <vector>

namespace {

using namespace coddyac;

constexpr const char* kTool = "coddyac-decode";
constexpr const char* kUsage =
    "usage: coddyac-decode IN.cmp [--clip NAME|INDEX] [--gpu [--fp16] [--validate]] (--frames OUT.f32 | --obj DIR)\n"
    "  --clip NAME|INDEX  only this clip (default: all clips, one after another)\n"
    "  --gpu              reconstruct with the Vulkan compute shader (any device, lavapipe included)\n"
    "  --fp16             with --gpu: half-precision coefficients and basis on the GPU\n"
    "  --validate         with --gpu: enable the Vulkan validation layer; any message is an error\n"
    "  --frames OUT.f32   float32 little-endian, frames x source vertices x 3 (as coddyac-cook --dump-frames)\n"
    "  --obj DIR          one OBJ per frame (DIR/0000.obj ...; with several clips DIR/<clip>/0000.obj ...,\n"
    "                     _clip<index> added to a name another clip took), triangles over source vertex indices\n"
    "  A damaged or truncated file is an error (exit status 1) and nothing is written.\n";

// A file or folder name from a clip name: letters, digits, '-', '_' and '.'; others become '_'.
std::string safe_name(const std::string& name, uint32_t index) {
  std::string out;
  for (char c : name) {
    bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_' || c == '.';
    out += ok ? c : '_';
  }
  if (out.empty() || out[0] == '.') out = "clip" + std::to_string(index) + out;
  return out;
}

}  // namespace

int run(int argc, char** argv) {
  std::string input, clip_arg, frames_path, obj_dir;
  bool have_clip = false, use_gpu = false;
  tools::GpuReconstructorOptions gpu_options;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      std::fputs(kUsage, stdout);
      return tools::kExitOk;
    } else if (arg == "--gpu") {
      use_gpu = true;
    } else if (arg == "--fp16") {
      gpu_options.fp16 = true;
    } else if (arg == "--validate") {
      gpu_options.validation = true;
    } else if ((arg == "--clip" || arg == "--frames" || arg == "--obj") && i + 1 < argc) {
      std::string value = argv[++i];
      if (arg == "--clip") {
        clip_arg = value;
        have_clip = true;
      } else {
        (arg == "--frames" ? frames_path : obj_dir) = value;
      }
    } else if (!arg.empty() && arg[0] != '-' && input.empty()) {
      input = arg;
    } else {
      return tools::usage_error(kTool, "unexpected argument '" + arg + "'", kUsage);
    }
  }
  if (input.empty()) return tools::usage_error(kTool, "no input", kUsage);
  if (frames_path.empty() == obj_dir.empty()) return tools::usage_error(kTool, "give one of --frames and --obj", kUsage);
  if ((gpu_options.fp16 || gpu_options.validation) && !use_gpu)
    return tools::usage_error(kTool, "--fp16 and --validate go with --gpu", kUsage);

  auto asset = Asset::open_file(input);
  if (!asset) return tools::fail(kTool, asset.error().describe());
  std::vector<uint32_t> clips;
  if (have_clip) {
    int32_t found = asset->find_clip(clip_arg);
    uint32_t index = 0;
    if (found >= 0) {
      clips.push_back(uint32_t(found));
    } else if (tools::parse_number(std::string_view(clip_arg), index) && index < asset->clips().size()) {
      clips.push_back(index);
    } else {
      return tools::fail(kTool, input + ": no clip '" + clip_arg + "'");
    }
  } else {
    for (uint32_t c = 0; c < asset->clips().size(); ++c) clips.push_back(c);
  }
  auto topology = asset->decode_topology();
  if (!topology) return tools::fail(kTool, input + ": " + topology.error().describe());

  tools::ClipReconstructor reconstruct = tools::reconstruct_clip_cpu;
  if (use_gpu) {
    auto gpu = tools::make_gpu_reconstructor(gpu_options);
    if (!gpu) return tools::fail(kTool, "--gpu: " + gpu.error().describe());
    reconstruct = std::move(gpu.value());
  }
  const uint32_t S = topology->source_vertex_count();
  const uint32_t V = topology->vertex_count;
  auto source_vertex_of = [&](uint32_t s) { return topology->render_to_vertex[topology->source_to_render[s]]; };

  if (!frames_path.empty()) {
    static_assert(std::endian::native == std::endian::little, "frames are written in native (little-endian) order");
    std::vector<float> out;
    for (uint32_t c : clips) {
      auto frames = reconstruct(*asset, *topology, c);
      if (!frames) return tools::fail(kTool, input + ": " + frames.error().describe());
      const uint32_t frame_count = asset->clips()[c].frame_count;
      size_t at = out.size();
      out.resize(at + size_t(frame_count) * S * 3);
      for (uint32_t f = 0; f < frame_count; ++f) {
        const float* welded = frames->data() + size_t(f) * V * 3;
        float* o = out.data() + at + size_t(f) * S * 3;
        for (uint32_t s = 0; s < S; ++s) std::memcpy(o + size_t(s) * 3, welded + size_t(source_vertex_of(s)) * 3, 12);
      }
    }
    std::span<const uint8_t> bytes(reinterpret_cast<const uint8_t*>(out.data()), out.size() * sizeof(float));
    if (auto written = cooker::write_file_atomically(frames_path, bytes); !written) {
      return tools::fail(kTool, written.error().message);
    }
    return tools::kExitOk;
  }

  // OBJ: each render vertex drawn as its first source vertex; triangles in render order.
  std::vector<uint32_t> render_source(topology->render_vertex_count(), ~0u);
  for (uint32_t s = S; s-- > 0;) render_source[topology->source_to_render[s]] = s;
  std::vector<uint32_t> triangles(topology->render_triangles.size());
  for (size_t i = 0; i < triangles.size(); ++i) triangles[i] = render_source[topology->render_triangles[i]];

  auto staging = cooker::StagingDirectory::create(obj_dir);
  if (!staging) return tools::fail(kTool, staging.error().message);
  std::vector<float> positions(size_t(S) * 3);
  std::set<std::string> folders;  // clips whose names map to one folder get their index added
  for (uint32_t c : clips) {
    auto frames = reconstruct(*asset, *topology, c);
    if (!frames) return tools::fail(kTool, input + ": " + frames.error().describe());
    std::string folder;
    if (clips.size() > 1) {
      folder = safe_name(asset->clips()[c].name, c);
      while (!folders.insert(folder).second) folder += "_clip" + std::to_string(c);
      folder += "/";
    }
    for (uint32_t f = 0; f < asset->clips()[c].frame_count; ++f) {
      const float* welded = frames->data() + size_t(f) * V * 3;
      for (uint32_t s = 0; s < S; ++s) std::memcpy(positions.data() + size_t(s) * 3, welded + size_t(source_vertex_of(s)) * 3, 12);
      char name[32];
      std::snprintf(name, sizeof name, "%04u.obj", f);
      if (auto written = staging->write_file(folder + name, cooker::obj_text(positions, triangles)); !written) {
        return tools::fail(kTool, written.error().message);
      }
    }
  }
  if (auto committed = staging->commit(); !committed) return tools::fail(kTool, committed.error().message);
  return tools::kExitOk;
}

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::bad_alloc&) {
    return tools::fail(kTool, "out of memory");
  }
}
