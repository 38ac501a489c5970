// coddyac-bench: Coddyac against the codecs a developer would pick instead, on the same frames.
//
//   coddyac-bench INPUT [--errors 0.1,0.2,0.5,1] [--draco-bits 8,10,12,14] [--draco-speed 0]
//                       [--meshopt-bits 10,12,14,16] [--no-peers] [--json FILE] [--svg FILE]
//                       [--threads N] [--quiet]
//
// INPUT: a directory of OBJ frames, or a .gltf/.glb (all clips, one after another). For every
// codec: bytes, bits per vertex per frame, KG error, encode time and the time to decode all frames
// back to fp32 positions; for Coddyac also the GPU memory of the decoded form.
#include "peers.h"
#include "report.h"

#include <coddyac/cooker/gltf_import.h>
#include <coddyac/cooker/mesh_preparation.h>
#include <coddyac/cooker/obj_import.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace coddyac;
using namespace coddyac::bench;

namespace {

struct Arguments {
  std::string input;
  std::vector<double> errors{0.1, 0.2, 0.5, 1.0};
  std::vector<double> draco_bits{8, 10, 12, 14};
  int draco_speed = 0;
  std::vector<double> meshopt_bits{10, 12, 14, 16};
  bool peers = true;
  std::string json_path, svg_path;
  uint32_t threads = 1;
  bool quiet = false;
};

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: coddyac-bench INPUT [--errors 0.1,0.2,0.5,1] [--draco-bits 8,10,12,14] [--draco-speed 0]\n"
               "                     [--meshopt-bits 10,12,14,16] [--no-peers] [--json FILE] [--svg FILE]\n"
               "                     [--threads N] [--quiet]\n"
               "INPUT: a directory of OBJ frames or a .gltf/.glb file.\n");
}

bool parse_list(const char* text, std::vector<double>& out) {
  out.clear();
  std::string item;
  for (const char* c = text;; ++c) {
    if (*c == ',' || *c == 0) {
      char* end = nullptr;
      double value = std::strtod(item.c_str(), &end);
      if (item.empty() || *end != 0 || !(value > 0)) return false;
      out.push_back(value);
      item.clear();
      if (*c == 0) break;
    } else {
      item += *c;
    }
  }
  return true;
}

bool parse_arguments(int argc, char** argv, Arguments& args) {
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    const char* v = nullptr;
    if (a == "--help" || a == "-h") {
      usage(stdout);
      std::exit(0);
    } else if (a == "--errors") {
      if (!(v = value()) || !parse_list(v, args.errors)) return false;
    } else if (a == "--draco-bits") {
      if (!(v = value()) || !parse_list(v, args.draco_bits)) return false;
    } else if (a == "--meshopt-bits") {
      if (!(v = value()) || !parse_list(v, args.meshopt_bits)) return false;
    } else if (a == "--draco-speed") {
      if (!(v = value())) return false;
      args.draco_speed = std::atoi(v);
      if (args.draco_speed < 0 || args.draco_speed > 10) return false;
    } else if (a == "--threads") {
      if (!(v = value()) || std::atoi(v) < 1) return false;
      args.threads = uint32_t(std::atoi(v));
    } else if (a == "--json") {
      if (!(v = value())) return false;
      args.json_path = v;
    } else if (a == "--svg") {
      if (!(v = value())) return false;
      args.svg_path = v;
    } else if (a == "--no-peers") {
      args.peers = false;
    } else if (a == "--quiet") {
      args.quiet = true;
    } else if (!a.empty() && a[0] == '-') {
      return false;
    } else if (args.input.empty()) {
      args.input = a;
    } else {
      return false;
    }
  }
  return !args.input.empty();
}

Result<cooker::SourceAnimation> load(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return cooker::import_obj_sequence(path);
  return cooker::import_gltf(path);
}

bool write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  return bool(out);
}

}  // namespace

int main(int argc, char** argv) {
  Arguments args;
  if (!parse_arguments(argc, argv, args)) {
    usage(stderr);
    return 2;
  }
  auto animation = load(args.input);
  if (!animation) {
    std::fprintf(stderr, "coddyac-bench: %s: %s\n", args.input.c_str(), animation.error().describe().c_str());
    return 1;
  }

  Report report;
  std::string name = fs::path(args.input).filename().string();
  if (name.empty()) name = fs::path(args.input).parent_path().filename().string();
  report.input.name = name;
  // Every codec gets the welded mesh Coddyac's own mesh preparation makes (vertices whose
  // positions are equal in every frame merged), so that no codec pays for glTF seams.
  auto prepared = cooker::prepare_mesh(*animation);
  if (!prepared) {
    std::fprintf(stderr, "coddyac-bench: %s: %s\n", args.input.c_str(), prepared.error().describe().c_str());
    return 1;
  }
  const std::vector<float> welded_positions = cooker::welded_frames(*animation, *prepared, 0, animation->total_frames());
  std::vector<uint32_t> source_to_welded(animation->vertex_count);
  for (uint32_t s = 0; s < animation->vertex_count; ++s) {
    source_to_welded[s] = prepared->render_to_vertex[prepared->source_to_render[s]];
  }
  report.input.vertex_count = prepared->vertex_count;
  report.input.frame_count = animation->total_frames();
  report.input.positions = welded_positions;
  report.input.triangles = prepared->triangles;
  report.input.source_vertex_count = animation->vertex_count;
  report.input.source_positions = animation->positions;
  report.input.source_to_coded = source_to_welded;
  report.input.source_index_count = animation->triangles.size();
  report.triangle_count = uint32_t(animation->triangles.size() / 3);
  report.clip_count = uint32_t(animation->clips.size());
  report.cpu = cpu_model_name();
  report.threads = args.threads;
  const BenchInput& input = report.input;
  if (input.vertex_count == 0 || input.frame_count == 0) {
    std::fprintf(stderr, "coddyac-bench: %s has no vertices or frames\n", args.input.c_str());
    return 1;
  }

  auto record = [&](const std::string& what, Result<CodecRun> run) {
    if (run) {
      if (!args.quiet) {
        std::fprintf(stderr, "  %-20s %-22s %.3f bpfv, KG %.4f %%\n", run->codec.c_str(), run->settings.c_str(),
                     run->bits_per_frame_vertex(input), run->kg_error_percent);
      }
      report.runs.push_back(std::move(run.value()));
    } else {
      report.notes.push_back(what + " failed: " + run.error().describe());
      std::fprintf(stderr, "coddyac-bench: %s failed: %s\n", what.c_str(), run.error().describe().c_str());
    }
  };
  if (!args.quiet) std::fprintf(stderr, "coddyac-bench: %s (%u vertices x %u frames)\n", name.c_str(),
                                input.source_vertex_count, input.frame_count);

  // Coddyac gets what the peers get: positions and triangles (no UVs, materials or images).
  cooker::SourceAnimation geometry_only = *animation;
  geometry_only.texcoords.clear();
  geometry_only.triangle_material.clear();
  geometry_only.materials.clear();
  geometry_only.images.clear();
  if (!animation->texcoords.empty() || !animation->images.empty()) {
    report.notes.push_back("Coddyac cooked without the input's UVs, materials and images (the peers code none)");
  }
  for (double error : args.errors) {
    record("coddyac " + std::to_string(error), run_coddyac(geometry_only, input, error, args.threads));
  }

  if (args.peers) {
#ifdef CODDYAC_HAVE_DRACO
    for (double bits : args.draco_bits) {
      DracoSettings settings;
      settings.quantization_bits = int(bits);
      settings.encoding_speed = settings.decoding_speed = args.draco_speed;
      record("draco", run_draco(input, settings));
    }
#else
    report.notes.push_back("Draco: not built (libdraco-dev was not found at configure time)");
#endif
#ifdef CODDYAC_HAVE_MESHOPT
    for (bool deltas : {false, true}) {
      for (double bits : args.meshopt_bits) {
        MeshoptSettings settings;
        settings.quantization_bits = int(bits);
        settings.frame_deltas = deltas;
        record("meshopt", run_meshopt(input, settings));
      }
    }
#else
    report.notes.push_back("meshoptimizer: not built (libmeshoptimizer-dev was not found at configure time)");
#endif
    record("zstd", run_zstd_raw(input, 19));
    record("zstd", run_zstd_raw(input, 3));
  }

  print_table(report, stdout);
  if (!args.json_path.empty() && !write_file(args.json_path, to_json(report))) {
    std::fprintf(stderr, "coddyac-bench: cannot write %s\n", args.json_path.c_str());
    return 1;
  }
  if (!args.svg_path.empty() && !write_file(args.svg_path, render_svg(make_rd_plot(report)))) {
    std::fprintf(stderr, "coddyac-bench: cannot write %s\n", args.svg_path.c_str());
    return 1;
  }
  return report.runs.empty() ? 1 : 0;
}
