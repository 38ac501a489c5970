// Adaptive binary coding of the coefficient prediction residuals, shared by the decoder, the
// encoder and the encoder's rate estimates (which must see exactly the models the coder sees).
//
// Binarization of a residual r, given an activity context c (how large the residuals around it
// were, see activity_context) and a shift s: h = |r| >> s; "h == 0" (model by c); "h == 1"
// (model by c); then h - 1 >= 1 as an Elias-gamma code: its bit width in unary (adaptive, by c
// and position), the bit below the leading one adaptive, the rest direct; then the s low bits of
// |r| (adaptive by position); then the sign when r != 0, adaptive by a sign context (see
// vertex_prediction.h sign_context; temporal_coding.cpp temporal_sign_context for the temporal
// vectors). Small residuals, the common case at the
// rates the codec works at, take one to three binary decisions; large ones get a shift.
#pragma once

#include "entropy/range_coder.h"

#include <bit>
#include <cstdint>

namespace coddyac::geometry {

inline constexpr int kActivityContexts = 5;
inline constexpr int kSignContexts = 9;
inline constexpr int kMaxShift = 24;  // largest shift the format allows
// Residuals are below 2^30 in magnitude (values within +-2^28, predictions of at most 3 terms),
// so the width is at most 29 and always followed by its terminating 0.
inline constexpr int kMaxGammaClass = 31;

struct ResidualModel {
  entropy::BitModel zero[kActivityContexts];
  entropy::BitModel one[kActivityContexts];
  entropy::BitModel sign[kSignContexts];
  entropy::BitModel width[kActivityContexts][kMaxGammaClass];
  entropy::BitModel mantissa[kMaxGammaClass];
  entropy::BitModel low[kMaxShift];  // the shifted-out bits, by position (nearly uniform, but adaptive
                              // bits decode inline where direct bits cost a call)
};

// Context from the magnitudes (saturated at 255) of the residuals already coded nearby: the same
// coefficient of the predicting vertices (`neighbour_sum` over `neighbours` of them) and the
// earlier coefficients of this vertex (`own`, see RowActivity).
inline int activity_context(uint32_t neighbour_sum, uint32_t neighbours, uint32_t own) {
  // 2 * sum / neighbours without a division (exact for sums of up to three bytes; close beyond,
  // encoder and decoder compute the same).
  static constexpr uint32_t kTwiceReciprocal[4] = {0, 2u << 16, 1u << 16, 21846};
  uint32_t s = neighbours ? ((neighbour_sum * kTwiceReciprocal[neighbours & 3]) >> 16) + own : 2 * own + 2;
  // Buckets 0 | 1-2 | 3-5 | 6-12 | 13+ from a table: no data-dependent branch (the context
  // changes value to value, a branch on it would mispredict), and fewer instructions than a sum
  // of comparisons.
  static constexpr uint8_t kBucket[14] = {0, 1, 1, 2, 2, 2, 3, 3, 3, 3, 3, 3, 3, 4};
  return kBucket[s < 13u ? s : 13u];
}

// The part of a coefficient's context that comes from the row itself: the mean of the previous
// coefficient's residual magnitude and of a running average of the earlier ones (measured: ~1%
// smaller than the previous one alone; finer buckets than activity_context's five lose to
// dilution). Integer arithmetic only: encoder and decoder must agree exactly.
struct RowActivity {
  uint32_t previous = 0;
  uint32_t average = 0;  // x16, exponential with weight 1/4
  int context(uint32_t neighbour_sum, uint32_t neighbours) const {
    return activity_context(neighbour_sum, neighbours, (2 * previous + (average >> 4) + 1) / 3);
  }
  void add(uint8_t magnitude) {
    previous = magnitude;
    average = average - (average >> 2) + (uint32_t(magnitude) << 2);
  }
};

// The residual magnitudes of a row's predicting rows, for activity_context.
struct ResidualNeighbourhood {
  const uint8_t* rows[3];
  uint32_t count;
  // `magnitudes` is V x K; `refs` as in VertexPrediction, `count` of them used.
  ResidualNeighbourhood(const uint8_t* magnitudes, uint32_t K, const uint32_t refs[3], uint32_t used)
      : rows{magnitudes + size_t(refs[0]) * K, magnitudes + size_t(refs[1]) * K, magnitudes + size_t(refs[2]) * K},
        count(used) {}
  // Sums of the neighbours' magnitudes for every k (the part of the context known up front).
  void sums(uint32_t K, uint32_t* out) const {
    for (uint32_t k = 0; k < K; ++k) out[k] = 0;
    for (uint32_t i = 0; i < count; ++i)
      for (uint32_t k = 0; k < K; ++k) out[k] += rows[i][k];
  }
  // `extra` joins the neighbours' sum (vertex_prediction.h bend_activity).
  int context(uint32_t k, const RowActivity& own, uint32_t extra = 0) const {
    uint32_t sum = extra;
    for (uint32_t i = 0; i < count; ++i) sum += rows[i][k];
    return own.context(sum, count);
  }
};

// Drives the binarization for a sink: sink.bit(model, bit) and sink.direct(value, count).
// `shift` low bits of |r| are sent as they are (they are close to uniform when residuals are
// large), the rest adaptively: large residuals take few modelled decisions.
template <class Sink>
inline void code_residual(Sink& sink, ResidualModel& m, int context, int32_t r, int shift, int sign_context = 0) {
  const uint32_t magnitude = r < 0 ? uint32_t(-int64_t(r)) : uint32_t(r);
  const uint32_t high = magnitude >> shift;
  sink.bit(m.zero[context], high == 0 ? 0 : 1);
  if (high != 0) {
    sink.bit(m.one[context], high == 1 ? 0 : 1);
    if (high != 1) {
      const uint32_t rest = high - 1;                  // >= 1
      const int width = int(std::bit_width(rest)) - 1;  // bits below the leading one
      for (int i = 0; i < width; ++i) sink.bit(m.width[context][i], 1);
      sink.bit(m.width[context][width], 0);
      if (width > 0) {
        sink.bit(m.mantissa[width], int((rest >> (width - 1)) & 1u));
        if (width > 1) sink.direct(rest & ((1u << (width - 1)) - 1u), width - 1);
      }
    }
  }
  for (int i = shift - 1; i >= 0; --i) sink.bit(m.low[i], int((magnitude >> i) & 1u));
  if (magnitude != 0) sink.bit(m.sign[sign_context], r < 0 ? 1 : 0);
}

struct EncoderSink {
  entropy::RangeEncoder& encoder;
  void bit(entropy::BitModel& model, int b) { encoder.encode_bit(model, b); }
  void direct(uint32_t value, int count) { encoder.encode_direct_bits(value, count); }
};

// Decodes one residual (shift <= kMaxShift, sign_context < kSignContexts); marks the decoder corrupt on a code no encoder
// writes (a magnitude beyond 2^30).
[[gnu::always_inline]] inline int32_t decode_residual(entropy::RangeDecoder& decoder, ResidualModel& m, int context, int shift,
                                                      int sign_context = 0) {
  uint32_t high = 0;
  if (decoder.decode_bit(m.zero[context])) {
    high = 1;
    if (decoder.decode_bit(m.one[context])) {
      int width = 0;
      while (width < kMaxGammaClass - 1 && decoder.decode_bit(m.width[context][width])) ++width;
      if (width >= kMaxGammaClass - 1 || width + shift > 29) {
        decoder.mark_corrupt();
        return 0;
      }
      uint32_t rest = 1;
      if (width > 0) {
        rest = 2u | uint32_t(decoder.decode_bit(m.mantissa[width]));
        if (width > 1) rest = (rest << (width - 1)) | decoder.decode_direct_bits(width - 1);
      }
      high = rest + 1;
    }
  }
  uint32_t magnitude = high;
  for (int i = shift - 1; i >= 0; --i) magnitude = (magnitude << 1) | uint32_t(decoder.decode_bit(m.low[i]));
  if (magnitude == 0) return 0;
  const int32_t value = int32_t(magnitude);
  return decoder.decode_bit(m.sign[sign_context]) ? -value : value;
}


// A residual's magnitude above the shift, saturated: what the activity contexts look at.
inline uint8_t context_magnitude(int32_t r, int shift) {
  uint32_t m = (r < 0 ? uint32_t(-int64_t(r)) : uint32_t(r)) >> shift;
  return uint8_t(m < 255u ? m : 255u);
}

// The shift that suits residuals of this mean magnitude: about two bits left above it.
inline int shift_for_mean_magnitude(double mean) {
  int s = 0;
  while (s < kMaxShift && mean >= double(4u << s)) ++s;
  return s;
}

}  // namespace coddyac::geometry
