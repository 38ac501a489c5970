// Image comparison for golden tests: a pixel differs when one of its channels differs by more
// than `channel_threshold`; images match when at most `max_fraction` of the pixels differ.
#pragma once

#include "image_codec.h"

#include <string>

namespace coddyac::player::test {

struct CompareResult {
  bool same_size = false;
  uint64_t differing = 0;
  uint64_t total = 0;
  int max_channel_difference = 0;
  RgbaImage diff;  // differing pixels red over a dimmed copy of the expected image
  double fraction() const { return total ? double(differing) / double(total) : 1.0; }
};

CompareResult compare_images(const RgbaImage& expected, const RgbaImage& actual, int channel_threshold);

// The properties of a framed render on a uniform background: the fraction of pixels that differ
// from the corner colour and whether any of them touches the border.
struct Coverage {
  double covered_fraction = 0.0;
  bool touches_border = false;
};
Coverage coverage(const RgbaImage& image);

}  // namespace coddyac::player::test
