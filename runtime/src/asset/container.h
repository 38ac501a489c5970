// The .cmp chunk container (docs/format.md): header, table of contents, aligned chunks, each
// with a CRC-32C. This layer knows nothing of what the chunks mean; asset_tables.h does.
#pragma once

#include <coddyac/result.h>

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace coddyac::format {

inline constexpr std::array<uint8_t, 8> kMagic = {'C', 'O', 'D', 'D', 'Y', 'A', 'C', 0x1A};
inline constexpr uint32_t kVersion = 8;  // 8: connectivity streams of version 6 (the vertex map
                                         // as a walk in input order); 7: geometry streams of version 9 (coefficient
                                         // smoothing); 6: geometry streams of version 8 (periodic temporal
                                         // prediction); 5: geometry streams of version 7 (the
                                         // row fit per stream); 4: connectivity streams of version 5 (the
                                         // vertex map from neighbours); 3: geometry streams of
                                         // version 6 (the row fit); 2: the coder rates of version 5
// Version 4 to 7 files hold streams this runtime still decodes (geometry 6 to 9, connectivity 5).
inline constexpr uint32_t kOldestReadVersion = 4;
inline constexpr uint32_t kHeaderSize = 64;
inline constexpr uint32_t kTocEntrySize = 32;
inline constexpr uint32_t kChunkAlignment = 64;
// A chunk with this flag must be understood: a reader that does not know its type refuses the
// file. Chunks without it are skipped by readers that do not know them (forward compatibility).
inline constexpr uint32_t kChunkFlagCritical = 1u;

// Chunk types (four characters, stored as bytes in this order).
using ChunkType = std::array<char, 4>;
inline constexpr ChunkType kChunkMesh = {'M', 'E', 'S', 'H'};
inline constexpr ChunkType kChunkTopology = {'T', 'O', 'P', 'O'};
inline constexpr ChunkType kChunkClips = {'C', 'L', 'I', 'P'};
inline constexpr ChunkType kChunkGeometry = {'G', 'E', 'O', 'M'};
inline constexpr ChunkType kChunkSourceMap = {'S', 'M', 'A', 'P'};
inline constexpr ChunkType kChunkRenderAttributes = {'R', 'A', 'T', 'R'};
inline constexpr ChunkType kChunkMaterials = {'M', 'A', 'T', 'L'};
inline constexpr ChunkType kChunkImage = {'I', 'M', 'A', 'G'};

std::string chunk_type_name(const ChunkType& type);

struct ChunkEntry {
  ChunkType type{};
  uint32_t index = 0;  // which one, for types that occur several times (segment, image)
  uint64_t offset = 0;
  uint64_t size = 0;
  uint32_t checksum = 0;
  uint32_t flags = 0;
};

struct ContainerView {
  uint32_t version = 0;
  std::vector<ChunkEntry> chunks;  // in table of contents order
};

// Checks the header, the table of contents and (when verify_chunks) every chunk's checksum.
// Safe for untrusted input: the chunk count is checked against the bytes present before anything
// is allocated; every offset and size is checked to lie inside `bytes`, aligned, not overlapping.
Result<ContainerView> parse_container(std::span<const uint8_t> bytes, bool verify_chunks = true);

// The bytes of a chunk of a parsed container (entries from parse_container lie inside `bytes`).
inline std::span<const uint8_t> chunk_bytes(std::span<const uint8_t> bytes, const ChunkEntry& chunk) {
  return bytes.subspan(size_t(chunk.offset), size_t(chunk.size));
}

}  // namespace coddyac::format
