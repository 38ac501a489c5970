#include "asset/container.h"

#include "asset/byte_io.h"
#include "asset/crc32c.h"

#include <algorithm>
#include <cstring>

namespace coddyac::format {

std::string chunk_type_name(const ChunkType& type) {
  std::string name;
  for (char c : type) {
    if (c >= 0x20 && c < 0x7F) {
      name += c;
    } else {
      static const char* hex = "0123456789abcdef";
      name += "\\x";
      name += hex[(uint8_t(c) >> 4) & 15];
      name += hex[uint8_t(c) & 15];
    }
  }
  return name;
}

Result<ContainerView> parse_container(std::span<const uint8_t> bytes, bool verify_chunks) {
  if (bytes.size() < kHeaderSize) {
    return make_error(ErrorCode::truncated,
                      "file is " + std::to_string(bytes.size()) + " bytes, smaller than the " +
                          std::to_string(kHeaderSize) + "-byte header");
  }
  if (!std::equal(kMagic.begin(), kMagic.end(), bytes.begin())) {
    return make_error(ErrorCode::corrupt, "not a .cmp file (bad magic)");
  }
  ByteReader header(bytes.first(kHeaderSize));
  header.bytes(kMagic.size());
  uint32_t version = header.u32();
  uint32_t header_size = header.u32();
  uint32_t alignment = header.u32();
  uint32_t chunk_count = header.u32();
  uint64_t toc_offset = header.u64();
  uint64_t file_size = header.u64();
  uint32_t toc_checksum = header.u32();
  const uint32_t header_flags = header.u32();  // none defined yet
  const std::span<const uint8_t> reserved = header.bytes(12);
  uint32_t header_checksum = header.u32();

  if (crc32c(bytes.first(kHeaderSize - 4)) != header_checksum) {
    return make_error(ErrorCode::corrupt, "header checksum mismatch");
  }
  if (version < kOldestReadVersion || version > kVersion) {
    return make_error(ErrorCode::unsupported, "format version " + std::to_string(version) + " (this reader reads " +
                                                  std::to_string(kOldestReadVersion) + " to " +
                                                  std::to_string(kVersion) + "; cook the asset again)");
  }
  if (header_flags != 0 || std::any_of(reserved.begin(), reserved.end(), [](uint8_t b) { return b != 0; })) {
    return make_error(ErrorCode::corrupt, "header flags or reserved bytes are not zero");
  }
  if (header_size != kHeaderSize || alignment != kChunkAlignment) {
    return make_error(ErrorCode::corrupt, "header size or alignment is not what this version defines");
  }
  if (file_size != bytes.size()) {
    return make_error(file_size > bytes.size() ? ErrorCode::truncated : ErrorCode::corrupt,
                      "header says the file is " + std::to_string(file_size) + " bytes, it is " +
                          std::to_string(bytes.size()));
  }
  if (toc_offset != kHeaderSize) return make_error(ErrorCode::corrupt, "table of contents not after the header");
  // Before allocating the entries: the table must fit in the file.
  uint64_t toc_end = toc_offset + uint64_t(chunk_count) * kTocEntrySize;
  if (toc_end > bytes.size()) {
    return make_error(ErrorCode::truncated, "table of contents of " + std::to_string(chunk_count) +
                                                " chunks runs past the end of the file");
  }
  std::span<const uint8_t> toc = bytes.subspan(size_t(toc_offset), size_t(toc_end - toc_offset));
  if (crc32c(toc) != toc_checksum) return make_error(ErrorCode::corrupt, "table of contents checksum mismatch");

  ContainerView view;
  view.version = version;
  view.chunks.resize(chunk_count);
  ByteReader reader(toc);
  for (uint32_t i = 0; i < chunk_count; ++i) {
    ChunkEntry& chunk = view.chunks[i];
    uint32_t type = reader.u32();
    for (int k = 0; k < 4; ++k) chunk.type[size_t(k)] = char(uint8_t(type >> (8 * k)));
    chunk.index = reader.u32();
    chunk.offset = reader.u64();
    chunk.size = reader.u64();
    chunk.checksum = reader.u32();
    chunk.flags = reader.u32();
    std::string what = "chunk " + std::to_string(i) + " (" + chunk_type_name(chunk.type) + ")";
    if (chunk.offset % kChunkAlignment != 0) return make_error(ErrorCode::corrupt, what + " is not aligned");
    if (chunk.offset < toc_end || chunk.offset > bytes.size() || chunk.size > bytes.size() - chunk.offset) {
      return make_error(ErrorCode::corrupt, what + " lies outside the file's data area");
    }
  }
  // Chunks may not overlap (a crafted file could otherwise alias one chunk's bytes as another).
  std::vector<const ChunkEntry*> by_offset;
  by_offset.reserve(view.chunks.size());
  for (const ChunkEntry& chunk : view.chunks) by_offset.push_back(&chunk);
  // By offset, then size: an empty chunk shares its offset with the chunk after it (the writer
  // puts it there), and must sort before it whatever the table's order.
  std::sort(by_offset.begin(), by_offset.end(), [](const ChunkEntry* a, const ChunkEntry* b) {
    return a->offset != b->offset ? a->offset < b->offset : a->size < b->size;
  });
  for (size_t i = 1; i < by_offset.size(); ++i) {
    if (by_offset[i - 1]->offset + by_offset[i - 1]->size > by_offset[i]->offset) {
      return make_error(ErrorCode::corrupt, "chunks overlap");
    }
  }
  // Padding between chunks must be zero: then every byte of the file is covered by a checksum
  // or by this rule, and no change to a valid file goes unnoticed.
  uint64_t covered = toc_end;
  auto padding_is_zero = [&](uint64_t begin, uint64_t end) {
    return std::all_of(bytes.begin() + std::ptrdiff_t(begin), bytes.begin() + std::ptrdiff_t(end),
                       [](uint8_t b) { return b == 0; });
  };
  for (const ChunkEntry* chunk : by_offset) {
    if (!padding_is_zero(covered, chunk->offset)) return make_error(ErrorCode::corrupt, "non-zero padding between chunks");
    covered = chunk->offset + chunk->size;
  }
  if (!padding_is_zero(covered, bytes.size())) return make_error(ErrorCode::corrupt, "non-zero bytes after the last chunk");
  if (verify_chunks) {
    for (size_t i = 0; i < view.chunks.size(); ++i) {
      const ChunkEntry& chunk = view.chunks[i];
      if (crc32c(chunk_bytes(bytes, chunk)) != chunk.checksum) {
        return make_error(ErrorCode::corrupt,
                          "chunk " + std::to_string(i) + " (" + chunk_type_name(chunk.type) + ") checksum mismatch");
      }
    }
  }
  return view;
}

}  // namespace coddyac::format
