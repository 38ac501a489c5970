// A decoder for the bitstreams of entropy::RangeEncoder (runtime/src/entropy/range_coder.h),
// bit for bit the arithmetic of entropy::RangeDecoder, written for the geometry decoder's hot
// loop: the bit decision selects with conditional moves instead of a branch (a decision that is
// close to 50/50 would mispredict half the time), and everything is inline. Same safety contract:
// never reads outside its span; reading past the end yields zero bytes and sets overrun().
#pragma once

#include "entropy/range_coder.h"

#include <cstddef>
#include <cstdint>
#include <span>

namespace coddyac::geometry {

class FastRangeDecoder {
 public:
  explicit FastRangeDecoder(std::span<const uint8_t> bytes) : data_(bytes.data()), size_(bytes.size()) {
    // The encoder's first byte is always 0 (its initial cache); the next four fill the window.
    if (next_byte() != 0) corrupt_ = true;
    for (int i = 0; i < 4; ++i) code_ = (code_ << 8) | next_byte();
  }

  [[gnu::always_inline]] int decode_bit(entropy::BitModel& model) {
    const uint32_t bound = (range_ >> entropy::BitModel::kPrecisionBits) * model.probability_of_zero();
    const uint32_t bit = code_ >= bound ? 1u : 0u;
    code_ -= bound & (0u - bit);
    range_ = bit ? range_ - bound : bound;
    model.update(int(bit));
    while (range_ < kTop) shift_in();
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
      while (range_ < kTop) shift_in();
    }
    return value;
  }

  bool overrun() const { return overrun_bytes_ > 0; }
  void mark_corrupt() { corrupt_ = true; }
  bool failed() const { return corrupt_ || overrun_bytes_ > 0; }
  size_t bytes_consumed() const { return position_ + overrun_bytes_; }

 private:
  static constexpr uint32_t kTop = 1u << 24;

  uint8_t next_byte() {
    if (position_ < size_) return data_[position_++];
    ++overrun_bytes_;
    return 0;
  }
  void shift_in() {
    range_ <<= 8;
    code_ = (code_ << 8) | next_byte();
  }

  const uint8_t* data_;
  size_t size_;
  size_t position_ = 0;
  size_t overrun_bytes_ = 0;
  bool corrupt_ = false;
  uint32_t range_ = 0xFFFFFFFFu;
  uint32_t code_ = 0;
};

}  // namespace coddyac::geometry
