#include "app/gui/imgui_draw.h"

#include <GL/gl.h>

#include <algorithm>
#include <cmath>

#include <imgui.h>

namespace spherecal {

void ClearWindowBackgrounds(const std::vector<PixelRect>& rects, const Rgb& color,
                            const ImDrawData& data) {
  const float sx = data.FramebufferScale.x, sy = data.FramebufferScale.y;
  const int fb_width = static_cast<int>(data.DisplaySize.x * sx);
  const int fb_height = static_cast<int>(data.DisplaySize.y * sy);
  if (rects.empty() || fb_width <= 0 || fb_height <= 0) return;
  GLint box[4];
  GLfloat clear[4];
  glGetIntegerv(GL_SCISSOR_BOX, box);
  glGetFloatv(GL_COLOR_CLEAR_VALUE, clear);
  const GLboolean scissor = glIsEnabled(GL_SCISSOR_TEST);
  glEnable(GL_SCISSOR_TEST);
  glClearColor(static_cast<float>(color[0]), static_cast<float>(color[1]),
               static_cast<float>(color[2]), 1.0f);
  // ImGui floors a window's position and size; pixel i (centre i + 0.5) is then inside
  // [a, b) when i >= a - 0.5 and i < b - 0.5 (with a framebuffer scale, a and b need not be
  // whole).
  auto first = [](float a) { return static_cast<int>(std::ceil(a - 0.5f)); };
  for (const PixelRect& r : rects) {
    const float x = std::floor(r.x) - data.DisplayPos.x, y = std::floor(r.y) - data.DisplayPos.y;
    const float w = std::floor(r.w), h = std::floor(r.h);
    const int x0 = std::max(0, first(x * sx)), x1 = std::min(fb_width, first((x + w) * sx));
    const int y0 = std::max(0, first(y * sy)), y1 = std::min(fb_height, first((y + h) * sy));
    if (x1 <= x0 || y1 <= y0) continue;
    glScissor(x0, fb_height - y1, x1 - x0, y1 - y0);  // GL's origin is the bottom left.
    glClear(GL_COLOR_BUFFER_BIT);
  }
  glScissor(box[0], box[1], box[2], box[3]);
  glClearColor(clear[0], clear[1], clear[2], clear[3]);
  if (!scissor) glDisable(GL_SCISSOR_TEST);
}

}  // namespace spherecal
