// Helpers shared by the fuzz targets and the seed corpus generator.
#pragma once

#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "asset/crc32c.h"

namespace coddyac::fuzz {

inline uint32_t load_u32(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}
inline uint64_t load_u64(const uint8_t* p) {
  uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}
inline void store_u32(uint8_t* p, uint32_t v) { std::memcpy(p, &v, 4); }
inline void store_u64(uint8_t* p, uint64_t v) { std::memcpy(p, &v, 8); }

// Every byte of a .cmp is under a CRC-32C (docs/format.md), so a mutated file almost never gets
// past the container check. To reach the chunk decoders, the asset fuzzer rewrites the file_size
// field and every checksum that it can locate (header, table of contents, chunks lying inside the
// file) before opening. The checksum path itself is covered by the byte-flip tests
// (tests/codec_reliability). Bounds are checked here too: this code runs on hostile bytes.
inline void fix_container_checksums(std::vector<uint8_t>& file) {
  constexpr size_t kHeader = 64, kEntry = 32;
  if (file.size() < kHeader) return;
  store_u64(file.data() + 32, file.size());
  const uint32_t chunk_count = load_u32(file.data() + 20);
  const uint64_t toc_offset = load_u64(file.data() + 24);
  if (toc_offset <= file.size() && chunk_count <= (file.size() - toc_offset) / kEntry) {
    uint8_t* toc = file.data() + toc_offset;
    for (uint32_t i = 0; i < chunk_count; ++i) {
      uint8_t* entry = toc + size_t(i) * kEntry;
      const uint64_t offset = load_u64(entry + 8), size = load_u64(entry + 16);
      if (offset <= file.size() && size <= file.size() - offset) {
        store_u32(entry + 24, format::crc32c(std::span<const uint8_t>(file.data() + offset, size_t(size))));
      }
    }
    store_u32(file.data() + 40, format::crc32c(std::span<const uint8_t>(toc, size_t(chunk_count) * kEntry)));
  }
  store_u32(file.data() + 60, format::crc32c(std::span<const uint8_t>(file.data(), 60)));
}

// The fixed mesh whose connectivity the geometry fuzzer decodes against (and whose geometry
// streams seed it): a 4 x 4 vertex grid, 18 triangles, plus one isolated vertex.
struct FuzzMesh {
  uint32_t vertex_count = 0;
  std::vector<uint32_t> triangles;
};

inline FuzzMesh geometry_fuzz_mesh() {
  constexpr uint32_t kSide = 4;
  FuzzMesh mesh;
  mesh.vertex_count = kSide * kSide + 1;
  for (uint32_t y = 0; y + 1 < kSide; ++y) {
    for (uint32_t x = 0; x + 1 < kSide; ++x) {
      const uint32_t a = y * kSide + x, b = a + 1, c = a + kSide, d = c + 1;
      mesh.triangles.insert(mesh.triangles.end(), {a, b, c, b, d, c});
    }
  }
  return mesh;
}

}  // namespace coddyac::fuzz
