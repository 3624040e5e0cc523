#include "app/offscreen_window.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include "core/error.h"
#include "core/file_output.h"

namespace spherecal {
namespace {

// vtkGenericOpenGLRenderWindow asks its owner to make the context current and whether it is.
void OnMakeCurrent(vtkObject*, unsigned long, void* client_data, void*) {
  static_cast<EglContext*>(client_data)->MakeCurrent();
}

void OnIsCurrent(vtkObject*, unsigned long, void* client_data, void* call_data) {
  *static_cast<bool*>(call_data) = static_cast<EglContext*>(client_data)->IsCurrent();
}

}  // namespace

std::unique_ptr<OffscreenWindow> OffscreenWindow::Create(int width, int height, std::string* error,
                                                         EglContext::Platform platform) {
  std::string scratch;
  if (error == nullptr) error = &scratch;
  if (width <= 0 || height <= 0) {
    *error = "offscreen window size must be positive, got " + std::to_string(width) + "x" +
             std::to_string(height);
    return nullptr;
  }
  std::unique_ptr<EglContext> context = EglContext::Create(error, platform);
  if (!context) return nullptr;

  std::unique_ptr<OffscreenWindow> w(new OffscreenWindow());
  w->context_ = std::move(context);
  w->width_ = width;
  w->height_ = height;

  // The EGL context has no default framebuffer (EGL_NO_SURFACE): give VTK a WxH FBO to be
  // "the window". VTK renders into its own framebuffers and blits the result into the
  // framebuffer bound when the frame ends, i.e. this one.
  glGenFramebuffers(1, &w->fbo_);
  glGenRenderbuffers(1, &w->color_rb_);
  glGenRenderbuffers(1, &w->depth_rb_);
  glBindRenderbuffer(GL_RENDERBUFFER, w->color_rb_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  glBindRenderbuffer(GL_RENDERBUFFER, w->depth_rb_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, width, height);
  glBindRenderbuffer(GL_RENDERBUFFER, 0);
  glBindFramebuffer(GL_FRAMEBUFFER, w->fbo_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, w->color_rb_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                            w->depth_rb_);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    *error = "offscreen FBO " + std::to_string(width) + "x" + std::to_string(height) +
             " incomplete (glCheckFramebufferStatus " + std::to_string(status) + ")";
    return nullptr;  // The destructor frees what was made.
  }

  vtkNew<vtkGenericOpenGLRenderWindow> window;
  window->SetOwnContext(false);  // EGL owns it; VTK must not try to create or destroy one.
  window->SetIsCurrent(true);
  window->SetReadyForRendering(true);
  window->SetFrameBlitModeToBlitToCurrent();
  window->SetMultiSamples(0);  // MSAA together with depth peeling loses translucent geometry.
  window->SetSize(width, height);
  vtkNew<vtkCallbackCommand> make_current;
  make_current->SetCallback(OnMakeCurrent);
  make_current->SetClientData(w->context_.get());
  window->AddObserver(vtkCommand::WindowMakeCurrentEvent, make_current);
  vtkNew<vtkCallbackCommand> is_current;
  is_current->SetCallback(OnIsCurrent);
  is_current->SetClientData(w->context_.get());
  window->AddObserver(vtkCommand::WindowIsCurrentEvent, is_current);
  w->window_ = window;
  return w;
}

OffscreenWindow::~OffscreenWindow() {
  if (!context_ || !context_->MakeCurrent()) return;
  if (window_) {
    // Free VTK's GL objects while their context still exists. Renderers a caller still holds
    // stay valid and rebuild their resources if added to another window.
    window_->Finalize();
    window_ = nullptr;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (fbo_ != 0) glDeleteFramebuffers(1, &fbo_);
  if (color_rb_ != 0) glDeleteRenderbuffers(1, &color_rb_);
  if (depth_rb_ != 0) glDeleteRenderbuffers(1, &depth_rb_);
}

vtkRenderWindow* OffscreenWindow::render_window() { return window_; }

bool OffscreenWindow::MakeCurrentAndBind() {
  if (!context_->MakeCurrent()) return false;
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  return true;
}

bool OffscreenWindow::Render() {
  if (!MakeCurrentAndBind()) return false;
  window_->Render();
  return true;
}

bool OffscreenWindow::RenderPng(std::string* png_bytes, std::string* error) {
  std::string scratch;
  if (error == nullptr) error = &scratch;
  if (!Render()) {
    *error = "cannot make the EGL context current";
    return false;
  }
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window_);
  grab->SetInputBufferTypeToRGB();  // RGBA would carry the background's alpha: washed out.
  grab->ReadFrontBufferOff();
  grab->ShouldRerenderOff();  // Just rendered.
  grab->Update();

  vtkNew<vtkPNGWriter> writer;
  writer->SetInputConnection(grab->GetOutputPort());
  writer->WriteToMemoryOn();
  writer->Write();
  vtkUnsignedCharArray* png = writer->GetResult();
  if (png == nullptr || png->GetNumberOfValues() == 0) {
    *error = "PNG encoding failed";
    return false;
  }
  png_bytes->assign(reinterpret_cast<const char*>(png->GetPointer(0)),
                    static_cast<size_t>(png->GetNumberOfValues()));
  return true;
}

bool OffscreenWindow::Screenshot(const std::string& png_path, std::string* error) {
  std::string scratch;
  if (error == nullptr) error = &scratch;
  std::string png;
  if (!RenderPng(&png, error)) {
    *error += " for " + png_path;
    return false;
  }
  try {
    WriteFileAtomically(png_path, png);
  } catch (const InputError& e) {
    *error = e.what();
    return false;
  }
  return true;
}

}  // namespace spherecal
