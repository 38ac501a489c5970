// coddyac-cook: an OBJ sequence or a glTF file to a .cmp asset (see the usage text).
#include <algorithm>
#include <coddyac/cooker/container_writer.h>
#include <coddyac/cooker/cook.h>
#include <coddyac/cooker/obj_import.h>
#ifdef CODDYAC_TOOLS_HAVE_GLTF
#include <coddyac/cooker/gltf_import.h>
#endif

#include "tool_support.h"

#include <bit>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <new>
#include <string>
#include <vector>

namespace {

using namespace coddyac;

constexpr const char* kTool = "coddyac-cook";
constexpr const char* kUsage =
    "usage: coddyac-cook INPUT -o OUT.cmp [options]\n"
    "  INPUT: a directory of per-frame .obj files (natural numeric order) or a .gltf/.glb file\n"
    "  --error PCT          target KG error in percent over the whole asset (default 0.2)\n"
    "  --bases K            explicit number of PCA bases instead of a target error, with\n"
    "    --coef-step D      coefficient quantization step, relative to the segment's size (default 1/4096)\n"
    "    --basis-step Q     basis and mean quantization step, relative (default 1/4096)\n"
    "  --segment-frames N   split clips into segments of N frames, each with its own basis\n"
    "  --fps F              frame rate of an OBJ sequence, sampling rate of glTF animations (default 30)\n"
    "  --clip NAME          OBJ: the clip's name (default: the directory's); glTF: import this\n"
    "                       animation (repeatable; default: all)\n"
    "  --stats FILE.json    write statistics (sizes, rates, measured error)\n"
    "  --dump-frames FILE   write the input frames: float32 LE, frames x source vertices x 3\n"
    "  --threads N          worker threads (output is identical for any N; default 1)\n"
    "  --fast-decode        no per-row prediction fit: decodes 1.2-1.35x faster, files 4-16% larger\n"
    "  --quiet              no progress bar and no summary (warnings and errors are still printed)\n";

struct Arguments {
  std::string input, output, stats, dump_frames;
  bool have_error = false, have_bases = false, have_coef = false, have_basis = false, quiet = false;
  bool fast_decode = false;
  double error = 0.2;
  cooker::GeometryParams params;
  uint32_t segment_frames = 0, threads = 1;
  float fps = 30.0f;
  std::vector<std::string> clips;
};

// Returns an empty string on success, else the usage problem.
std::string parse_arguments(int argc, char** argv, Arguments& a) {
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    auto value = [&](const char* what) -> const char* {
      if (i + 1 >= argc) return nullptr;
      (void)what;
      return argv[++i];
    };
    auto need = [&](const std::string& option) { return option + " needs a value"; };
    if (arg == "-o" || arg == "--output") {
      const char* v = value("path");
      if (!v) return need(arg);
      a.output = v;
    } else if (arg == "--error") {
      const char* v = value("pct");
      if (!v || !tools::parse_number(std::string_view(v), a.error) || !(a.error > 0) || a.error > 100) {
        return "--error needs a percentage in (0, 100]";
      }
      a.have_error = true;
    } else if (arg == "--bases") {
      const char* v = value("k");
      if (!v || !tools::parse_number(std::string_view(v), a.params.basis_count) || a.params.basis_count == 0 ||
          a.params.basis_count > 1024) {
        return "--bases needs a count in 1..1024";
      }
      a.have_bases = true;
    } else if (arg == "--coef-step" || arg == "--basis-step") {
      const char* v = value("step");
      double step = 0;
      if (!v || !tools::parse_number(std::string_view(v), step) || !(step >= 1e-9) || step >= 1) {
        return arg + " needs a relative step in [1e-9, 1)";
      }
      (arg == "--coef-step" ? a.params.coefficient_step : a.params.basis_step) = step;
      (arg == "--coef-step" ? a.have_coef : a.have_basis) = true;
    } else if (arg == "--segment-frames") {
      const char* v = value("n");
      if (!v || !tools::parse_number(std::string_view(v), a.segment_frames) || a.segment_frames == 0 ||
          a.segment_frames > 65536) {
        return "--segment-frames needs a count in 1..65536";
      }
    } else if (arg == "--fps") {
      const char* v = value("f");
      if (!v || !tools::parse_number(std::string_view(v), a.fps) || !(a.fps >= 0.001f) || a.fps > 1000) {
        return "--fps needs a frame rate in [0.001, 1000]";
      }
    } else if (arg == "--clip") {
      const char* v = value("name");
      if (!v || !*v) return need(arg);
      a.clips.push_back(v);
    } else if (arg == "--stats") {
      const char* v = value("file");
      if (!v) return need(arg);
      a.stats = v;
    } else if (arg == "--dump-frames") {
      const char* v = value("file");
      if (!v) return need(arg);
      a.dump_frames = v;
    } else if (arg == "--threads") {
      const char* v = value("n");
      if (!v || !tools::parse_number(std::string_view(v), a.threads) || a.threads == 0 || a.threads > 256) {
        return "--threads needs a count in 1..256";
      }
    } else if (arg == "--quiet" || arg == "-q") {
      a.quiet = true;
    } else if (arg == "--fast-decode") {
      a.fast_decode = true;
    } else if (!arg.empty() && arg[0] != '-' && a.input.empty()) {
      a.input = arg;
    } else {
      return "unexpected argument '" + arg + "'";
    }
  }
  if (a.input.empty()) return "no input";
  if (a.output.empty()) return "no output (-o OUT.cmp)";
  if (a.have_error && a.have_bases) return "--error and --bases exclude each other";
  if ((a.have_coef || a.have_basis) && !a.have_bases) return "--coef-step and --basis-step go with --bases";
  return {};
}

std::string stats_json(const cooker::CookStats& s, double seconds, const Arguments& a) {
  std::string j = "{\n";
  auto field = [&](const char* name, const std::string& value, bool last = false) {
    j += "  ";
    j += tools::json_string(name);
    j += ": ";
    j += value;
    j += last ? "\n" : ",\n";
  };
  auto number = [](double v) { return tools::json_number(v); };
  field("input", tools::json_string(a.input));
  field("vertices", std::to_string(s.source_vertices));
  field("render_vertices", std::to_string(s.render_vertices));
  field("welded_vertices", std::to_string(s.welded_vertices));
  field("triangles", std::to_string(s.triangles));
  field("frames", std::to_string(s.frames));
  field("clips", std::to_string(s.clips));
  field("bases", std::to_string(s.max_bases));
  field("mode", tools::json_string(a.have_bases ? "bases" : "error"));
  if (!a.have_bases) field("target_error_percent", number(a.error));
  field("bytes_total", std::to_string(s.bytes_total));
  field("bytes_connectivity", std::to_string(s.bytes_connectivity));
  field("bytes_geometry", std::to_string(s.bytes_geometry));
  field("bytes_images", std::to_string(s.bytes_images));
  field("bpfv", number(s.bits_per_frame_vertex));
  // Without embedded textures, which are not part of the animation (CesiumMan: 210 KB of JPEG).
  field("bpfv_without_images", number(double(s.bytes_total - s.bytes_images) * 8.0 /
                                      (double(s.source_vertices) * std::max(1u, s.frames))));
  field("connectivity_bits_per_triangle", number(s.connectivity_bits_per_triangle));
  field("kg_error_percent", number(s.kg_error_percent));
  field("max_error", number(s.max_error));
  std::string segments = "[";
  for (size_t i = 0; i < s.segments.size(); ++i) {
    const cooker::SegmentStats& seg = s.segments[i];
    segments += i ? ",\n    " : "\n    ";
    segments += "{\"clip\": " + std::to_string(seg.clip) + ", \"first_frame\": " + std::to_string(seg.first_frame) +
                ", \"frames\": " + std::to_string(seg.frame_count) + ", \"bases\": " + std::to_string(seg.basis_count) +
                ", \"bytes\": " + std::to_string(seg.bytes) + ", \"kg_error_percent\": " + number(seg.kg_error_percent) +
                ", \"period_frames\": " + std::to_string(seg.period_frames) + "}";
  }
  segments += s.segments.empty() ? "]" : "\n  ]";
  field("segments", segments);
  field("threads", std::to_string(a.threads));
  field("cook_seconds", number(seconds), true);
  return j + "}\n";
}

bool ends_with(const std::string& text, const char* suffix) {
  size_t n = std::strlen(suffix);
  if (text.size() < n) return false;
  for (size_t i = 0; i < n; ++i) {
    if (std::tolower(static_cast<unsigned char>(text[text.size() - n + i])) != suffix[i]) return false;
  }
  return true;
}

}  // namespace

// Outputs that would overwrite the input (the glTF, or a frame of the OBJ folder) or each other.
std::string output_conflict(const Arguments& a) {
  namespace fs = std::filesystem;
  std::error_code error;
  const fs::path input = fs::weakly_canonical(a.input, error);
  std::vector<std::pair<const char*, fs::path>> outputs;
  for (const auto& [option, path] : {std::pair{"-o", &a.output}, std::pair{"--dump-frames", &a.dump_frames},
                                     std::pair{"--stats", &a.stats}}) {
    if (path->empty()) continue;
    const fs::path resolved = fs::weakly_canonical(*path, error);
    if (resolved == input) return std::string(option) + " would overwrite the input";
    if (resolved.parent_path() == input && ends_with(resolved.string(), ".obj"))
      return std::string(option) + " would write a frame into the input folder";
    for (const auto& [other, other_path] : outputs)
      if (resolved == other_path) return std::string(option) + " and " + other + " name the same file";
    outputs.emplace_back(option, resolved);
  }
  return {};
}

int run(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "-h") == 0 || std::strcmp(argv[i], "--help") == 0) {
      std::fputs(kUsage, stdout);
      return tools::kExitOk;
    }
  }
  Arguments a;
  if (std::string problem = parse_arguments(argc, argv, a); !problem.empty()) {
    return tools::usage_error(kTool, problem, kUsage);
  }
  if (std::string problem = output_conflict(a); !problem.empty()) return tools::usage_error(kTool, problem, kUsage);
  auto start = std::chrono::steady_clock::now();
  tools::ProgressBar bar(!a.quiet);

  Result<cooker::SourceAnimation> animation = make_error(ErrorCode::internal, "no importer ran");
  if (ends_with(a.input, ".gltf") || ends_with(a.input, ".glb")) {
#ifdef CODDYAC_TOOLS_HAVE_GLTF
    cooker::GltfImportOptions options;
    options.frames_per_second = a.fps;
    options.clip_names = a.clips;
    animation = cooker::import_gltf(a.input, options);
#else
    return tools::fail(kTool, a.input + ": this build has no glTF importer");
#endif
  } else {
    if (a.clips.size() > 1) return tools::usage_error(kTool, "an OBJ sequence is one clip: give --clip once", kUsage);
    std::error_code error;
    if (!std::filesystem::is_directory(a.input, error)) return tools::fail(kTool, a.input + ": no such directory");
    cooker::ObjSequenceOptions options;
    options.frames_per_second = a.fps;
    if (!a.clips.empty()) options.clip_name = a.clips[0];
    options.progress = [&](uint32_t done, uint32_t total) { bar.update("reading", done, total); };
    options.threads = a.threads;
    animation = cooker::import_obj_sequence(a.input, options);
  }
  if (!animation) {
    bar.finish();
    return tools::fail(kTool, animation.error().message);
  }
  // Warnings are printed even with --quiet: a build that cooks quietly must still hear them.
  for (const std::string& warning : animation->warnings) {
    bar.finish();
    std::fprintf(stderr, "%s: warning: %s\n", kTool, warning.c_str());
  }

  cooker::CookOptions options;
  options.explicit_parameters = a.have_bases;
  options.target_kg_error_percent = a.error;
  options.parameters = a.params;
  options.segment_frames = a.segment_frames;
  options.threads = a.threads;
  options.row_fit = a.fast_decode ? cooker::RowFit::never : cooker::RowFit::where_it_pays;
  options.progress = [&](const char* stage, uint32_t done, uint32_t total) { bar.update(stage, done, total); };
  auto cooked = cooker::cook_animation(*animation, options);
  bar.finish();
  if (!cooked) return tools::fail(kTool, cooked.error().message);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  // Every output staged before any is renamed into place: a failure leaves none of them new.
  cooker::StagedFiles outputs;
  if (auto staged = outputs.stage(a.output, cooked->bytes); !staged) return tools::fail(kTool, staged.error().message);
  if (!a.dump_frames.empty()) {
    const std::vector<float>& p = animation->positions;
    std::span<const uint8_t> bytes(reinterpret_cast<const uint8_t*>(p.data()), p.size() * sizeof(float));
    static_assert(std::endian::native == std::endian::little, "frame dumps are written in native (little-endian) order");
    if (auto staged = outputs.stage(a.dump_frames, bytes); !staged) return tools::fail(kTool, staged.error().message);
  }
  if (!a.stats.empty()) {
    std::string json = stats_json(cooked->stats, seconds, a);
    std::span<const uint8_t> bytes(reinterpret_cast<const uint8_t*>(json.data()), json.size());
    if (auto staged = outputs.stage(a.stats, bytes); !staged) return tools::fail(kTool, staged.error().message);
  }
  if (auto committed = outputs.commit(); !committed) return tools::fail(kTool, committed.error().message);
  if (a.have_bases && cooked->stats.max_bases < a.params.basis_count) {
    std::fprintf(stderr, "%s: warning: --bases %u is more than the data has: %u (a segment has at most min(vertices, 3 x frames))\n",
                 kTool, a.params.basis_count, cooked->stats.max_bases);
  }
  if (!a.have_bases && cooked->stats.kg_error_percent > a.error) {
    // The file is the closest the cooker gets (every basis, the finest steps it tries); say so
    // rather than let a build believe the target was met.
    std::fprintf(stderr,
                 "%s: warning: KG error %.4g%% is above the target %.4g%%: no number of bases and steps reaches it "
                 "(float positions and the finest steps leave a floor near 2e-4 %% on the shared assets)\n",
                 kTool, cooked->stats.kg_error_percent, a.error);
  }
  if (!a.quiet) {
    const cooker::CookStats& s = cooked->stats;
    std::fprintf(stderr,
                 "%s: %u vertices (%u welded), %u triangles, %u frames -> %llu bytes, %.3f bpfv, KG error %.4f%%, "
                 "%.1f s\n",
                 a.output.c_str(), s.source_vertices, s.welded_vertices, s.triangles, s.frames,
                 static_cast<unsigned long long>(s.bytes_total), s.bits_per_frame_vertex, s.kg_error_percent, seconds);
  }
  return tools::kExitOk;
}

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::bad_alloc&) {
    // Every importer and encoder reports the allocations it can foresee; this is the rest.
    return tools::fail(kTool, "out of memory");
  }
}
