// SPDX-License-Identifier: MIT
#include "preview/text_overlay.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include <stb/stb_easy_font.h>

namespace poselod {
namespace preview {
namespace {

constexpr Rgb kText{0, 0, 0};

}  // namespace

int text_scale(int width, int height) { return (width >= 200 && height >= 120) ? 2 : 1; }

int line_count(const std::string& text) {
  if (text.empty()) return 0;
  return 1 + int(std::count(text.begin(), text.end(), '\n'));
}

void put_pixel(Image* image, int x, int y, Rgb c) {
  uint8_t* p = image->rgb.data() + (size_t(y) * size_t(image->width) + size_t(x)) * 3;
  p[0] = c.r;
  p[1] = c.g;
  p[2] = c.b;
}

// stb_easy_font has glyphs for 32..126 only.
void draw_text(Image* image, const std::string& text, int x0, int y0, int scale, int cx0, int cy0, int cx1, int cy1) {
  std::string ascii = text;
  for (char& ch : ascii) {
    const int code = static_cast<unsigned char>(ch);
    if (ch == '\t') ch = ' ';
    else if (ch != '\n' && (code < 32 || code > 126)) ch = '?';
  }
  // 16 bytes per vertex, 4 vertices per quad; no glyph has more than 16 quads.
  constexpr size_t kQuadBytes = 64, kMaxQuadsPerGlyph = 16;
  std::vector<char> quads(ascii.size() * kMaxQuadsPerGlyph * kQuadBytes + kQuadBytes);
  const int count = stb_easy_font_print(0.0f, 0.0f, ascii.data(), nullptr, quads.data(), int(quads.size()));
  for (int q = 0; q < count; ++q) {
    float lo[2] = {HUGE_VALF, HUGE_VALF}, hi[2] = {-HUGE_VALF, -HUGE_VALF};
    for (size_t corner = 0; corner < 4; ++corner) {
      float xy[2];
      std::memcpy(xy, quads.data() + size_t(q) * kQuadBytes + corner * 16, sizeof(xy));
      for (int k = 0; k < 2; ++k) {
        lo[k] = std::min(lo[k], xy[k]);
        hi[k] = std::max(hi[k], xy[k]);
      }
    }
    const int px0 = std::max(cx0, x0 + int(lo[0]) * scale), px1 = std::min(cx1, x0 + int(hi[0]) * scale);
    const int py0 = std::max(cy0, y0 + int(lo[1]) * scale), py1 = std::min(cy1, y0 + int(hi[1]) * scale);
    for (int y = py0; y < py1; ++y)
      for (int x = px0; x < px1; ++x) put_pixel(image, x, y, kText);
  }
}

}  // namespace preview
}  // namespace poselod
