#include "geometry/geometry_decoder.h"

#include "entropy/range_coder.h"
#include "geometry/geometry_format.h"
#include "geometry/residual_coding.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <new>
#include <string>
#include <vector>

namespace coddyac {

namespace {

using geometry::kFixedHeaderBytes;

float read_f32(const uint8_t* in) {
  uint32_t bits = geometry::read_u32(in);
  float value;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

bool valid_step(float step) { return std::isfinite(step) && step > 0.0f; }

// The coefficient residuals in plan order. Flattened so that the range decoder's bit decoding is
// inlined into this loop (the hot path of decoding).
#if defined(__GNUC__)
__attribute__((flatten))
#endif
void decode_coefficients(geometry::FastRangeDecoder& decoder, const geometry::VertexPredictionPlan& plan, uint32_t K,
                         geometry::ResidualModel* models, const uint8_t* weights, const uint8_t* shifts, int32_t* q,
                         uint8_t* magnitudes) {
  const uint32_t* more_refs = plan.more_refs.data();
  std::vector<int64_t> predictions(K);
  std::vector<uint32_t> sums(K);
  for (const geometry::VertexPrediction& entry : plan.entries) {
    geometry::ResidualModel* context_models = &models[size_t(geometry::prediction_context(entry.kind)) * K];
    const uint32_t neighbours = geometry::reference_count(entry.kind);
    // Everything that depends only on earlier rows first (no dependence on the coder: fast),
    // then the serial residual decoding.
    geometry::ResidualNeighbourhood(magnitudes, K, entry.ref, neighbours).sums(K, sums.data());
    geometry::predict_row(entry, more_refs, q, K, weights, predictions.data());
    int32_t* row = q + size_t(entry.row) * K;
    uint8_t* row_magnitude = &magnitudes[size_t(entry.row) * K];
    geometry::RowActivity own;
    for (uint32_t k = 0; k < K; ++k) {
      const int context = own.context(sums[k], neighbours);
      const int32_t residual = geometry::decode_residual(decoder, context_models[k], context, shifts[k]);
      int64_t value = predictions[k] + residual;
      if (value > geometry::kMaxQuantized || value < -geometry::kMaxQuantized) {
        decoder.mark_corrupt();
        value = 0;
      }
      row[k] = int32_t(value);
      row_magnitude[k] = geometry::context_magnitude(residual, shifts[k]);
      own.add(row_magnitude[k]);
    }
    if (decoder.failed()) break;
  }
}

}  // namespace

Result<GeometryHeaderInfo> read_geometry_header(std::span<const uint8_t> bytes, const GeometryLimits& limits) {
  if (bytes.size() < kFixedHeaderBytes)
    return make_error(ErrorCode::truncated, "geometry: " + std::to_string(bytes.size()) + " bytes, header needs " +
                                                std::to_string(kFixedHeaderBytes));
  if (std::memcmp(bytes.data(), geometry::kMagic, 4) != 0)
    return make_error(ErrorCode::corrupt, "geometry: bad magic");
  if (bytes[4] != geometry::kVersion)
    return make_error(ErrorCode::unsupported, "geometry: version " + std::to_string(bytes[4]) + " (expected " +
                                                  std::to_string(geometry::kVersion) + ")");
  if (bytes[5] != 0 || bytes[6] != 0 || bytes[7] != 0)
    return make_error(ErrorCode::corrupt, "geometry: reserved header bytes are not zero");
  GeometryHeaderInfo info;
  info.vertex_count = geometry::read_u32(&bytes[8]);
  info.frame_count = geometry::read_u32(&bytes[12]);
  info.basis_count = geometry::read_u32(&bytes[16]);
  if (info.frame_count == 0) return make_error(ErrorCode::corrupt, "geometry: zero frames");
  if (info.frame_count > limits.max_frames)
    return make_error(ErrorCode::limit_exceeded, "geometry: " + std::to_string(info.frame_count) +
                                                     " frames, limit " + std::to_string(limits.max_frames));
  if (info.basis_count > limits.max_bases)
    return make_error(ErrorCode::limit_exceeded, "geometry: " + std::to_string(info.basis_count) +
                                                     " bases, limit " + std::to_string(limits.max_bases));
  const uint64_t values = 3ull * info.frame_count;
  if (info.basis_count > values || info.basis_count > info.vertex_count)
    return make_error(ErrorCode::corrupt, "geometry: " + std::to_string(info.basis_count) +
                                              " bases for " + std::to_string(info.vertex_count) + " vertices and " +
                                              std::to_string(info.frame_count) + " frames");
  const uint64_t floats = uint64_t(info.vertex_count) * info.basis_count + (uint64_t(info.basis_count) + 1) * values;
  if (floats * sizeof(float) > limits.max_decoded_bytes)
    return make_error(ErrorCode::limit_exceeded, "geometry: decoded segment would take " +
                                                     std::to_string(floats * sizeof(float)) + " bytes, limit " +
                                                     std::to_string(limits.max_decoded_bytes));
  return info;
}

Result<DecodedSegment> decode_geometry(std::span<const uint8_t> bytes, const DecodedConnectivity& connectivity,
                                       const GeometryLimits& limits) {
  // Refuse a mismatched or oversized header before building anything from the connectivity.
  auto info = read_geometry_header(bytes, limits);
  if (!info) return info.error();
  if (info->vertex_count != connectivity.input_vertex_count)
    return make_error(ErrorCode::corrupt, "geometry: " + std::to_string(info->vertex_count) +
                                              " vertices, the connectivity has " +
                                              std::to_string(connectivity.input_vertex_count));
  auto plan = geometry::build_vertex_prediction(connectivity);
  if (!plan) return plan.error();
  return decode_geometry(bytes, *plan, limits);
}

Result<DecodedSegment> decode_geometry(std::span<const uint8_t> bytes, const geometry::VertexPredictionPlan& plan,
                                       const GeometryLimits& limits) {
  auto info = read_geometry_header(bytes, limits);
  if (!info) return info.error();
  const uint32_t V = info->vertex_count, F = info->frame_count, K = info->basis_count;
  if (V != plan.row_count || plan.entries.size() != plan.row_count)
    return make_error(ErrorCode::corrupt, "geometry: " + std::to_string(V) + " vertices, the connectivity has " +
                                              std::to_string(plan.row_count));
  const size_t header_bytes = geometry::header_bytes(K);
  if (bytes.size() < header_bytes)
    return make_error(ErrorCode::truncated, "geometry: " + std::to_string(bytes.size()) + " bytes, the header of " +
                                                std::to_string(K) + " bases needs " + std::to_string(header_bytes));
  const float coefficient_step = read_f32(&bytes[20]);
  const float mean_step = read_f32(&bytes[24]);
  if (!valid_step(coefficient_step) || !valid_step(mean_step))
    return make_error(ErrorCode::corrupt, "geometry: quantization step not a positive finite number");
  for (uint32_t k = 0; k < K; ++k)
    if (!valid_step(read_f32(&bytes[kFixedHeaderBytes + 4 * k])))
      return make_error(ErrorCode::corrupt, "geometry: basis " + std::to_string(k) + " step not a positive finite number");
  const uint8_t* coding = &bytes[kFixedHeaderBytes + 4ull * K];
  for (uint32_t k = 0; k < K; ++k)
    if ((coding[k] & 7) > geometry::kMaxParallelogramWeight || (coding[k] >> 3) > geometry::kMaxShift)
      return make_error(ErrorCode::corrupt, "geometry: coefficient " + std::to_string(k) + " coding byte " +
                                                std::to_string(coding[k]) + " out of range");
  const std::span<const uint8_t> payload = bytes.subspan(header_bytes);
  const size_t values = 3ull * F;
  const uint64_t decisions = uint64_t(values) * (K + 1) + uint64_t(V) * K;
  if (decisions > (uint64_t(payload.size()) + 8) * geometry::kMaxDecisionsPerByte)
    return make_error(ErrorCode::truncated, "geometry: " + std::to_string(payload.size()) +
                                                " payload bytes cannot hold " +
                                                std::to_string(uint64_t(values) * (K + 1) + uint64_t(V) * K) + " values");

  DecodedSegment segment;
  segment.vertex_count = V;
  segment.frame_count = F;
  segment.basis_count = K;
  std::vector<int32_t> quantized;
  try {
    segment.mean.resize(values);
    segment.basis.resize(values * K);
    segment.coefficients.resize(size_t(V) * K);
    quantized.resize(std::max(values, size_t(V) * K));
  } catch (const std::bad_alloc&) {
    return make_error(ErrorCode::out_of_memory, "geometry: cannot allocate the decoded segment");
  }

  geometry::FastRangeDecoder decoder(payload);
  std::vector<uint8_t> magnitudes;  // context scratch: per value, then per row and k
  try {
    magnitudes.assign(std::max(values, size_t(V) * K), 0);
  } catch (const std::bad_alloc&) {
    return make_error(ErrorCode::out_of_memory, "geometry: cannot allocate the decoder's contexts");
  }
  {
    std::span<int32_t> q(quantized.data(), values);
    geometry::decode_temporal_vector(decoder, q, magnitudes.data());
    for (size_t i = 0; i < values; ++i) segment.mean[i] = geometry::dequantize(q[i], mean_step);
  }
  for (uint32_t k = 0; k < K && !decoder.failed(); ++k) {
    std::span<int32_t> q(quantized.data(), values);
    geometry::decode_temporal_vector(decoder, q, magnitudes.data());
    const float step = read_f32(&bytes[kFixedHeaderBytes + 4 * k]);
    float* out = &segment.basis[size_t(k) * values];
    for (size_t i = 0; i < values; ++i) out[i] = geometry::dequantize(q[i], step);
  }
  if (K > 0 && !decoder.failed()) {
    std::vector<geometry::ResidualModel> models;
    std::vector<uint8_t> weights(K), shifts(K);
    try {
      models.resize(size_t(geometry::kPredictionContexts) * K);
    } catch (const std::bad_alloc&) {
      return make_error(ErrorCode::out_of_memory, "geometry: cannot allocate the coefficient models");
    }
    for (uint32_t k = 0; k < K; ++k) {
      weights[k] = coding[k] & 7;
      shifts[k] = coding[k] >> 3;
    }
    std::fill(magnitudes.begin(), magnitudes.end(), uint8_t(0));
    decode_coefficients(decoder, plan, K, models.data(), weights.data(), shifts.data(), quantized.data(),
                        magnitudes.data());
    for (size_t i = 0; i < size_t(V) * K; ++i)
      segment.coefficients[i] = geometry::dequantize(quantized[i], coefficient_step);
  }
  if (decoder.overrun()) return make_error(ErrorCode::truncated, "geometry: payload ends before its values");
  if (decoder.failed()) return make_error(ErrorCode::corrupt, "geometry: impossible value in the payload");
  // The decoder reads exactly the bytes the encoder wrote: anything else is a damaged stream.
  if (decoder.bytes_consumed() != payload.size())
    return make_error(ErrorCode::corrupt, "geometry: " + std::to_string(payload.size() - decoder.bytes_consumed()) +
                                              " bytes after the payload");
  return segment;
}

}  // namespace coddyac
