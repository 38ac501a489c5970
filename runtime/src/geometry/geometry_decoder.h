// Geometry decoding: the bytes written by coddyac::cooker::encode_geometry back to a segment.
#pragma once

#include <coddyac/connectivity.h>
#include <coddyac/result.h>
#include <coddyac/segment.h>

#include <cstdint>
#include <span>

namespace coddyac {

struct GeometryLimits {
  uint32_t max_frames = 1u << 16;
  uint32_t max_bases = 1024;
  uint64_t max_decoded_bytes = 1ull << 31;  // coefficients + basis + mean, as floats
};

// Decodes one segment's geometry; `connectivity` is the asset's decoded connectivity (the
// coefficients are predicted along its traversal). Rows of the result are in input vertex order.
// Safe for untrusted input: counts are checked against the bytes and limits before allocating.
Result<DecodedSegment> decode_geometry(std::span<const uint8_t> bytes, const DecodedConnectivity& connectivity,
                                       const GeometryLimits& limits = {});

}  // namespace coddyac
