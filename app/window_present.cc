#include "app/window_present.h"

#include <algorithm>
#include <cstring>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#define GLFW_EXPOSE_NATIVE_X11
#define GLFW_EXPOSE_NATIVE_GLX
#include <GLFW/glfw3native.h>

namespace spherecal {

std::unique_ptr<SubBufferPresenter> SubBufferPresenter::Create(GLFWwindow* window) {
#if GLFW_VERSION_MAJOR > 3 || (GLFW_VERSION_MAJOR == 3 && GLFW_VERSION_MINOR >= 4)
  if (glfwGetPlatform() != GLFW_PLATFORM_X11) return nullptr;
#endif
  Display* display = glfwGetX11Display();
  const GLXWindow drawable = glfwGetGLXWindow(window);
  if (display == nullptr || drawable == 0) return nullptr;
  // Through GLX's own lookup: libGLX need not be linked (GLVND's libOpenGL is).
  using QueryFn = const char* (*)(Display*, int);
  auto query = reinterpret_cast<QueryFn>(glfwGetProcAddress("glXQueryExtensionsString"));
  auto copy = reinterpret_cast<CopyFn>(glfwGetProcAddress("glXCopySubBufferMESA"));
  if (query == nullptr || copy == nullptr) return nullptr;
  const char* extensions = query(display, DefaultScreen(display));
  if (extensions == nullptr || std::strstr(extensions, "GLX_MESA_copy_sub_buffer") == nullptr) {
    return nullptr;
  }
  return std::unique_ptr<SubBufferPresenter>(
      new SubBufferPresenter(display, static_cast<unsigned long>(drawable), copy));
}

void SubBufferPresenter::Copy(int x0, int y0, int x1, int y1, int height) const {
  // Within the drawable (outside it the server answers BadValue, which ends the process).
  x0 = std::max(x0, 0);
  y0 = std::max(y0, 0);
  y1 = std::min(y1, height);
  if (x1 <= x0 || y1 <= y0) return;
  copy_(display_, drawable_, x0, height - y1, x1 - x0, y1 - y0);  // GLX: origin bottom left.
}

}  // namespace spherecal
