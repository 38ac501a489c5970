// Constants and adaptive models of the connectivity bitstream, shared by encoder and decoder so
// that both use exactly the same contexts. The stream layout is described at the top of
// connectivity_decoder.cpp.
#pragma once

#include "connectivity/edgebreaker_core.h"
#include "connectivity/vertex_map_prediction.h"
#include "entropy/range_coder.h"

#include <bit>
#include <cstdint>

namespace coddyac::connectivity {

constexpr uint8_t kMagic[3] = {'E', 'B', 'K'};
constexpr uint8_t kVersion = 6;  // 6: the vertex map as a walk in input order; 5: vertex map
                                 // entries as ranks among neighbour candidates
constexpr uint8_t kOldestVersion = 5;  // the oldest the decoder reads
constexpr size_t kHeaderSize = 16;

// Every triangle costs at least one adaptive binary decision, and a byte of payload holds at
// most entropy::kMaxDecisionsPerByte of them: a stream of n payload bytes therefore holds fewer
// than (n + 8) * kMaxTrianglesPerByte triangles. Checked before allocating.
constexpr uint64_t kMaxTrianglesPerByte = entropy::kMaxDecisionsPerByte;
// Every input vertex is in a triangle (three per triangle at most) or isolated, and each isolated
// vertex costs one direct bit: the vertex count is bounded by the bytes present too.
constexpr uint64_t kMaxIsolatedPerByte = 8;

// Width of a direct-coded index below `count` (0 for count <= 1).
inline int index_bits(uint64_t count) { return count <= 1 ? 0 : int(std::bit_width(count - 1)); }

// CLERS symbols in the context of the two previous symbols, as a binary decision chain
// C? then R? then L? then E? (else S): the common symbols cost one or two decisions.
class ClersModel {
 public:
  void encode(entropy::RangeEncoder& encoder, int symbol) {
    entropy::BitModel* m = models_[context_];
    encoder.encode_bit(m[0], symbol != kSymbolC);
    if (symbol != kSymbolC) {
      encoder.encode_bit(m[1], symbol != kSymbolR);
      if (symbol != kSymbolR) {
        encoder.encode_bit(m[2], symbol != kSymbolL);
        if (symbol != kSymbolL) encoder.encode_bit(m[3], symbol != kSymbolE);
      }
    }
    context_ = last_ * 5 + uint32_t(symbol);
    last_ = uint32_t(symbol);
  }

  int decode(entropy::RangeDecoder& decoder) {
    entropy::BitModel* m = models_[context_];
    int symbol = kSymbolC;
    if (decoder.decode_bit(m[0])) {
      symbol = kSymbolR;
      if (decoder.decode_bit(m[1])) {
        symbol = kSymbolL;
        if (decoder.decode_bit(m[2])) symbol = decoder.decode_bit(m[3]) ? kSymbolS : kSymbolE;
      }
    }
    context_ = last_ * 5 + uint32_t(symbol);
    last_ = uint32_t(symbol);
    return symbol;
  }

 private:
  uint32_t context_ = 0;  // 5 x the symbol before last + the last symbol
  uint32_t last_ = 0;
  entropy::BitModel models_[25][4];
};

// Signed residuals of the vertex map: magnitude class (bit width) in a 3-level bit tree for
// classes 0..6 with an escape to a second 3-level tree for classes 7..13 and from there to a
// 5-level one for classes 14..31 (the residual of an index below 2^31 is below 2^31 in
// magnitude), sign per class, two mantissa bits below the leading one adaptive per class, the
// rest direct. Like entropy::IntegerModel, but the common classes take three decisions instead
// of six and the row-sized jumps of grid-ordered meshes (classes 7..13) six instead of eight:
// each decision costs about the same time (the decoder is branch-free and latency-bound), and
// the map holds most of the stream's decisions. (An adaptive Golomb-Rice code decodes about 10 %
// faster but costs 1 to 2 bits per vertex more on meshes whose order jumps between rows, where
// the class model learns the typical jump; a direct sign bit and one modelled mantissa bit
// decode about 4 % faster and cost up to 0.8 bits per vertex more.)
class ResidualModel {
 public:
  static constexpr int kModelledBits = 2;

  // |value| < 2^31.
  void encode(entropy::RangeEncoder& encoder, int32_t value) {
    const uint32_t magnitude = value < 0 ? uint32_t(-int64_t(value)) : uint32_t(value);
    const int magnitude_class = int(std::bit_width(magnitude));
    if (magnitude_class < kEscape) {
      low_class_.encode(encoder, uint32_t(magnitude_class));
    } else if (magnitude_class < 2 * kEscape) {
      low_class_.encode(encoder, kEscape);
      mid_class_.encode(encoder, uint32_t(magnitude_class - kEscape));
    } else {
      low_class_.encode(encoder, kEscape);
      mid_class_.encode(encoder, kEscape);
      high_class_.encode(encoder, uint32_t(magnitude_class - 2 * kEscape));
    }
    if (magnitude_class == 0) return;
    encoder.encode_bit(sign_[magnitude_class], value < 0 ? 1 : 0);
    const int below = magnitude_class - 1;
    const int modelled = below < kModelledBits ? below : kModelledBits;
    uint32_t node = 1;
    for (int i = 0; i < modelled; ++i) {
      const int bit = int((magnitude >> (below - 1 - i)) & 1u);
      encoder.encode_bit(mantissa_[magnitude_class][node], bit);
      node = (node << 1) | uint32_t(bit);
    }
    if (below > modelled) encoder.encode_direct_bits(magnitude & ((1u << (below - modelled)) - 1u), below - modelled);
  }

  // Always in [-(2^31 - 1), 2^31 - 1]. Inlined so that a caller's local decoder stays in registers.
  [[gnu::always_inline]] int32_t decode(entropy::RangeDecoder& decoder) {
    int magnitude_class = int(low_class_.decode(decoder));
    if (magnitude_class == kEscape) {
      magnitude_class += int(mid_class_.decode(decoder));
      if (magnitude_class == 2 * kEscape) {
        magnitude_class += int(high_class_.decode(decoder));
        if (magnitude_class > 31) {
          decoder.mark_corrupt();
          return 0;
        }
      }
    }
    if (magnitude_class == 0) return 0;
    const int negative = decoder.decode_bit(sign_[magnitude_class]);
    const int below = magnitude_class - 1;
    const int modelled = below < kModelledBits ? below : kModelledBits;
    uint32_t magnitude = 1;
    uint32_t node = 1;
    for (int i = 0; i < modelled; ++i) {
      const uint32_t bit = uint32_t(decoder.decode_bit(mantissa_[magnitude_class][node]));
      node = (node << 1) | bit;
      magnitude = (magnitude << 1) | bit;
    }
    if (below > modelled) magnitude = (magnitude << (below - modelled)) | decoder.decode_direct_bits(below - modelled);
    return negative ? -int32_t(magnitude) : int32_t(magnitude);
  }

 private:
  static constexpr int kEscape = 7;
  entropy::BitTreeModel<3> low_class_;   // classes 0..6, 7: escape
  entropy::BitTreeModel<3> mid_class_;   // classes 7..13, 14: escape
  entropy::BitTreeModel<5> high_class_;  // classes 14..45 (beyond 31: corrupt)
  entropy::BitModel sign_[32];
  entropy::BitModel mantissa_[32][1u << kModelledBits];
};

// The input index step of the version 6 walk (vertex_map_prediction.h): 1, the next input
// vertex, almost always; 0, another copy of the same input vertex (where the mesh was cut); 2 or
// more where input vertices in no output triangle are passed over.
class InputStepModel {
 public:
  void encode(entropy::RangeEncoder& encoder, uint32_t step) {
    encoder.encode_bit(one_, step != 1);
    if (step == 1) return;
    encoder.encode_bit(zero_, step != 0);
    if (step > 1) skip_.encode(encoder, step - 2);
  }
  // Up to 2^32 + 1: the caller checks the running index against the vertex count.
  uint64_t decode(entropy::RangeDecoder& decoder) {
    if (!decoder.decode_bit(one_)) return 1;
    if (!decoder.decode_bit(zero_)) return 0;
    return uint64_t(skip_.decode(decoder)) + 2;
  }

 private:
  entropy::BitModel one_, zero_;
  entropy::UnsignedModel skip_;
};

// All models of one stream, in one place so that encoder and decoder cannot drift apart.
struct StreamModels {
  ClersModel clers;
  entropy::BitModel traverse_start;  // a run goes on past its start triangle
  entropy::BitModel skip_left;       // an S left gate whose triangle was reached another way
  entropy::BitModel zip_veto[2];     // a proposed zip is wrong; [1]: onto an S left edge
  entropy::BitModel explicit_glue;   // a failed zip is replaced by an explicit partner
  entropy::UnsignedModel pair_count;
  entropy::UnsignedModel pair_gap;
  entropy::UnsignedModel hole_count;  // dummy vertices (one per boundary loop)
  entropy::UnsignedModel hole_gap;    // C symbols between two dummy vertices
  // Version 5's vertex map:
  entropy::UnsignedModel cut_count;   // vertex map entries that copy an input vertex already seen
  entropy::BitModel vertex_cut;       // vertex map entry is a cut copy (coded only when cut_count > 0)
  // Both versions': a rank among the candidates (5) or in the frontier (6), or none of them, and
  // then an index minus (the previous one + 1): the input index of the previous first copy (5),
  // the output id of the previous vertex of the walk (6).
  MapRankModel vertex_rank;
  ResidualModel vertex_step;
  InputStepModel input_step;          // version 6: the walk's input index step
};

}  // namespace coddyac::connectivity
