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

  // The estimates never leave [kFastFloor, 2^16 - kFastFloor] and [kSlowFloor, 2^16 -
  // kSlowFloor] (see update_masked), so the average stays within [kMinProbability, 2^16 -
  // kMinProbability] without clamping.
  uint32_t probability_of_zero() const { return (fast_ + slow_) >> 1; }

  [[gnu::always_inline]] void update(int bit) { update_masked(0u - uint32_t(bit)); }
  // `mask` is all ones for a 1 bit, zero for a 0 bit. Branch-free (a branch on the bit would
  // mispredict as often as the bit is unpredictable; GCC turns ternaries into branches here).
  // Each estimate moves by (target - p) >> shift, arithmetic. After 1 bits it comes down to its
  // target exactly (steps of at least 1 until it is there), so the floor is the target; after 0
  // bits it stops 2^shift - 1 short of its target (the shifted distance is then 0), so that target
  // sits 2^shift - 1 above the ceiling.
  [[gnu::always_inline]] void update_masked(uint32_t mask) {
    const uint32_t fast_target = kFastTargetZero + (mask & (kFastFloor - kFastTargetZero));
    const uint32_t slow_target = kSlowTargetZero + (mask & (kSlowFloor - kSlowTargetZero));
    fast_ = uint32_t(int32_t(fast_) + (int32_t(fast_target - fast_) >> kFastShift));
    slow_ = uint32_t(int32_t(slow_) + (int32_t(slow_target - slow_) >> kSlowShift));
  }

 private:
  // Adaptation rates 1/8 and 1/64, measured on every Coddyac stream against 1/16 and 1/128 (the
  // LZMA-like pair it had first) and other pairs from 1/4 to 1/256: 1 to 1.2 % smaller geometry,
  // 2 to 3 % smaller Edgebreaker strings. A count-driven warm-up of the rates gained another 0.5 %
  // but cost a tenth of the decoding speed.
  static constexpr int kFastShift = 3;
  static constexpr int kSlowShift = 6;
  // The fast estimate's floor is its natural one (p - floor(p / 8) after a 1); the slow one's is
  // raised so that the average never goes below 48 / 2^16, the floor every count bound in the
  // decoders is derived from (entropy::max_decisions_in).
  static constexpr uint32_t kFastFloor = (1u << kFastShift) - 1;  // 7
  static constexpr uint32_t kSlowFloor = 89;
  static constexpr uint32_t kFastTargetZero = (1u << kPrecisionBits) - kFastFloor + (1u << kFastShift) - 1;
  static constexpr uint32_t kSlowTargetZero = (1u << kPrecisionBits) - kSlowFloor + (1u << kSlowShift) - 1;

 public:
  // The most skewed probability a model reaches (see probability_of_zero), for bounds on counts.
  static constexpr uint32_t kMinProbability = (kFastFloor + kSlowFloor) / 2;  // 48
  static_assert(kMinProbability >= 48, "the decoders' count bounds assume a floor of 48");

 private:
  uint32_t fast_ = 1u << (kPrecisionBits - 1);
  uint32_t slow_ = 1u << (kPrecisionBits - 1);
};

// An upper bound on the binary decisions that `bytes` of coded data can hold. The cheapest decision
// costs -log2(1 - 48/65536) ~= 0.00106 bits (BitModel::kMinProbability), so a byte holds fewer
// than 7,600 of them. Decoders compare declared counts against this before they allocate: a count
// that passes is at most a few thousand times the input size.
inline constexpr uint64_t kMaxDecisionsPerByte = 7600;
static_assert(kMaxDecisionsPerByte * 0.00106 >= 8.0, "a byte must not hold more decisions than the bound says");
// With a rounder margin (8192 per byte) for the tables that check against it.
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

// The decoder is written for hot loops (every Coddyac decoder's inner loop is decode_bit): it is
// inline everywhere (always_inline: GCC otherwise keeps it out of line in large callers), and the
// decision selects with conditional moves instead of a branch (a decision close to 50/50 would
// mispredict half the time). The state is a few scalars, so a caller that copies a decoder into a
// local for a loop keeps it in registers. Copyable; it does not own the bytes.
class RangeDecoder {
 public:
  RangeDecoder() = default;
  explicit RangeDecoder(std::span<const uint8_t> bytes) { reset(bytes); }
  void reset(std::span<const uint8_t> bytes) {
    data_ = bytes.data();
    size_ = bytes.size();
    position_ = 0;
    overrun_bytes_ = 0;
    corrupt_ = false;
    range_ = 0xFFFFFFFFu;
    code_ = 0;
    // The encoder's first byte is always 0 (the initial cache); the next four fill the window.
    if (next_byte() != 0) corrupt_ = true;
    for (int i = 0; i < 4; ++i) code_ = (code_ << 8) | next_byte();
  }

  [[gnu::always_inline]] int decode_bit(BitModel& model) {
    const uint32_t bound = (range_ >> BitModel::kPrecisionBits) * model.probability_of_zero();
    const uint32_t bit = code_ >= bound ? 1u : 0u;
    const uint32_t mask = 0u - bit;
    code_ -= bound & mask;
    range_ = bound + ((range_ - 2 * bound) & mask);  // bit 1: range - bound; bit 0: bound
    model.update_masked(mask);
    normalize();
    return int(bit);
  }
  // Equiprobable bits, most significant first; count in [0, 32].
  uint32_t decode_direct_bits(int count) {
    uint32_t value = 0;
    for (int i = 0; i < count; ++i) {
      range_ >>= 1;
      const uint32_t bit = code_ >= range_ ? 1u : 0u;
      code_ -= range_ & (0u - bit);
      value = (value << 1) | bit;
      normalize();
    }
    return value;
  }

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
    if (position_ < size_) return data_[position_++];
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
  const uint8_t* data_ = nullptr;
  size_t size_ = 0;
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
