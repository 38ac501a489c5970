// Reconstruction of many frames at once on the CPU: the same positions as
// DecodedSegment::reconstruct_frame, much faster per frame when a caller wants a run of frames
// (a whole segment decoded ahead, a CPU fallback playing every frame).
#pragma once

#include <coddyac/segment.h>

#include <cstdint>
#include <span>

namespace coddyac::geometry {

// The batch kernels: `best` is the widest the CPU has (AVX-512, else AVX2 + FMA, else
// frame by frame with reconstruct_frame); tests and benchmarks name one to compare them.
enum class ReconstructKernel { best, portable, avx2, avx512 };
bool reconstruct_kernel_available(ReconstructKernel kernel);

// Writes frames [first, first + count) of `segment`, frame-major: positions[(f - first) * V * 3
// + 3 v + axis]. `positions` must hold count * V * 3 floats and first + count <= frame_count
// (otherwise nothing is written). Uses the first `basis_limit` bases. Equal to reconstruct_frame
// up to float summation order. Thread-safe (only reads the segment).
// `kernel` falls back to frame by frame where the CPU lacks it.
void reconstruct_frames(const DecodedSegment& segment, uint32_t first, uint32_t count, std::span<float> positions,
                        uint32_t basis_limit = ~0u, ReconstructKernel kernel = ReconstructKernel::best);

}  // namespace coddyac::geometry
