// Adaptive binary coding of the coefficient prediction residuals, shared by the decoder, the
// encoder and the encoder's rate estimates (which must see exactly the models the coder sees).
//
// Binarization of a residual r, given an activity context c (how large the residuals around it
// were, see activity_context): "r == 0" (model by c); the sign; "|r| == 1" (model by c); then
// m = |r| - 1 >= 1 as an Elias-gamma code: the bit width of m in unary (adaptive, by c and
// position), the bit below the leading one adaptive, the rest direct. Small residuals, the common
// case at the rates the codec works at, take one to three binary decisions.
#pragma once

#include "entropy/range_coder.h"

#include <bit>
#include <cstdint>

namespace coddyac::geometry {

inline constexpr int kActivityContexts = 5;
// Residuals are below 2^30 in magnitude (values within +-2^28, predictions of at most 3 terms),
// so the width is at most 29 and always followed by its terminating 0.
inline constexpr int kMaxGammaClass = 31;

struct ResidualModel {
  entropy::BitModel zero[kActivityContexts];
  entropy::BitModel one[kActivityContexts];
  entropy::BitModel sign;
  entropy::BitModel width[kActivityContexts][kMaxGammaClass];
  entropy::BitModel mantissa[kMaxGammaClass];
};

// Context from the magnitudes (saturated at 255) of the residuals already coded nearby: the same
// coefficient of the predicting vertices (`neighbour_sum` over `neighbours` of them) and the
// previous coefficient of this vertex (`previous`, 0 for the first).
inline int activity_context(uint32_t neighbour_sum, uint32_t neighbours, uint32_t previous) {
  uint32_t s = neighbours ? (2 * neighbour_sum) / neighbours + previous : 2 * previous + 2;
  if (s == 0) return 0;
  if (s <= 2) return 1;
  if (s <= 5) return 2;
  if (s <= 12) return 3;
  return 4;
}

// The residual magnitudes of a row's predicting rows, for activity_context.
struct ResidualNeighbourhood {
  const uint8_t* rows[3];
  uint32_t count;
  // `magnitudes` is V x K; `refs` as in VertexPrediction, `count` of them used.
  ResidualNeighbourhood(const uint8_t* magnitudes, uint32_t K, const uint32_t refs[3], uint32_t used)
      : rows{magnitudes + size_t(refs[0]) * K, magnitudes + size_t(refs[1]) * K, magnitudes + size_t(refs[2]) * K},
        count(used) {}
  int context(uint32_t k, uint32_t previous) const {
    uint32_t sum = 0;
    for (uint32_t i = 0; i < count; ++i) sum += rows[i][k];
    return activity_context(sum, count, previous);
  }
};

inline uint8_t saturated_magnitude(int32_t r) {
  uint32_t m = r < 0 ? uint32_t(-int64_t(r)) : uint32_t(r);
  return uint8_t(m < 255u ? m : 255u);
}

// Drives the binarization for a sink: sink.bit(model, bit) and sink.direct(value, count).
template <class Sink>
inline void code_residual(Sink& sink, ResidualModel& m, int context, int32_t r) {
  sink.bit(m.zero[context], r == 0 ? 0 : 1);
  if (r == 0) return;
  sink.bit(m.sign, r < 0 ? 1 : 0);
  const uint32_t magnitude = r < 0 ? uint32_t(-int64_t(r)) : uint32_t(r);
  sink.bit(m.one[context], magnitude == 1 ? 0 : 1);
  if (magnitude == 1) return;
  const uint32_t rest = magnitude - 1;                 // >= 1
  const int width = int(std::bit_width(rest)) - 1;     // bits below the leading one
  for (int i = 0; i < width; ++i) sink.bit(m.width[context][i], 1);
  sink.bit(m.width[context][width], 0);
  if (width == 0) return;
  sink.bit(m.mantissa[width], int((rest >> (width - 1)) & 1u));
  if (width > 1) sink.direct(rest & ((1u << (width - 1)) - 1u), width - 1);
}

struct EncoderSink {
  entropy::RangeEncoder& encoder;
  void bit(entropy::BitModel& model, int b) { encoder.encode_bit(model, b); }
  void direct(uint32_t value, int count) { encoder.encode_direct_bits(value, count); }
};

// Decodes one residual; marks the decoder corrupt on a code no encoder writes.
inline int32_t decode_residual(entropy::RangeDecoder& decoder, ResidualModel& m, int context) {
  if (!decoder.decode_bit(m.zero[context])) return 0;
  const int negative = decoder.decode_bit(m.sign);
  uint32_t magnitude = 1;
  if (decoder.decode_bit(m.one[context])) {
    int width = 0;
    while (width < kMaxGammaClass - 1 && decoder.decode_bit(m.width[context][width])) ++width;
    if (width >= kMaxGammaClass - 1) {
      decoder.mark_corrupt();
      return 0;
    }
    uint32_t rest = 1;
    if (width > 0) {
      rest = 2u | uint32_t(decoder.decode_bit(m.mantissa[width]));
      if (width > 1) rest = (rest << (width - 1)) | decoder.decode_direct_bits(width - 1);
    }
    magnitude = rest + 1;
  }
  return negative ? -int32_t(magnitude) : int32_t(magnitude);
}

}  // namespace coddyac::geometry
