// coddyac-info: what a .cmp file holds, chunk by chunk (human-readable or --json).
#include <coddyac/asset.h>

#include "tool_support.h"

#include <cstdio>
#include <new>
#include <string>

namespace {

using namespace coddyac;

constexpr const char* kTool = "coddyac-info";
constexpr const char* kUsage =
    "usage: coddyac-info IN.cmp [--json]\n"
    "  Prints the format version, counts, every chunk (type, index, offset, size, CRC-32C), the clips\n"
    "  and the segments (frames, bases K, bytes). The file is checked completely (all checksums).\n";

std::string hex32(uint32_t value) {
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "%08x", value);
  return buffer;
}

void print_json(const std::string& path, const Asset& a) {
  using tools::json_number;
  using tools::json_string;
  std::printf("{\n  \"file\": %s,\n  \"format_version\": %u,\n  \"file_size\": %llu,\n", json_string(path).c_str(),
              a.format_version(), static_cast<unsigned long long>(a.file_size()));
  std::printf("  \"vertices\": %u,\n  \"render_vertices\": %u,\n  \"welded_vertices\": %u,\n  \"triangles\": %u,\n",
              a.source_vertex_count(), a.render_vertex_count(), a.vertex_count(), a.triangle_count());
  std::printf("  \"chunks\": [");
  for (size_t i = 0; i < a.chunks().size(); ++i) {
    const ChunkInfo& c = a.chunks()[i];
    std::printf("%s\n    {\"type\": %s, \"index\": %u, \"offset\": %llu, \"size\": %llu, \"checksum\": \"%s\", "
                "\"critical\": %s}",
                i ? "," : "", json_string(c.type).c_str(), c.index, static_cast<unsigned long long>(c.offset),
                static_cast<unsigned long long>(c.size), hex32(c.checksum).c_str(), (c.flags & 1u) ? "true" : "false");
  }
  std::printf("\n  ],\n  \"clips\": [");
  for (size_t i = 0; i < a.clips().size(); ++i) {
    const ClipInfo& c = a.clips()[i];
    std::printf("%s\n    {\"name\": %s, \"fps\": %s, \"frames\": %u, \"first_segment\": %u, \"segments\": %u, "
                "\"bounds_min\": [%s, %s, %s], \"bounds_max\": [%s, %s, %s]}",
                i ? "," : "", json_string(c.name).c_str(), json_number(c.frames_per_second).c_str(), c.frame_count,
                c.first_segment, c.segment_count, json_number(c.bounds_min[0]).c_str(),
                json_number(c.bounds_min[1]).c_str(), json_number(c.bounds_min[2]).c_str(),
                json_number(c.bounds_max[0]).c_str(), json_number(c.bounds_max[1]).c_str(),
                json_number(c.bounds_max[2]).c_str());
  }
  std::printf("\n  ],\n  \"segments\": [");
  for (size_t i = 0; i < a.segments().size(); ++i) {
    const SegmentInfo& s = a.segments()[i];
    std::printf("%s\n    {\"clip\": %u, \"first_frame\": %u, \"frames\": %u, \"bases\": %u, \"bytes\": %llu}",
                i ? "," : "", s.clip, s.first_frame, s.frame_count, s.basis_count,
                static_cast<unsigned long long>(s.compressed_bytes));
  }
  std::printf("\n  ]\n}\n");
}

void print_text(const std::string& path, const Asset& a) {
  std::printf("%s: .cmp version %u, %llu bytes\n", path.c_str(), a.format_version(),
              static_cast<unsigned long long>(a.file_size()));
  std::printf("  vertices: %u source, %u render, %u welded; %u triangles\n", a.source_vertex_count(),
              a.render_vertex_count(), a.vertex_count(), a.triangle_count());
  std::printf("chunks (%zu):\n  %-4s %5s %12s %12s  %-8s\n", a.chunks().size(), "type", "index", "offset", "size", "crc32c");
  for (const ChunkInfo& c : a.chunks()) {
    std::printf("  %-4s %5u %12llu %12llu  %s%s\n", c.type.c_str(), c.index, static_cast<unsigned long long>(c.offset),
                static_cast<unsigned long long>(c.size), hex32(c.checksum).c_str(), (c.flags & 1u) ? "" : "  (optional)");
  }
  std::printf("clips (%zu):\n", a.clips().size());
  for (const ClipInfo& c : a.clips()) {
    std::printf("  '%s': %u frames at %g fps, segments %u..%u, bounds (%g, %g, %g)..(%g, %g, %g)\n", c.name.c_str(),
                c.frame_count, c.frames_per_second, c.first_segment, c.first_segment + c.segment_count - 1,
                c.bounds_min[0], c.bounds_min[1], c.bounds_min[2], c.bounds_max[0], c.bounds_max[1], c.bounds_max[2]);
  }
  std::printf("segments (%zu):\n", a.segments().size());
  for (size_t i = 0; i < a.segments().size(); ++i) {
    const SegmentInfo& s = a.segments()[i];
    std::printf("  %3zu: clip %u, frames %u..%u, K = %u, %llu bytes\n", i, s.clip, s.first_frame,
                s.first_frame + s.frame_count - 1, s.basis_count, static_cast<unsigned long long>(s.compressed_bytes));
  }
}

}  // namespace

int run(int argc, char** argv) {
  std::string input;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      std::fputs(kUsage, stdout);
      return tools::kExitOk;
    } else if (arg == "--json") {
      json = true;
    } else if (!arg.empty() && arg[0] != '-' && input.empty()) {
      input = arg;
    } else {
      return tools::usage_error(kTool, "unexpected argument '" + arg + "'", kUsage);
    }
  }
  if (input.empty()) return tools::usage_error(kTool, "no input", kUsage);
  auto asset = Asset::open_file(input);
  if (!asset) return tools::fail(kTool, asset.error().describe());
  if (json) {
    print_json(input, *asset);
  } else {
    print_text(input, *asset);
  }
  return tools::kExitOk;
}

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::bad_alloc&) {
    return tools::fail(kTool, "out of memory");
  }
}
