#include "report.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

namespace coddyac::bench {

namespace {

std::string json_string(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\u%04x", c);
      out += buffer;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// Finite numbers as JSON numbers (NaN/inf have no JSON form: null).
std::string json_number(double value) {
  if (!std::isfinite(value)) return "null";
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.9g", value);
  return buffer;
}

}  // namespace

std::string cpu_model_name() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      size_t colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(" \t", colon + 1));
    }
  }
  return "unknown";
}

void print_table(const Report& report, std::FILE* out) {
  const BenchInput& in = report.input;
  std::fprintf(out, "%s: %u vertices (%u with distinct trajectories), %u triangles, %u frames (%u clips), "
               "raw %.2f MB (fp32 frames + u32 indices)\n", in.name.c_str(), in.source_vertex_count, in.vertex_count,
               report.triangle_count, in.frame_count, report.clip_count, double(in.raw_bytes()) / 1e6);
  std::fprintf(out, "CPU: %s; Coddyac encoder threads: %u, peers: 1 thread\n\n", report.cpu.c_str(), report.threads);
  std::fprintf(out, "%-20s %-22s %11s %8s %8s %8s %9s %10s %10s %9s\n", "codec", "settings", "bytes", "ratio", "bpfv",
               "KG %", "max err", "encode s", "dec ns/vf", "conn B");
  for (const CodecRun& run : report.runs) {
    std::fprintf(out, "%-20s %-22s %11llu %8.1f %8.3f %8.4f %9.3g %10.3f %10.2f %9llu\n", run.codec.c_str(),
                 run.settings.c_str(), static_cast<unsigned long long>(run.bytes),
                 double(in.raw_bytes()) / double(run.bytes), run.bits_per_frame_vertex(in), run.kg_error_percent,
                 run.max_error, run.encode_seconds, run.decode_ns_per_vertex_frame(in),
                 static_cast<unsigned long long>(run.connectivity_bytes));
  }
  bool any_coddyac = false;
  for (const CodecRun& run : report.runs) {
    if (!run.coddyac) continue;
    if (!any_coddyac) {
      std::fprintf(out, "\nCoddyac details (GPU memory = 4 or 2 bytes x sum over segments (V*K + K*3F + 3F)"
                        " + topology: 12 B/triangle + 4 B/render vertex + 8 B/render vertex with UVs)\n");
      std::fprintf(out, "%-22s %5s %5s %11s %12s %12s %12s %14s\n", "settings", "K", "segs", "cook KG %",
                   "PCA dec ns/vf", "GPU fp32 MB", "GPU fp16 MB", "raw frames MB");
      any_coddyac = true;
    }
    const CoddyacDetails& d = *run.coddyac;
    std::fprintf(out, "%-22s %5u %5u %11.4f %12.2f %12.3f %12.3f %14.3f\n", run.settings.c_str(), d.max_bases,
                 d.segments, d.cook_reported_kg_error_percent, d.pca_decode_seconds * 1e9 / in.vertex_frames(),
                 double(d.gpu.fp32_bytes()) / 1e6, double(d.gpu.fp16_bytes()) / 1e6,
                 double(in.source_positions.size()) * 4 / 1e6);
  }
  std::fprintf(out, "\nbpfv: bits / (source vertices x frames). KG %%: 100 |P - P'| / |P - per-frame centroid|.\n"
                    "dec ns/vf: decoding all frames to fp32 positions in source order, per vertex-frame.\n"
                    "conn B: connectivity bytes (Draco: in every frame; others: the index buffer once).\n");
  std::vector<std::string> printed;  // each codec's note once
  for (const CodecRun& run : report.runs) {
    std::string line = run.codec + ": " + run.note;
    if (run.note.empty() || std::find(printed.begin(), printed.end(), line) != printed.end()) continue;
    std::fprintf(out, "note: %s\n", line.c_str());
    printed.push_back(line);
  }
  for (const std::string& note : report.notes) std::fprintf(out, "note: %s\n", note.c_str());
}

std::string to_json(const Report& report) {
  const BenchInput& in = report.input;
  std::string j = "{\n";
  j += "  \"input\": {\"name\": " + json_string(in.name) + ", \"vertices\": " + std::to_string(in.source_vertex_count) +
       ", \"welded_vertices\": " + std::to_string(in.vertex_count) +
       ", \"triangles\": " + std::to_string(report.triangle_count) + ", \"frames\": " + std::to_string(in.frame_count) +
       ", \"clips\": " + std::to_string(report.clip_count) + ", \"raw_bytes\": " + std::to_string(in.raw_bytes()) + "},\n";
  j += "  \"machine\": {\"cpu\": " + json_string(report.cpu) + ", \"coddyac_threads\": " + std::to_string(report.threads) +
       "},\n";
  j += "  \"runs\": [";
  for (size_t r = 0; r < report.runs.size(); ++r) {
    const CodecRun& run = report.runs[r];
    j += r ? ",\n    {" : "\n    {";
    j += "\"codec\": " + json_string(run.codec) + ", \"settings\": " + json_string(run.settings) +
         ", \"lossless\": " + (run.lossless ? "true" : "false") + ", \"bytes\": " + std::to_string(run.bytes) +
         ", \"connectivity_bytes\": " + std::to_string(run.connectivity_bytes) +
         ", \"ratio\": " + json_number(double(in.raw_bytes()) / double(run.bytes)) +
         ", \"bpfv\": " + json_number(run.bits_per_frame_vertex(in)) +
         ", \"kg_error_percent\": " + json_number(run.kg_error_percent) + ", \"max_error\": " + json_number(run.max_error) +
         ", \"encode_seconds\": " + json_number(run.encode_seconds) +
         ", \"decode_seconds\": " + json_number(run.decode_seconds) +
         ", \"decode_ns_per_vertex_frame\": " + json_number(run.decode_ns_per_vertex_frame(in)) +
         ", \"note\": " + json_string(run.note);
    if (run.coddyac) {
      const CoddyacDetails& d = *run.coddyac;
      j += ", \"coddyac\": {\"target_kg_error_percent\": " + json_number(d.target_kg_error_percent) +
           ", \"max_bases\": " + std::to_string(d.max_bases) + ", \"segments\": " + std::to_string(d.segments) +
           ", \"cook_reported_kg_error_percent\": " + json_number(d.cook_reported_kg_error_percent) +
           ", \"pca_decode_seconds\": " + json_number(d.pca_decode_seconds) +
           ", \"gpu_pca_values\": " + std::to_string(d.gpu.pca_values) +
           ", \"gpu_mean_values\": " + std::to_string(d.gpu.mean_values) +
           ", \"gpu_topology_bytes\": " + std::to_string(d.gpu.topology_bytes) +
           ", \"gpu_bytes_fp32\": " + std::to_string(d.gpu.fp32_bytes()) +
           ", \"gpu_bytes_fp16\": " + std::to_string(d.gpu.fp16_bytes()) + "}";
    }
    j += "}";
  }
  j += "\n  ],\n  \"notes\": [";
  for (size_t n = 0; n < report.notes.size(); ++n) j += (n ? ", " : "") + json_string(report.notes[n]);
  j += "]\n}\n";
  return j;
}

Plot make_rd_plot(const Report& report) {
  static const char* palette[] = {"#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2"};
  Plot plot;
  plot.title = report.input.name + ": rate-distortion (" + std::to_string(report.input.source_vertex_count) + " vertices, " +
               std::to_string(report.input.frame_count) + " frames)";
  plot.x_label = "KG error (%)";
  plot.y_label = "bits per vertex per frame";
  std::map<std::string, size_t> index;  // curve name -> series, in first-seen order
  size_t lines = 0;
  for (const CodecRun& run : report.runs) {
    const double bpfv = run.bits_per_frame_vertex(report.input);
    if (run.lossless) {
      plot.lines.push_back(PlotLine{run.codec + " " + run.settings + ", lossless", palette[(4 + lines++) % 7], bpfv});
      continue;
    }
    auto [it, added] = index.try_emplace(run.codec, plot.series.size());
    if (added) plot.series.push_back(PlotSeries{run.codec, palette[plot.series.size() % 4], {}});
    plot.series[it->second].points.emplace_back(run.kg_error_percent, bpfv);
  }
  return plot;
}

}  // namespace coddyac::bench
