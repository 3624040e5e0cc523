// Rectangles of the window in pixels, and the scissored drawing every layer of the window's
// frame shares (the views' compositor, ImGui's clears).
#pragma once

#include <algorithm>
#include <functional>
#include <vector>

namespace spherecal {

// A rectangle in window pixels, origin top left (ImGui's convention).
struct PixelRect {
  float x = 0, y = 0, w = 0, h = 0;
  bool Contains(float px, float py) const { return px >= x && py >= y && px < x + w && py < y + h; }
  bool operator==(const PixelRect& o) const { return x == o.x && y == o.y && w == o.w && h == o.h; }
};

// A rectangle in whole pixels, origin top left: [x0, x1) x [y0, y1).
struct IntBox {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
  long area() const { return empty() ? 0 : long{width()} * height(); }
  IntBox Intersect(const IntBox& o) const {
    return {std::max(x0, o.x0), std::max(y0, o.y0), std::min(x1, o.x1), std::min(y1, o.y1)};
  }
  bool operator==(const IntBox& o) const {
    return x0 == o.x0 && y0 == o.y0 && x1 == o.x1 && y1 == o.y1;
  }
};

// A rectangle in GL pixels, origin bottom left.
struct GlRect {
  int x = 0, y = 0, w = 0, h = 0;
};

// `p` (window pixels, top-left origin) rounded to whole pixels, in GL's bottom-left origin of a
// window `window_height` pixels high.
GlRect ToGl(const PixelRect& p, int window_height);
// A GL rectangle of a window `window_height` pixels high as a box with a top-left origin.
IntBox BoxOf(const GlRect& r, int window_height);
// `p` rounded to whole pixels (top-left origin).
IntBox BoxOf(const PixelRect& p);

// Runs `draw` once with no scissor test (`clip` null), or once for each non-empty box of `clip`
// with the scissor set to it, in the bound framebuffer `height` pixels high (GL's origin is its
// bottom left). The scissor state is left as found.
void ForEachScissor(const std::vector<IntBox>* clip, int height, const std::function<void()>& draw);

}  // namespace spherecal
