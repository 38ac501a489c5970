// The codecs coddyac-bench compares: Coddyac itself (through the cook API) and the peers a game
// developer would pick instead. Each runner encodes all frames of the input, decodes them back
// into source vertex order (timed) and measures the error. Peers are built only where their
// package was found at configure time (CODDYAC_HAVE_DRACO, CODDYAC_HAVE_MESHOPT).
#pragma once

#include "bench_run.h"

#include <coddyac/cooker/source_animation.h>
#include <coddyac/result.h>

namespace coddyac::bench {

// Coddyac at a target KG error, one segment per clip; the bytes are the whole .cmp file.
Result<CodecRun> run_coddyac(const cooker::SourceAnimation& animation, const BenchInput& input,
                             double target_kg_error_percent, uint32_t threads);

struct DracoSettings {
  int quantization_bits = 12;
  int encoding_speed = 0;  // 0: best compression ... 10: fastest
  int decoding_speed = 0;
};
Result<CodecRun> run_draco(const BenchInput& input, const DracoSettings& settings);

struct MeshoptSettings {
  int quantization_bits = 16;  // per axis over the bounding box of all frames, stored as 16 bits
  bool frame_deltas = false;   // code q(f) - q(f-1) instead of q(f)
  int zstd_level = 19;
};
Result<CodecRun> run_meshopt(const BenchInput& input, const MeshoptSettings& settings);

// zstd on the raw fp32 frames (lossless), index buffer as for meshopt.
Result<CodecRun> run_zstd_raw(const BenchInput& input, int level);

}  // namespace coddyac::bench
