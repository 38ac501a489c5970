// PNG/JPEG decoding (base colour textures) and PNG writing (headless frames), through stb.
#pragma once

#include <coddyac/result.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace coddyac::player {

struct RgbaImage {
  uint32_t width = 0;
  uint32_t height = 0;
  std::vector<uint8_t> pixels;  // width x height x 4, rows top to bottom

  uint8_t* pixel(uint32_t x, uint32_t y) { return pixels.data() + (size_t(y) * width + x) * 4; }
  const uint8_t* pixel(uint32_t x, uint32_t y) const { return pixels.data() + (size_t(y) * width + x) * 4; }
};

// Decodes a PNG or JPEG file's bytes (untrusted: stb checks the headers; images over 16384 pixels
// on a side are refused).
Result<RgbaImage> decode_image(std::span<const uint8_t> encoded);
Result<RgbaImage> read_png(const std::string& path);
Result<void> write_png(const std::string& path, const RgbaImage& image);

}  // namespace coddyac::player
