// coddyac-make-sample OUT_DIR [--frames N]: the built-in sample animation as a per-frame OBJ sequence.
#include <coddyac/cooker/obj_export.h>
#include <coddyac/cooker/sample_animation.h>

#include "tool_support.h"

#include <cstdio>
#include <string>

namespace {

constexpr const char* kTool = "coddyac-make-sample";
constexpr const char* kUsage =
    "usage: coddyac-make-sample OUT_DIR [--frames N]\n"
    "  Writes the built-in sample animation (flag, torus, tentacle, balls) as OUT_DIR/0000.obj ...\n"
    "  --frames N   number of frames (default 96, 1..10000)\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace coddyac;
  std::string out_dir;
  uint32_t frames = 96;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--frames" && i + 1 < argc) {
      if (!tools::parse_number(argv[++i], frames) || frames == 0 || frames > 10000) {
        return tools::usage_error(kTool, "--frames needs a number in 1..10000", kUsage);
      }
    } else if (arg == "-h" || arg == "--help") {
      std::fputs(kUsage, stdout);
      return tools::kExitOk;
    } else if (!arg.empty() && arg[0] != '-' && out_dir.empty()) {
      out_dir = arg;
    } else {
      return tools::usage_error(kTool, "unexpected argument '" + arg + "'", kUsage);
    }
  }
  if (out_dir.empty()) return tools::usage_error(kTool, "no output directory", kUsage);

  cooker::SourceAnimation sample = cooker::make_sample_animation(frames);
  auto staging = cooker::StagingDirectory::create(out_dir);
  if (!staging) return tools::fail(kTool, staging.error().message);
  for (uint32_t f = 0; f < frames; ++f) {
    std::span<const float> positions(sample.frame_positions(f), size_t(sample.vertex_count) * 3);
    char name[32];
    std::snprintf(name, sizeof name, "%04u.obj", f);
    if (auto written = staging->write_file(name, cooker::obj_text(positions, sample.triangles)); !written) {
      return tools::fail(kTool, written.error().message);
    }
  }
  if (auto committed = staging->commit(); !committed) return tools::fail(kTool, committed.error().message);
  std::printf("%s: %u frames, %u vertices, %zu triangles\n", out_dir.c_str(), frames, sample.vertex_count,
              sample.triangles.size() / 3);
  return tools::kExitOk;
}
