// Little-endian serialization helpers for the .cmp tables. ByteReader never reads outside its
// span: a read past the end fails, sets failed() and leaves the output at zero, so a parser can
// read a whole record and check failed() once.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace coddyac::format {

class ByteReader {
 public:
  explicit ByteReader(std::span<const uint8_t> bytes) : bytes_(bytes) {}

  size_t position() const { return position_; }
  size_t remaining() const { return bytes_.size() - position_; }
  bool failed() const { return failed_; }
  // Whether a string() failed for its length limit (not for the bytes left).
  bool string_too_long() const { return string_too_long_; }

  uint32_t u32() { return uint32_t(little_endian(4)); }
  uint64_t u64() { return little_endian(8); }
  int32_t i32() { return int32_t(u32()); }
  float f32() { return std::bit_cast<float>(u32()); }

  // The next `count` bytes (empty and failed when fewer remain).
  std::span<const uint8_t> bytes(uint64_t count) {
    if (failed_ || count > remaining()) {
      failed_ = true;
      return {};
    }
    std::span<const uint8_t> out = bytes_.subspan(position_, size_t(count));
    position_ += size_t(count);
    return out;
  }
  // A u32 length and that many bytes; fails when the length exceeds max_length or the bytes left.
  std::string string(uint32_t max_length) {
    uint32_t length = u32();
    if (length > max_length) {
      failed_ = string_too_long_ = true;
      return {};
    }
    std::span<const uint8_t> b = bytes(length);
    std::string text(b.size(), '\0');
    if (!b.empty()) std::memcpy(text.data(), b.data(), b.size());
    return text;
  }

 private:
  uint64_t little_endian(int count) {
    if (failed_ || remaining() < size_t(count)) {
      failed_ = true;
      return 0;
    }
    uint64_t value = 0;
    for (int i = 0; i < count; ++i) value |= uint64_t(bytes_[position_ + size_t(i)]) << (8 * i);
    position_ += size_t(count);
    return value;
  }

  std::span<const uint8_t> bytes_;
  size_t position_ = 0;
  bool failed_ = false;
  bool string_too_long_ = false;
};

class ByteWriter {
 public:
  void u32(uint32_t value) { little_endian(value, 4); }
  void u64(uint64_t value) { little_endian(value, 8); }
  void i32(int32_t value) { u32(uint32_t(value)); }
  void f32(float value) { u32(std::bit_cast<uint32_t>(value)); }
  void bytes(std::span<const uint8_t> data) { bytes_.insert(bytes_.end(), data.begin(), data.end()); }
  void string(std::string_view text) {
    u32(uint32_t(text.size()));
    bytes_.insert(bytes_.end(), text.begin(), text.end());
  }

  std::vector<uint8_t>& data() { return bytes_; }
  std::vector<uint8_t> take() { return std::move(bytes_); }

 private:
  void little_endian(uint64_t value, int count) {
    uint8_t buffer[8];
    for (int i = 0; i < count; ++i) buffer[i] = uint8_t(value >> (8 * i));
    bytes_.insert(bytes_.end(), buffer, buffer + count);
  }
  std::vector<uint8_t> bytes_;
};

}  // namespace coddyac::format
