// An off-screen desktop OpenGL 3.2 core context created with EGL: no window, no X server, no
// environment variables. Mesa's surfaceless platform on CPU machines (llvmpipe), the EGL device
// platform on machines with a GPU (e.g. NVIDIA). The context has no default framebuffer; render
// into an FBO (OffscreenWindow does).
#pragma once

#include <memory>
#include <string>

namespace spherecal {

class EglContext {
 public:
  enum class Platform {
    kAuto,         // A hardware EGL device if there is one, else surfaceless, else any device.
    kSurfaceless,  // EGL_PLATFORM_SURFACELESS_MESA.
    kDevice,       // EGL_PLATFORM_DEVICE_EXT on the first device that works.
  };

  // Creates the context and makes it current on the calling thread. Returns nullptr and a
  // one-line reason in *error on failure.
  static std::unique_ptr<EglContext> Create(std::string* error,
                                            Platform platform = Platform::kAuto);
  ~EglContext();

  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  // Makes this context current on the calling thread. False if EGL refuses.
  bool MakeCurrent();
  bool IsCurrent() const;

  // "surfaceless" or "device"; what Create ended up using.
  const std::string& platform_name() const { return platform_name_; }

 private:
  EglContext() = default;

  // EGL handles, kept as void* so this header does not drag in EGL/egl.h.
  void* display_ = nullptr;
  void* context_ = nullptr;
  void* surface_ = nullptr;  // A tiny pbuffer, only if EGL_KHR_surfaceless_context is missing.
  std::string platform_name_;
};

}  // namespace spherecal
