// coddyac-bench's outputs: the terminal table, the JSON document and the rate-distortion plot.
#pragma once

#include "bench_run.h"
#include "svg_plot.h"

#include <cstdio>
#include <string>
#include <vector>

namespace coddyac::bench {

struct Report {
  BenchInput input;
  uint32_t triangle_count = 0;
  uint32_t clip_count = 0;
  std::string cpu;       // lscpu-style model name
  uint32_t threads = 1;  // given to Coddyac's encoder (the peers run on one thread)
  std::vector<CodecRun> runs;
  std::vector<std::string> notes;  // codecs not built, runs that failed, ...
};

void print_table(const Report& report, std::FILE* out);
std::string to_json(const Report& report);
Plot make_rd_plot(const Report& report);

// The CPU's model name from /proc/cpuinfo ("unknown" where it cannot be read).
std::string cpu_model_name();

}  // namespace coddyac::bench
