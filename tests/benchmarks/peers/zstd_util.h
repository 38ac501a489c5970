// zstd one-shot helpers for the peers (whole buffers: the peers are measured at their best
// ratio, not as streams with random access).
#pragma once

#include <coddyac/result.h>

#include <cstdint>
#include <span>
#include <vector>

namespace coddyac::bench {

std::vector<uint8_t> zstd_compress(std::span<const uint8_t> data, int level);
// `size` is the decompressed size, known to the caller (stored beside the stream in practice).
Result<std::vector<uint8_t>> zstd_decompress(std::span<const uint8_t> stream, size_t size);

// The index buffer as the meshopt and zstd rows carry it, once for all frames: meshoptimizer's
// index codec + zstd -19 where meshoptimizer is built, else zstd -19 of the 32-bit indices.
// Returns the bytes; `method` says which.
uint64_t index_buffer_bytes(std::span<const uint32_t> triangles, uint32_t vertex_count, const char** method);

}  // namespace coddyac::bench
