// Geometry decoding: the bytes written by coddyac::cooker::encode_geometry back to a segment.
#pragma once

#include <coddyac/connectivity.h>
#include <coddyac/result.h>
#include <coddyac/segment.h>

#include "geometry/vertex_prediction.h"

#include <cstdint>
#include <span>

namespace coddyac {

struct GeometryLimits {
  uint32_t max_frames = 1u << 16;
  uint32_t max_bases = 1024;
  uint64_t max_decoded_bytes = 1ull << 31;  // coefficients + basis + mean, as floats
  // Not a limit but the decoder's one option: how many threads may decode the segment's
  // independent streams (one stream per thread, so at most the header's stream count is used;
  // large segments have 2). Small segments always decode on the calling thread. The result is
  // identical for every value.
  uint32_t threads = 1;
};

// Decodes one segment's geometry; `connectivity` is the asset's decoded connectivity (the
// coefficients are predicted along its traversal, and smoothed over its mesh where the segment
// says so). Rows of the result are in input vertex order.
// Safe for untrusted input: counts are checked against the bytes and limits before allocating.
// Thread-safe (no shared state); with limits.threads > 1 it starts worker threads and joins them
// before returning. Memory: besides the result, each calling thread keeps its working arrays
// (about 5 bytes per coefficient) for the next call, unless they exceeded 32 MiB.
Result<DecodedSegment> decode_geometry(std::span<const uint8_t> bytes, const DecodedConnectivity& connectivity,
                                       const GeometryLimits& limits = {});

// The same with the prediction plan built once (geometry::build_vertex_prediction) and reused for
// every segment of an asset. Thread-safe: the plan is only read.
Result<DecodedSegment> decode_geometry(std::span<const uint8_t> bytes, const geometry::VertexPredictionPlan& plan,
                                       const GeometryLimits& limits = {});

// What a segment's header declares, checked against the limits (not against the payload).
struct GeometryHeaderInfo {
  uint32_t vertex_count = 0;
  uint32_t frame_count = 0;
  uint32_t basis_count = 0;
  uint32_t stream_count = 0;
  // Bit s: stream s refines its parallelogram predictions by the row fit (geometry/row_fit.h).
  uint8_t fit_streams = 0;
  // Version 8 on: each stream starts with the segment's period (geometry_format.h).
  bool streams_declare_period = false;
  // Version 9 on: the decoded coefficients are smoothed (geometry/coefficient_smoothing.h).
  bool smoothed = false;
};
Result<GeometryHeaderInfo> read_geometry_header(std::span<const uint8_t> bytes, const GeometryLimits& limits = {});

}  // namespace coddyac
