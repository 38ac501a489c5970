// Writing .cmp files (docs/format.md): the chunk container, a whole asset from its parts, and
// writing a file so that it appears complete or not at all.
#pragma once

#include <coddyac/asset.h>
#include <coddyac/connectivity.h>
#include <coddyac/result.h>

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace coddyac::cooker {

// The container layer: chunks of any type, laid out aligned with their checksums.
class ContainerWriter {
 public:
  // `type`: four characters. `index` tells apart chunks of one type (segment, image number).
  // `critical`: readers that do not know the type must refuse the file (else they skip it).
  void add_chunk(const std::array<char, 4>& type, uint32_t index, std::vector<uint8_t> bytes, bool critical = false);
  // The complete file: header, table of contents, chunks in the order added.
  std::vector<uint8_t> finish() const;

 private:
  struct Chunk {
    std::array<char, 4> type;
    uint32_t index;
    uint32_t flags;
    std::vector<uint8_t> bytes;
  };
  std::vector<Chunk> chunks_;
};

// Everything an asset holds, as the cooker computed it. The triangle-level arrays follow the
// decoded connectivity's triangle order (what the runtime gets back from `connectivity_bytes`).
struct AssetContents {
  std::vector<uint8_t> connectivity_bytes;   // from encode_connectivity
  DecodedConnectivity connectivity;          // decode_connectivity(connectivity_bytes)
  std::vector<uint32_t> source_to_render;    // numbered by first appearance (see docs/format.md)
  std::vector<uint32_t> render_to_vertex;    // numbered by first appearance
  std::vector<float> texcoords;              // 2 per render vertex, or empty
  std::vector<uint32_t> corner_render;       // 3 per decoded triangle: its corners' render vertices
  std::vector<uint32_t> triangle_material;   // per decoded triangle
  std::vector<Material> materials;           // at least one
  std::vector<Image> images;
  std::vector<ClipInfo> clips;               // first_segment / segment_count filled in
  std::vector<SegmentInfo> segments;
  std::vector<std::vector<uint8_t>> segment_bytes;  // per segment, from encode_geometry
};

// Lays out the asset's chunks. Checks the parts against each other (counts, ranges, the
// first-appearance numbering) and fails with a message on a mismatch.
Result<std::vector<uint8_t>> build_asset(const AssetContents& contents);

// Writes `bytes` to a temporary file in the same directory, flushes it and renames it over
// `path`: readers see the old file or the complete new one, never a partial file. On failure the
// temporary file is removed.
Result<void> write_file_atomically(const std::string& path, std::span<const uint8_t> bytes);

// Several outputs of one run, complete or none: stage() writes each to its temporary file (the
// failures that happen, a missing folder or a full disk, happen there), commit() renames them all
// into place. Whatever was not committed is removed by the destructor, so a run that fails
// between two outputs leaves the old files as they were.
class StagedFiles {
 public:
  StagedFiles() = default;
  StagedFiles(const StagedFiles&) = delete;
  StagedFiles& operator=(const StagedFiles&) = delete;
  ~StagedFiles();

  Result<void> stage(const std::string& path, std::span<const uint8_t> bytes);
  Result<void> commit();

 private:
  struct Staged {
    std::string temporary, path;
  };
  std::vector<Staged> staged_;
};

}  // namespace coddyac::cooker
