// Text as axis-aligned rectangles (stb_easy_font's segment font), for the GPU overlay and for
// labels drawn straight into CPU images (contact sheets).
#pragma once

#include "image_codec.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace coddyac::player {

using Rgba = std::array<uint8_t, 4>;

struct Rect {
  float x0, y0, x1, y1;  // pixels, y down
  Rgba color;
};

// The glyph rectangles of `text` ('\n' starts a new line) at (x, y), scaled by `scale`
// (1: about 7 pixels per line).
void text_rects(float x, float y, float scale, const std::string& text, Rgba color, std::vector<Rect>& out);
float text_width(const std::string& text, float scale);
float text_height(const std::string& text, float scale);

// Fills rectangles into a CPU image (alpha-blended, clipped to the image).
void fill_rects(RgbaImage& image, const std::vector<Rect>& rects);

}  // namespace coddyac::player
