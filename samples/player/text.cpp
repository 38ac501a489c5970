#include "text.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wcast-align"
#include <stb/stb_easy_font.h>
#pragma GCC diagnostic pop

namespace coddyac::player {

namespace {
struct EasyFontVertex {
  float x, y, z;
  uint8_t color[4];
};
}  // namespace

void text_rects(float x, float y, float scale, const std::string& text, Rgba color, std::vector<Rect>& out) {
  if (text.empty()) return;
  // stb_easy_font uses about 270 bytes per character; leave room and let it truncate beyond.
  std::vector<EasyFontVertex> vertices(text.size() * 80 + 64);
  std::string copy = text;
  unsigned char c[4] = {color[0], color[1], color[2], color[3]};
  const int quads = stb_easy_font_print(0, 0, copy.data(), c, vertices.data(),
                                        int(vertices.size() * sizeof(EasyFontVertex)));
  for (int q = 0; q < quads; ++q) {
    const EasyFontVertex* v = &vertices[size_t(q) * 4];
    float x0 = v[0].x, y0 = v[0].y, x1 = v[0].x, y1 = v[0].y;
    for (int i = 1; i < 4; ++i) {
      x0 = std::min(x0, v[i].x), x1 = std::max(x1, v[i].x);
      y0 = std::min(y0, v[i].y), y1 = std::max(y1, v[i].y);
    }
    out.push_back({x + x0 * scale, y + y0 * scale, x + x1 * scale, y + y1 * scale, color});
  }
}

float text_width(const std::string& text, float scale) {
  std::string copy = text;
  return float(stb_easy_font_width(copy.data())) * scale;
}

float text_height(const std::string& text, float scale) {
  std::string copy = text;
  return float(stb_easy_font_height(copy.data())) * scale;
}

void fill_rects(RgbaImage& image, const std::vector<Rect>& rects) {
  for (const Rect& r : rects) {
    const int x0 = std::max(0, int(std::lround(r.x0))), x1 = std::min(int(image.width), int(std::lround(r.x1)));
    const int y0 = std::max(0, int(std::lround(r.y0))), y1 = std::min(int(image.height), int(std::lround(r.y1)));
    const uint32_t a = r.color[3];
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        uint8_t* p = image.pixel(uint32_t(x), uint32_t(y));
        for (int ch = 0; ch < 3; ++ch) p[ch] = uint8_t((r.color[ch] * a + p[ch] * (255 - a) + 127) / 255);
        p[3] = 255;
      }
  }
}

}  // namespace coddyac::player
