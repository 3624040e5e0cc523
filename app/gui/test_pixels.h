// Test helpers: the bound framebuffer's pixels, and how many differ between two images.
#pragma once

#include <GL/gl.h>

#include <cstddef>
#include <vector>

namespace spherecal {
namespace testing_util {

// RGB pixels of the bound framebuffer's rectangle (GL's origin, bottom left; rows bottom up).
inline std::vector<unsigned char> ReadRgb(int x, int y, int w, int h) {
  std::vector<unsigned char> p(static_cast<size_t>(w) * static_cast<size_t>(h) * 3);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(x, y, w, h, GL_RGB, GL_UNSIGNED_BYTE, p.data());
  return p;
}

// Pixels whose RGB differ between two images of the same size.
inline size_t DifferentPixels(const std::vector<unsigned char>& a,
                              const std::vector<unsigned char>& b) {
  size_t n = 0;
  for (size_t i = 0; i + 2 < a.size() && i + 2 < b.size(); i += 3) {
    n += a[i] != b[i] || a[i + 1] != b[i + 1] || a[i + 2] != b[i + 2];
  }
  return n;
}

}  // namespace testing_util
}  // namespace spherecal
