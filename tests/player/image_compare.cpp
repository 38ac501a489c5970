#include "image_compare.h"

#include <algorithm>
#include <cstdlib>

namespace coddyac::player::test {

CompareResult compare_images(const RgbaImage& expected, const RgbaImage& actual, int channel_threshold) {
  CompareResult result;
  result.same_size = expected.width == actual.width && expected.height == actual.height;
  if (!result.same_size) return result;
  result.total = uint64_t(expected.width) * expected.height;
  result.diff = expected;
  for (uint32_t y = 0; y < expected.height; ++y)
    for (uint32_t x = 0; x < expected.width; ++x) {
      const uint8_t* e = expected.pixel(x, y);
      const uint8_t* a = actual.pixel(x, y);
      int worst = 0;
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(int(e[c]) - int(a[c])));
      result.max_channel_difference = std::max(result.max_channel_difference, worst);
      uint8_t* d = result.diff.pixel(x, y);
      if (worst > channel_threshold) {
        ++result.differing;
        d[0] = 255, d[1] = 0, d[2] = 0;
      } else {
        d[0] = uint8_t(d[0] / 3), d[1] = uint8_t(d[1] / 3), d[2] = uint8_t(d[2] / 3);
      }
      d[3] = 255;
    }
  return result;
}

Coverage coverage(const RgbaImage& image) {
  Coverage result;
  if (image.width == 0 || image.height == 0) return result;
  const uint8_t* background = image.pixel(0, 0);
  uint64_t covered = 0;
  for (uint32_t y = 0; y < image.height; ++y)
    for (uint32_t x = 0; x < image.width; ++x) {
      const uint8_t* p = image.pixel(x, y);
      const bool differs = std::abs(int(p[0]) - background[0]) > 8 || std::abs(int(p[1]) - background[1]) > 8 ||
                           std::abs(int(p[2]) - background[2]) > 8;
      if (!differs) continue;
      ++covered;
      if (x == 0 || y == 0 || x + 1 == image.width || y + 1 == image.height) result.touches_border = true;
    }
  result.covered_fraction = double(covered) / (double(image.width) * image.height);
  return result;
}

}  // namespace coddyac::player::test
