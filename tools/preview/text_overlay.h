// SPDX-License-Identifier: MIT
#pragma once

// Captions and titles drawn into a preview picture with stb_easy_font (libstb-dev): each glyph a
// few axis-aligned quads in font units, one line every kLineHeight units, drawn `scale` pixels
// per unit in black. Printable ASCII only: other bytes are drawn as '?', tabs as spaces.

#include <string>

#include "preview/raycast_renderer.h"

namespace poselod {
namespace preview {

constexpr int kLineHeight = 12;  // font units per text line

// Pixels per font unit for a panel of this size: 2 for panels of at least 200x120, else 1.
int text_scale(int width, int height);

// Lines of `text` ('\n' separates them); 0 for an empty text.
int line_count(const std::string& text);

// Sets pixel (x, y), which must lie inside the image.
void put_pixel(Image* image, int x, int y, Rgb c);

// Draws `text` with its top-left corner at (x0, y0), clipped to [cx0, cx1) x [cy0, cy1), which
// must lie inside the image.
void draw_text(Image* image, const std::string& text, int x0, int y0, int scale, int cx0, int cy0, int cx1, int cy1);

}  // namespace preview
}  // namespace poselod
