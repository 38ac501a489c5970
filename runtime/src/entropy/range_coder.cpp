#include "entropy/range_coder.h"

#include <bit>
#include <cassert>

namespace coddyac::entropy {

// --- RangeEncoder -------------------------------------------------------------------------------
// Carry propagation as in LZMA's coder: a byte is held back (cache_) together with the count of
// 0xFF bytes after it, until it is known whether a carry will ripple into it.

void RangeEncoder::shift_low() {
  if (uint32_t(low_) < 0xFF000000u || (low_ >> 32) != 0) {
    uint8_t carry = uint8_t(low_ >> 32);
    uint8_t held = cache_;
    do {
      bytes_.push_back(uint8_t(held + carry));
      held = 0xFF;
    } while (--cache_size_ != 0);
    cache_ = uint8_t(low_ >> 24);
  }
  ++cache_size_;
  low_ = (low_ & 0x00FFFFFFu) << 8;
}

void RangeEncoder::encode_direct_bits(uint32_t value, int count) {
  assert(count >= 0 && count <= 32);
  for (int i = count - 1; i >= 0; --i) {
    range_ >>= 1;
    if ((value >> i) & 1u) low_ += range_;
    while (range_ < (1u << 24)) {
      range_ <<= 8;
      shift_low();
    }
  }
}

std::vector<uint8_t> RangeEncoder::finish() {
  for (int i = 0; i < 5; ++i) shift_low();
  std::vector<uint8_t> out = std::move(bytes_);
  *this = RangeEncoder();
  return out;
}

// --- Integer models -----------------------------------------------------------------------------

namespace {

// Bits below the leading one of a magnitude in class c (bit width c >= 1): the top ones adaptive.
void encode_mantissa(RangeEncoder& encoder, BitModel* models, uint32_t magnitude, int magnitude_class) {
  int below = magnitude_class - 1;
  int modelled = below < IntegerModel::kModelledMantissaBits ? below : IntegerModel::kModelledMantissaBits;
  uint32_t node = 1;
  for (int i = 0; i < modelled; ++i) {
    int bit = int((magnitude >> (below - 1 - i)) & 1u);
    encoder.encode_bit(models[node], bit);
    node = (node << 1) | uint32_t(bit);
  }
  int direct = below - modelled;
  if (direct > 0) encoder.encode_direct_bits(magnitude & ((1u << direct) - 1u), direct);
}

uint32_t decode_mantissa(RangeDecoder& decoder, BitModel* models, int magnitude_class) {
  int below = magnitude_class - 1;
  int modelled = below < IntegerModel::kModelledMantissaBits ? below : IntegerModel::kModelledMantissaBits;
  uint32_t magnitude = 1;
  uint32_t node = 1;
  for (int i = 0; i < modelled; ++i) {
    int bit = decoder.decode_bit(models[node]);
    node = (node << 1) | uint32_t(bit);
    magnitude = (magnitude << 1) | uint32_t(bit);
  }
  int direct = below - modelled;
  if (direct > 0) magnitude = (magnitude << direct) | decoder.decode_direct_bits(direct);
  return magnitude;
}

}  // namespace

void IntegerModel::encode(RangeEncoder& encoder, int32_t value) {
  assert(value != INT32_MIN);
  uint32_t magnitude = value < 0 ? uint32_t(-int64_t(value)) : uint32_t(value);
  int magnitude_class = int(std::bit_width(magnitude));
  magnitude_class_.encode(encoder, uint32_t(magnitude_class));
  if (magnitude_class == 0) return;
  encoder.encode_bit(sign_[magnitude_class], value < 0 ? 1 : 0);
  encode_mantissa(encoder, mantissa_[magnitude_class], magnitude, magnitude_class);
}

int32_t IntegerModel::decode(RangeDecoder& decoder) {
  uint32_t magnitude_class = magnitude_class_.decode(decoder);
  if (magnitude_class == 0) return 0;
  if (magnitude_class > 31) {
    decoder.mark_corrupt();
    return 0;
  }
  int negative = decoder.decode_bit(sign_[magnitude_class]);
  uint32_t magnitude = decode_mantissa(decoder, mantissa_[magnitude_class], int(magnitude_class));
  return negative ? -int32_t(magnitude) : int32_t(magnitude);
}

void UnsignedModel::encode(RangeEncoder& encoder, uint32_t value) {
  int magnitude_class = int(std::bit_width(value));
  magnitude_class_.encode(encoder, uint32_t(magnitude_class));
  if (magnitude_class == 0) return;
  encode_mantissa(encoder, mantissa_[magnitude_class], value, magnitude_class);
}

uint32_t UnsignedModel::decode(RangeDecoder& decoder) {
  uint32_t magnitude_class = magnitude_class_.decode(decoder);
  if (magnitude_class == 0) return 0;
  if (magnitude_class > 32) {
    decoder.mark_corrupt();
    return 0;
  }
  return decode_mantissa(decoder, mantissa_[magnitude_class], int(magnitude_class));
}

}  // namespace coddyac::entropy
