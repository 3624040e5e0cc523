// Showing the window's frame by copying the rectangles that changed from its back buffer to the
// window (GLX_MESA_copy_sub_buffer), instead of a swap. The back buffer is then never swapped,
// so it keeps its pixels from one frame to the next and a frame draws straight into it only
// what changed (GuiAppOptions::retained_frame). Without the extension the window draws into a
// framebuffer of its own, copies it whole to the back buffer and swaps: with llvmpipe that copy
// alone costs ~5 ms a frame at 1600x1000.
#pragma once

#include <memory>

struct GLFWwindow;

namespace spherecal {

class SubBufferPresenter {
 public:
  // Null when the window is not a GLX window or its GLX lacks glXCopySubBufferMESA.
  static std::unique_ptr<SubBufferPresenter> Create(GLFWwindow* window);
  // Copies the rectangle [x0, x1) x [y0, y1) (pixels, origin top left) of the back buffer of a
  // framebuffer `height` pixels high to the window; the GL work queued before it is done first.
  void Copy(int x0, int y0, int x1, int y1, int height) const;

 private:
  using CopyFn = void (*)(void* display, unsigned long drawable, int x, int y, int w, int h);
  SubBufferPresenter(void* display, unsigned long drawable, CopyFn copy)
      : display_(display), drawable_(drawable), copy_(copy) {}
  void* display_;
  unsigned long drawable_;
  CopyFn copy_;
};

}  // namespace spherecal
