// Constants and adaptive models of the connectivity bitstream, shared by encoder and decoder so
// that both use exactly the same contexts. The stream layout is described at the top of
// connectivity_decoder.cpp.
#pragma once

#include "connectivity/edgebreaker_core.h"
#include "entropy/range_coder.h"

#include <bit>
#include <cstdint>

namespace coddyac::connectivity {

constexpr uint8_t kMagic[3] = {'E', 'B', 'K'};
constexpr uint8_t kVersion = 2;
constexpr size_t kHeaderSize = 16;

// Every triangle costs at least one adaptive binary decision, which costs at least
// -log2(1 - 48/65536) > 1/1000 bits; a stream of n payload bytes therefore holds fewer than
// (n + 8) * 8000 triangles. Checked before allocating.
constexpr uint64_t kMaxTrianglesPerByte = 8000;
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
    context_ = (context_ % 5) * 5 + uint32_t(symbol);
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
    context_ = (context_ % 5) * 5 + uint32_t(symbol);
    return symbol;
  }

 private:
  uint32_t context_ = 0;
  entropy::BitModel models_[25][4];
};

// Vertex map prediction. Input meshes are usually ordered spatially, so the input index of a new
// vertex is often the one after the previous new vertex, or after one of the input indices of
// the triangle's other vertices that are numbered already (`known`). Candidates in that order,
// without duplicates, indices already used (`seen`) or indices >= `input_count`.
struct MapCandidates {
  uint32_t value[3] = {0, 0, 0};
  uint32_t count = 0;
};

inline MapCandidates map_candidates(int64_t previous, const uint32_t* known, uint32_t known_count,
                                    const uint8_t* seen, uint32_t input_count) {
  MapCandidates out;
  auto offer = [&](int64_t candidate) {
    if (candidate < 0 || candidate >= int64_t(input_count) || seen[candidate]) return;
    for (uint32_t i = 0; i < out.count; ++i) {
      if (out.value[i] == uint32_t(candidate)) return;
    }
    out.value[out.count++] = uint32_t(candidate);
  };
  offer(previous + 1);
  for (uint32_t i = 0; i < known_count; ++i) offer(int64_t(known[i]) + 1);
  return out;
}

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
  entropy::UnsignedModel cut_count;   // vertex map entries that copy an input vertex already seen
  entropy::BitModel vertex_cut;       // vertex map entry is a cut copy (coded only when cut_count > 0)
  entropy::BitModel vertex_hit[3];    // first copy: is candidate i (MapCandidates order)
  entropy::IntegerModel vertex_step;  // no candidate: input index minus (previous first copy + 1)
};

}  // namespace coddyac::connectivity
