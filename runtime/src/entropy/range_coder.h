// Adaptive binary range coder, shared by every Coddyac bitstream (connectivity, geometry, attributes).
//
// The coder works on binary decisions with adaptive probabilities (BitModel); larger alphabets are
// built from them as binary trees (BitTreeModel) and signed integers as an adaptively coded
// magnitude class followed by mantissa bits (IntegerModel). Context modelling is done by the
// caller: keep one model per context and pass the one that applies.
//
// RangeDecoder is safe for untrusted input: it never reads outside the span it was given. Reading
// past the end yields zero bytes and sets overrun(), which a well-formed stream never does, so a
// decoder checks overrun() (and its own counts) before trusting what it decoded.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace coddyac::entropy {

// Probability that the next bit is 0, learnt from the bits seen so far. Two estimates adapt at
// different speeds (fast reacts to local change, slow is precise on stationary data); the coder
// uses their average.
class BitModel {
 public:
  static constexpr int kPrecisionBits = 16;

  uint32_t probability_of_zero() const {
    uint32_t p = (uint32_t(fast_) + uint32_t(slow_)) >> 1;
    if (p < kMinProbability) p = kMinProbability;
    if (p > (1u << kPrecisionBits) - kMinProbability) p = (1u << kPrecisionBits) - kMinProbability;
    return p;
  }

  void update(int bit) {
    if (bit) {
      fast_ -= fast_ >> kFastShift;
      slow_ -= slow_ >> kSlowShift;
    } else {
      fast_ += ((1u << kPrecisionBits) - fast_) >> kFastShift;
      slow_ += ((1u << kPrecisionBits) - slow_) >> kSlowShift;
    }
  }

 private:
  static constexpr uint32_t kMinProbability = 48;
  static constexpr int kFastShift = 4;
  static constexpr int kSlowShift = 7;
  uint32_t fast_ = 1u << (kPrecisionBits - 1);
  uint32_t slow_ = 1u << (kPrecisionBits - 1);
};

// An upper bound on the binary decisions that `bytes` of coded data can hold. The cheapest decision
// costs -log2(1 - 48/65536) ~= 0.00106 bits (the most skewed probability a BitModel reaches), so a
// byte holds fewer than 7,600 of them. Decoders compare declared counts against this before they
// allocate: a count that passes is at most a few thousand times the input size.
constexpr uint64_t max_decisions_in(size_t bytes) { return (uint64_t(bytes) + 8) * 8192; }

class RangeEncoder {
 public:
  void encode_bit(BitModel& model, int bit);
  // Equiprobable bits, most significant first; count in [0, 32].
  void encode_direct_bits(uint32_t value, int count);
  // Flushes the coder state and returns the bytes; the encoder is reset afterwards.
  std::vector<uint8_t> finish();
  // Bytes produced so far (excluding the few still held in the coder state).
  size_t bytes_so_far() const { return bytes_.size(); }

 private:
  void shift_low();

  uint64_t low_ = 0;
  uint32_t range_ = 0xFFFFFFFFu;
  uint8_t cache_ = 0;
  uint64_t cache_size_ = 1;
  std::vector<uint8_t> bytes_;
};

class RangeDecoder {
 public:
  RangeDecoder() = default;
  explicit RangeDecoder(std::span<const uint8_t> bytes) { reset(bytes); }
  void reset(std::span<const uint8_t> bytes);

  int decode_bit(BitModel& model);
  uint32_t decode_direct_bits(int count);

  // True once the decoder needed bytes beyond its input: the stream is truncated or corrupt.
  bool overrun() const { return overrun_bytes_ > 0; }
  // Models call this when they decode a symbol no encoder can produce.
  void mark_corrupt() { corrupt_ = true; }
  // True when anything decoded so far is not to be trusted (overrun or impossible symbol).
  bool failed() const { return corrupt_ || overrun_bytes_ > 0; }
  // Bytes of input consumed so far (including the initial 5-byte window).
  size_t bytes_consumed() const { return position_ + overrun_bytes_; }

 private:
  uint8_t next_byte() {
    if (position_ < bytes_.size()) return bytes_[position_++];
    ++overrun_bytes_;
    return 0;
  }
  void normalize() {
    while (range_ < kTop) {
      range_ <<= 8;
      code_ = (code_ << 8) | next_byte();
    }
  }

  static constexpr uint32_t kTop = 1u << 24;
  std::span<const uint8_t> bytes_;
  size_t position_ = 0;
  size_t overrun_bytes_ = 0;
  bool corrupt_ = false;
  uint32_t range_ = 0xFFFFFFFFu;
  uint32_t code_ = 0;
};

inline void RangeEncoder::encode_bit(BitModel& model, int bit) {
  uint32_t bound = (range_ >> BitModel::kPrecisionBits) * model.probability_of_zero();
  if (!bit) {
    range_ = bound;
  } else {
    low_ += bound;
    range_ -= bound;
  }
  model.update(bit);
  while (range_ < (1u << 24)) {
    range_ <<= 8;
    shift_low();
  }
}

inline int RangeDecoder::decode_bit(BitModel& model) {
  uint32_t bound = (range_ >> BitModel::kPrecisionBits) * model.probability_of_zero();
  int bit;
  if (code_ < bound) {
    range_ = bound;
    bit = 0;
  } else {
    code_ -= bound;
    range_ -= bound;
    bit = 1;
  }
  model.update(bit);
  normalize();
  return bit;
}

// A symbol of kBits bits, coded most significant bit first, each bit in the context of the bits
// above it (2^kBits - 1 models): an adaptive model of an alphabet of size 2^kBits.
template <int kBits>
class BitTreeModel {
 public:
  static constexpr uint32_t kSymbolCount = 1u << kBits;

  void encode(RangeEncoder& encoder, uint32_t symbol) {
    uint32_t node = 1;
    for (int i = kBits - 1; i >= 0; --i) {
      int bit = int((symbol >> i) & 1u);
      encoder.encode_bit(models_[node], bit);
      node = (node << 1) | uint32_t(bit);
    }
  }

  uint32_t decode(RangeDecoder& decoder) {
    uint32_t node = 1;
    for (int i = 0; i < kBits; ++i) node = (node << 1) | uint32_t(decoder.decode_bit(models_[node]));
    return node - kSymbolCount;
  }

 private:
  BitModel models_[kSymbolCount];
};

// Signed integers with a roughly Laplacian distribution around zero (prediction residuals).
// Coded as: magnitude class (bit width of |v|, adaptive), sign (adaptive per class), then the
// bits below the leading one: the top kModelledMantissaBits adaptive per class, the rest direct.
class IntegerModel {
 public:
  static constexpr int kModelledMantissaBits = 2;

  void encode(RangeEncoder& encoder, int32_t value);
  // Always returns a value in [-(2^31 - 1), 2^31 - 1]; corrupt input gives garbage values, never UB.
  int32_t decode(RangeDecoder& decoder);

 private:
  BitTreeModel<6> magnitude_class_;  // classes 0..32 used
  BitModel sign_[33];
  BitModel mantissa_[33][1u << kModelledMantissaBits];
};

// Unsigned integers in [0, 2^32): same scheme without the sign (counts, lengths, offsets).
class UnsignedModel {
 public:
  void encode(RangeEncoder& encoder, uint32_t value);
  uint32_t decode(RangeDecoder& decoder);

 private:
  BitTreeModel<6> magnitude_class_;
  BitModel mantissa_[33][1u << IntegerModel::kModelledMantissaBits];
};

}  // namespace coddyac::entropy
