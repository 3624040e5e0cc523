// A VTK render window with no window: an EGL context, an FBO of WxH pixels and a
// vtkGenericOpenGLRenderWindow drawing into it. Works with DISPLAY unset. Callers (views/) add
// their vtkRenderers to render_window(); this class only owns the window.
//
//   std::string error;
//   auto window = OffscreenWindow::Create(1600, 1000, &error);
//   window->render_window()->AddRenderer(renderer);
//   if (!window->Screenshot("out.png", &error)) ...
//
// The executable must contain app/glew_shim.cc, or translucency and wide lines are wrong.
#pragma once

#include <memory>
#include <string>

#include <vtkSmartPointer.h>

#include "app/egl_context.h"

class vtkGenericOpenGLRenderWindow;
class vtkRenderWindow;

namespace spherecal {

class OffscreenWindow {
 public:
  // Creates the context (see EglContext::Create) and a window of width x height pixels.
  // nullptr and a one-line reason in *error on failure.
  static std::unique_ptr<OffscreenWindow> Create(
      int width, int height, std::string* error,
      EglContext::Platform platform = EglContext::Platform::kAuto);
  ~OffscreenWindow();

  OffscreenWindow(const OffscreenWindow&) = delete;
  OffscreenWindow& operator=(const OffscreenWindow&) = delete;

  vtkRenderWindow* render_window();
  int width() const { return width_; }
  int height() const { return height_; }
  const EglContext& context() const { return *context_; }

  // Makes the context current and renders every renderer into the FBO. False if the context
  // could not be made current.
  bool Render();
  // Makes the context current and binds the FBO for drawing (for callers that render through
  // the render window themselves). False if the context could not be made current.
  bool MakeCurrentAndBind();

  // Renders, reads the RGB pixels and writes them as a PNG of exactly width x height to a
  // temporary file beside png_path, then renames it over png_path: either the whole new image
  // is there or the old file is untouched. False and a one-line reason in *error on failure.
  bool Screenshot(const std::string& png_path, std::string* error);
  // Renders and encodes the PNG into *png_bytes without writing a file (for an OutputSet that
  // commits several images together). False and a one-line reason in *error on failure.
  bool RenderPng(std::string* png_bytes, std::string* error);

 private:
  OffscreenWindow() = default;

  std::unique_ptr<EglContext> context_;
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window_;
  unsigned int fbo_ = 0;
  unsigned int color_rb_ = 0;
  unsigned int depth_rb_ = 0;
  int width_ = 0;
  int height_ = 0;
};

}  // namespace spherecal
