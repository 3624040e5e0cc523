// The executable's own glewInit, for rendering with VTK into a context made with EGL.
//
// Why: Debian's VTK 9.1 is built against Debian's GLX-only GLEW. When VTK sets up a context it
// calls glewInit(), which loads every GL entry point (this works with an EGL context too, glvnd
// dispatches them) and then tries to load the GLX extensions. With no X display that last step
// fails with GLEW_ERROR_NO_GLX_DISPLAY ("Unknown error"), and VTK returns early from its context
// set-up without initialising its GL state cache (vtkOpenGLState). Nothing crashes, but
// translucent geometry is composited in the wrong order and wide lines come out wrong. Hiding the
// message does not fix the picture; this does. GLX is never used by us, so reporting success
// for that one error is truthful for everything VTK needs.
//
// How: a symbol defined in the executable takes precedence over the same symbol in the shared
// libraries it loads, so libvtkRenderingOpenGL2's call to glewInit lands here, and
// dlsym(RTLD_NEXT) finds the real one in libGLEW. This only works from the executable itself:
// in a static library nothing would reference this object file and the linker would drop it,
// so the file is listed in the sources of each executable that renders, and app/CMakeLists.txt
// exports the symbol (--export-dynamic-symbol) so the dynamic linker can bind VTK to it.
// With an X display (the GLFW window) the real glewInit succeeds and this is a pass-through.
#include <GL/glew.h>
#include <dlfcn.h>

#include <cstdio>

extern "C" GLenum glewInit(void) {
  using GlewInitFn = GLenum (*)(void);
  static GlewInitFn real = reinterpret_cast<GlewInitFn>(dlsym(RTLD_NEXT, "glewInit"));
  if (real == nullptr) {
    std::fprintf(stderr, "spherecal: glew_shim: the real glewInit was not found\n");
    return GLEW_ERROR_NO_GL_VERSION;
  }
  const GLenum result = real();
  return result == GLEW_ERROR_NO_GLX_DISPLAY ? static_cast<GLenum>(GLEW_OK) : result;
}
