// The geometry segment bitstream, shared by coddyac::decode_geometry and the cooker's encoder.
//
// Layout (little endian):
//   0  'C' 'D' 'Y' 'G'            magic
//   4  u8 version (9), u8 stream count S (1..kMaxStreams), u8 flags (bit s < S: stream s
//      refines its predictions by the row fit, fit_in_stream; the others 0), u8 smoothing flags
//      (version 9, bit 0: the coefficients are smoothed, the strengths below are present; the
//      other bits 0; 0 before version 9). Version 6 (read too) had one flag for every stream:
//      bit 0, the fit in all of them.
//   8  u32 vertex_count V          (= the connectivity's input_vertex_count)
//  12  u32 frame_count F           (>= 1)
//  16  u32 basis_count K           (<= min(V, 3F))
//  20  f32 coefficient_step        (absolute, model units)
//  24  f32 mean_step               (absolute, model units)
//  28  K x f32 basis_step[k]       (the basis has unit RMS per frame: |b_k|^2 = F)
//  28 + 4K: K x u8 coding[k]    (parallelogram weight of coefficient k in bits 0-2, <= 4, see
//                                 vertex_prediction.h; its residual shift in bits 3-7, <= 24)
//  28 + 5K: K x u16 fit_scale[k]  (>= 1: the typical residual magnitude of coefficient k in
//                                 sixteenths of a step, the row fit's weight, row_fit.h)
//  28 + 7K: (S - 1) x u32: the first coefficients of streams 1 .. S-1 (StreamLayout::first,
//                                 increasing, within (0, K))
//  28 + 7K + 4(S - 1): (S - 1) x u32: the byte sizes of streams 0 .. S-2 (the last one takes the
//                                 rest)
//  28 + 7K + 8(S - 1): (version 9, smoothing flag set) K x 2 u8: coefficient k's smoothing
//                                 strengths in sixteenths, one per class (coefficient_smoothing.h
//                                 smoothing_class), class 2c in bits 0-3 and 2c + 1 in bits 4-7 of
//                                 byte c
//  header_bytes(K, S, version, smoothed): S independent range coded streams. Stream s holds
//     (version 8) the segment's period P in period_bits(F) direct bits: 0 none, else 1 .. F - 1
//        frames (the motion repeats: a looping cycle; the same P in every stream);
//     the temporal vectors j = s, s + S, ... (j = 0 the mean, j = k + 1 basis k), each: temporal
//        predictor (2 bits), when P > 0 a periodic bit (frames P .. F - 1 predicted by the value
//        P frames earlier instead), 5-bit shift, then 3F residuals (residual_coding.h, one fresh
//        model);
//     then the coefficients of its block (StreamLayout): rows in VertexPredictionPlan order, the stream's
//        residuals of each row (residual_coding.h), the model chosen by (prediction context, k),
//        its context by the neighbourhood activity and by the row's earlier residuals *in this
//        stream* (StreamLayout). In a stream whose flag is set, a parallelogram row's prediction
//        is refined by the row fit over its earlier coefficients in this stream (row_fit.h).
// The streams share nothing (models, contexts, bytes): a decoder may run them on several threads.
// All values are integers q (|q| <= kMaxQuantized) and stand for float(q) * step; a version 9
// segment with the smoothing flag then smooths its decoded coefficients over the mesh by the
// header's strengths.
#pragma once

#include "entropy/range_coder.h"
#include "geometry/residual_coding.h"

#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>

namespace coddyac::geometry {

inline constexpr uint8_t kMagic[4] = {'C', 'D', 'Y', 'G'};
// 9: coefficient smoothing; 8: periodic temporal prediction; 7: the row fit chosen per stream (read too); 6: the row fit
// (read too); 5: the coder's adaptation rates 1/8 and 1/64.
inline constexpr uint8_t kVersion = 9;
inline constexpr uint8_t kFirstPeriodVersion = 8;
inline constexpr uint8_t kFirstSmoothingVersion = 9;
inline constexpr uint8_t kOldestReadVersion = 6;
inline constexpr size_t kFixedHeaderBytes = 28;
inline constexpr uint32_t kMaxStreams = 4;
// Header flags: bit s, stream s refines its parallelogram predictions by the row fit (row_fit.h).
// The fit pays where coefficient fields are smooth over an irregular mesh, mostly in the low
// coefficients; in noisy high ones it can cost bytes and always costs decoding time, so the
// encoder decides stream by stream.
inline constexpr uint8_t kFitInEveryStream = (1u << kMaxStreams) - 1;
inline constexpr bool fit_in_stream(uint8_t fit_streams, uint32_t stream) { return ((fit_streams >> stream) & 1u) != 0; }
inline constexpr bool fit_in_every_stream(uint8_t fit_streams, uint32_t streams) {
  const uint8_t every = uint8_t((1u << streams) - 1u);
  return (fit_streams & every) == every;
}
// Version 6's only flag: the fit in every stream.
inline constexpr uint8_t kVersion6FlagRowFit = 1;
inline constexpr size_t smoothing_offset(uint32_t basis_count, uint32_t streams) {
  return kFixedHeaderBytes + 7 * size_t(basis_count) + 8 * size_t(streams - 1);
}
inline constexpr uint8_t kSmoothedFlag = 1;  // header byte 7, version 9 on
// The smoothing strengths' bytes: two four-bit strengths per byte, K x 4 of them.
inline constexpr size_t smoothing_bytes(uint32_t basis_count) { return 2 * size_t(basis_count); }
inline constexpr size_t header_bytes(uint32_t basis_count, uint32_t streams, bool smoothed = false) {
  return smoothing_offset(basis_count, streams) + (smoothed ? smoothing_bytes(basis_count) : 0);
}
// strengths[2 i] in the low four bits of byte i, strengths[2 i + 1] in the high four (each < 16).
inline void pack_smoothing_strengths(std::span<const uint8_t> strengths, uint8_t* out) {
  for (size_t i = 0; i + 1 < strengths.size(); i += 2) out[i / 2] = uint8_t(strengths[i] | (strengths[i + 1] << 4));
}
inline void unpack_smoothing_strengths(const uint8_t* in, std::span<uint8_t> strengths) {
  for (size_t i = 0; i + 1 < strengths.size(); i += 2) {
    strengths[i] = in[i / 2] & 15;
    strengths[i + 1] = uint8_t(in[i / 2] >> 4);
  }
}
inline constexpr size_t fit_scales_offset(uint32_t basis_count) { return kFixedHeaderBytes + 5 * size_t(basis_count); }
inline constexpr size_t stream_blocks_offset(uint32_t basis_count) { return kFixedHeaderBytes + 7 * size_t(basis_count); }
inline constexpr size_t stream_sizes_offset(uint32_t basis_count, uint32_t streams) {
  return stream_blocks_offset(basis_count) + 4 * size_t(streams - 1);
}

// Which stream codes what: the coefficients in S contiguous blocks, stream s coding k in
// [first[s], first[s + 1]) as its columns 0, 1, ... (contiguous, so that a row's fit learns from
// every earlier coefficient of its block); temporal vector j (0 the mean, k + 1 basis k) in
// stream j % S.
struct StreamLayout {
  uint32_t streams = 1;                   // S, 1..kMaxStreams
  uint32_t first[kMaxStreams + 1] = {};   // first[0] = 0, first[S] = K, increasing

  static StreamLayout single(uint32_t K) {
    StreamLayout layout;
    layout.first[1] = K;
    return layout;
  }
  uint32_t stream_of_coefficient(uint32_t k) const {
    uint32_t s = 0;
    while (s + 1 < streams && k >= first[s + 1]) ++s;
    return s;
  }
  uint32_t column_of_coefficient(uint32_t k) const { return k - first[stream_of_coefficient(k)]; }
  uint32_t coefficient_of(uint32_t stream, uint32_t column) const { return first[stream] + column; }
  uint32_t columns(uint32_t stream) const { return first[stream + 1] - first[stream]; }
  uint32_t stream_of_temporal(uint32_t j) const { return j % streams; }
};
// Quantized values stay within +-2^28. Coefficient predictions (at most three terms) stay within
// +-3 * 2^28, temporal ones are clamped to +-2^28: residuals stay below 2^30 in magnitude.
inline constexpr int32_t kMaxQuantized = 1 << 28;
// Every value takes at least one binary decision, and a byte of payload holds at most
// entropy::kMaxDecisionsPerByte of them: the decoder refuses counts the payload cannot hold
// before allocating anything for them.
inline constexpr uint64_t kMaxDecisionsPerByte = entropy::kMaxDecisionsPerByte;


// Temporal predictors of a trajectory-like vector (3F values, axes interleaved).
enum class TemporalPredictor : uint8_t {
  previous = 0,   // the same axis one frame earlier
  linear = 1,     // extrapolation from the two previous frames
  quadratic = 2,  // from the three previous frames (smooth, slowly varying vectors)
  none = 3,       // no prediction (noise-like vectors)
};
inline constexpr uint32_t kTemporalPredictors = 4;

// The bits of a segment's period: enough for F - 1 (0 for a single frame, which has none).
inline int period_bits(uint32_t frame_count) { return frame_count > 1 ? int(std::bit_width(frame_count - 1)) : 0; }
// The period a temporal vector is predicted with: the segment's where the vector says periodic.
inline uint32_t vector_period(uint32_t segment_period, bool periodic) { return periodic ? segment_period : 0; }

// Value `index` of a temporal vector predicted from the values before it. With a `period` P
// (frames; 0 none), values from frame P on are predicted by the same axis P frames earlier: a
// looping motion repeats its basis and mean (horse's gallop is two cycles of 24 frames).
inline int64_t predict_in_time(const int32_t* values, size_t index, TemporalPredictor predictor, uint32_t period = 0) {
  if (period != 0 && index >= 3 * size_t(period)) return values[index - 3 * size_t(period)];
  if (index < 3 || predictor == TemporalPredictor::none) return 0;
  const int64_t p1 = values[index - 3];
  if (index < 6 || predictor == TemporalPredictor::previous) return p1;
  const int64_t p2 = values[index - 6];
  const int64_t p = (index < 9 || predictor == TemporalPredictor::linear) ? 2 * p1 - p2
                                                                           : 3 * (p1 - p2) + values[index - 9];
  return p > kMaxQuantized ? kMaxQuantized : p < -kMaxQuantized ? -kMaxQuantized : p;
}

inline float dequantize(int32_t q, float step) { return float(q) * step; }

// The steps a segment may have (coefficients, mean, each basis vector): normal floats up to 2^30.
// Then every value is finite (at most 2^58), and so is every position, a mean plus at most 1024
// products of two values (2^58 * 2^58 * 2^10 < FLT_MAX = 2^128); the encoder refuses others.
inline constexpr float kMinStep = 0x1p-126f;  // FLT_MIN: 1 / step stays finite
inline constexpr float kMaxStep = 0x1p30f;
inline bool step_in_range(float step) { return step >= kMinStep && step <= kMaxStep; }  // false for NaN

inline void write_u32(uint8_t* out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out[i] = uint8_t(v >> (8 * i));
}
inline void write_u16(uint8_t* out, uint16_t v) {
  out[0] = uint8_t(v);
  out[1] = uint8_t(v >> 8);
}
inline uint16_t read_u16(const uint8_t* in) { return uint16_t(in[0] | (in[1] << 8)); }
inline uint32_t read_u32(const uint8_t* in) {
  return uint32_t(in[0]) | (uint32_t(in[1]) << 8) | (uint32_t(in[2]) << 16) | (uint32_t(in[3]) << 24);
}

// Temporal vectors start with their predictor (2 direct bits) and residual shift (kShiftBits).
inline constexpr int kShiftBits = 5;

// Residual context of value i of a temporal vector: the residual magnitudes of the same axis one
// frame earlier, of the same value in the stream's previous basis vector (`above`, nullptr for
// the mean and a stream's first basis vector: fast or noisy frames are so in many components)
// and of the previous value (geometry/residual_coding.h activity_context).
inline int temporal_context(const uint8_t* magnitudes, const uint8_t* above, size_t i);

// Codes one temporal vector: the predictor bits, with a segment period (> 0) the periodic bit,
// the shift, then the residuals (one fresh model). `values` within kMaxQuantized, shift <=
// kMaxShift; `periodic` only with a period; `above` as in temporal_context (nullptr or
// values.size() bytes); the residual magnitudes go to `magnitudes` (values.size() bytes).
void encode_temporal_vector(entropy::RangeEncoder& encoder, std::span<const int32_t> values,
                            TemporalPredictor predictor, uint32_t segment_period, bool periodic, int shift,
                            const uint8_t* above, uint8_t* magnitudes);

// Decodes one temporal vector of `count` values into `values`; its residual magnitudes go to
// `magnitudes` (`count` bytes), `above` as in temporal_context, `segment_period` as the stream
// declared it (0 before version 8). Marks the decoder corrupt on values beyond kMaxQuantized or a
// shift beyond kMaxShift.
void decode_temporal_vector(entropy::RangeDecoder& decoder, int32_t* values, uint8_t* magnitudes,
                            const uint8_t* above, size_t count, uint32_t segment_period);

// Sign context of value i of a temporal vector: the signs of its prediction and of the same
// axis' residual one frame earlier (`earlier_sign` -1, 0, 1), geometry::kSignContexts values.
inline int temporal_sign_context(int64_t prediction, int earlier_sign) {
  return 3 * (int(prediction > 0) - int(prediction < 0) + 1) + earlier_sign + 1;
}
inline int residual_sign(int32_t r) { return int(r > 0) - int(r < 0); }

inline int temporal_context(const uint8_t* magnitudes, const uint8_t* above, size_t i) {
  const uint32_t earlier = i >= 3 ? magnitudes[i - 3] : 0;
  const uint32_t previous = i >= 1 ? magnitudes[i - 1] : 0;
  const uint32_t vertical = above ? above[i] : 0;
  return activity_context(earlier + vertical, uint32_t(i >= 3) + uint32_t(above != nullptr), previous);
}

}  // namespace coddyac::geometry
