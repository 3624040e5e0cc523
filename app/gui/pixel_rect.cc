#include "app/gui/pixel_rect.h"

#include <GL/gl.h>

#include <cmath>

namespace spherecal {
namespace {
int Round(float v) { return static_cast<int>(std::lround(v)); }
}  // namespace

GlRect ToGl(const PixelRect& p, int window_height) {
  GlRect r;
  r.x = Round(p.x);
  r.w = std::max(0, Round(p.x + p.w) - r.x);
  const int top = Round(p.y), bottom = Round(p.y + p.h);
  r.h = std::max(0, bottom - top);
  r.y = window_height - bottom;
  return r;
}

IntBox BoxOf(const GlRect& r, int window_height) {
  return {r.x, window_height - r.y - r.h, r.x + r.w, window_height - r.y};
}

IntBox BoxOf(const PixelRect& p) {
  IntBox r;
  r.x0 = Round(p.x);
  r.y0 = Round(p.y);
  r.x1 = std::max(r.x0, Round(p.x + p.w));
  r.y1 = std::max(r.y0, Round(p.y + p.h));
  return r;
}

void ForEachScissor(const std::vector<IntBox>* clip, int height,
                    const std::function<void()>& draw) {
  const GLboolean scissor = glIsEnabled(GL_SCISSOR_TEST);
  GLint box[4];
  glGetIntegerv(GL_SCISSOR_BOX, box);
  if (clip == nullptr) {
    glDisable(GL_SCISSOR_TEST);
    draw();
  } else {
    glEnable(GL_SCISSOR_TEST);
    for (const IntBox& b : *clip) {
      if (b.empty()) continue;
      glScissor(b.x0, height - b.y1, b.width(), b.height());
      draw();
    }
  }
  glScissor(box[0], box[1], box[2], box[3]);
  if (scissor) {
    glEnable(GL_SCISSOR_TEST);
  } else {
    glDisable(GL_SCISSOR_TEST);
  }
}

}  // namespace spherecal
