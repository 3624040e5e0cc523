#include "app/egl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstring>
#include <map>
#include <mutex>
#include <vector>

namespace spherecal {
namespace {

// eglGetPlatformDisplayEXT returns the same EGLDisplay for the same (platform, device), and one
// eglTerminate ends it for everybody. Count the users so that destroying one context does not
// pull the display from under another.
std::mutex display_mutex;
std::map<EGLDisplay, int>& DisplayUsers() {
  static std::map<EGLDisplay, int> users;
  return users;
}

bool AcquireDisplay(EGLDisplay display) {
  std::lock_guard<std::mutex> lock(display_mutex);
  EGLint major = 0, minor = 0;
  if (eglInitialize(display, &major, &minor) != EGL_TRUE) return false;
  ++DisplayUsers()[display];
  return true;
}

void ReleaseDisplay(EGLDisplay display) {
  std::lock_guard<std::mutex> lock(display_mutex);
  auto it = DisplayUsers().find(display);
  if (it == DisplayUsers().end() || --it->second > 0) return;
  DisplayUsers().erase(it);
  eglTerminate(display);
}

bool HasExtension(const char* extensions, const char* name) {
  if (extensions == nullptr) return false;
  const size_t n = std::strlen(name);
  for (const char* p = extensions; (p = std::strstr(p, name)) != nullptr; p += n) {
    const bool starts = p == extensions || p[-1] == ' ';
    const bool ends = p[n] == '\0' || p[n] == ' ';
    if (starts && ends) return true;
  }
  return false;
}

std::string EglErrorName(EGLint code) {
  switch (code) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE:
      return "EGL_BAD_SURFACE";
    default:
      return "EGL error " + std::to_string(code);
  }
}

struct Created {
  EGLContext context = EGL_NO_CONTEXT;
  EGLSurface surface = EGL_NO_SURFACE;
};

// Creates a desktop GL 3.2 core context on an initialised display and makes it current.
// Not forward-compatible: VTK's wide lines need glLineWidth > 1 to stay legal.
bool CreateOnDisplay(EGLDisplay display, Created* out, std::string* error) {
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) {
    *error = "eglBindAPI(EGL_OPENGL_API) failed: " + EglErrorName(eglGetError());
    return false;
  }
  const bool surfaceless =
      HasExtension(eglQueryString(display, EGL_EXTENSIONS), "EGL_KHR_surfaceless_context");
  const EGLint config_attribs[] = {EGL_SURFACE_TYPE,
                                   surfaceless ? 0 : EGL_PBUFFER_BIT,
                                   EGL_RENDERABLE_TYPE,
                                   EGL_OPENGL_BIT,
                                   EGL_RED_SIZE,
                                   8,
                                   EGL_GREEN_SIZE,
                                   8,
                                   EGL_BLUE_SIZE,
                                   8,
                                   EGL_ALPHA_SIZE,
                                   8,
                                   EGL_DEPTH_SIZE,
                                   24,
                                   EGL_NONE};
  EGLConfig config = nullptr;
  EGLint num_configs = 0;
  if (eglChooseConfig(display, config_attribs, &config, 1, &num_configs) != EGL_TRUE ||
      num_configs < 1) {
    *error = "no RGBA8/depth24 desktop-GL EGL config";
    return false;
  }
  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                    3,
                                    EGL_CONTEXT_MINOR_VERSION,
                                    2,
                                    EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                    EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                    EGL_NONE};
  out->context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attribs);
  if (out->context == EGL_NO_CONTEXT) {
    *error = "eglCreateContext(GL 3.2 core) failed: " + EglErrorName(eglGetError());
    return false;
  }
  if (!surfaceless) {
    const EGLint pbuffer_attribs[] = {EGL_WIDTH, 16, EGL_HEIGHT, 16, EGL_NONE};
    out->surface = eglCreatePbufferSurface(display, config, pbuffer_attribs);
    if (out->surface == EGL_NO_SURFACE) {
      *error = "eglCreatePbufferSurface failed: " + EglErrorName(eglGetError());
      eglDestroyContext(display, out->context);
      return false;
    }
  }
  if (eglMakeCurrent(display, out->surface, out->surface, out->context) != EGL_TRUE) {
    *error = "eglMakeCurrent failed: " + EglErrorName(eglGetError());
    if (out->surface != EGL_NO_SURFACE) eglDestroySurface(display, out->surface);
    eglDestroyContext(display, out->context);
    return false;
  }
  return true;
}

}  // namespace

std::unique_ptr<EglContext> EglContext::Create(std::string* error, Platform platform) {
  std::string scratch;
  if (error == nullptr) error = &scratch;
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!HasExtension(client, "EGL_EXT_platform_base")) {
    *error = "EGL: no EGL_EXT_platform_base (is libEGL/Mesa installed?)";
    return nullptr;
  }
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (get_platform_display == nullptr) {
    *error = "EGL: eglGetPlatformDisplayEXT missing";
    return nullptr;
  }

  // Candidate displays in order of preference, each with the name of its platform.
  struct Candidate {
    EGLDisplay display;
    const char* name;
  };
  std::vector<Candidate> hardware, software;
  if ((platform == Platform::kAuto || platform == Platform::kDevice) &&
      HasExtension(client, "EGL_EXT_platform_device") &&
      (HasExtension(client, "EGL_EXT_device_enumeration") ||
       HasExtension(client, "EGL_EXT_device_base"))) {
    auto query_devices =
        reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    auto query_device_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
        eglGetProcAddress("eglQueryDeviceStringEXT"));
    EGLint count = 0;
    if (query_devices != nullptr && query_devices(0, nullptr, &count) == EGL_TRUE && count > 0) {
      std::vector<EGLDeviceEXT> devices(count);
      query_devices(count, devices.data(), &count);
      for (EGLint i = 0; i < count; ++i) {
        const char* device_ext =
            query_device_string ? query_device_string(devices[i], EGL_EXTENSIONS) : nullptr;
        EGLDisplay d = get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
        if (d == EGL_NO_DISPLAY) continue;
        (HasExtension(device_ext, "EGL_MESA_device_software") ? software : hardware)
            .push_back({d, "device"});
      }
    }
  }
  std::vector<Candidate> candidates = hardware;
  if ((platform == Platform::kAuto || platform == Platform::kSurfaceless) &&
      HasExtension(client, "EGL_MESA_platform_surfaceless")) {
    EGLDisplay d =
        get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (d != EGL_NO_DISPLAY) candidates.push_back({d, "surfaceless"});
  }
  candidates.insert(candidates.end(), software.begin(), software.end());
  if (candidates.empty()) {
    *error = platform == Platform::kSurfaceless ? "EGL: no Mesa surfaceless platform"
             : platform == Platform::kDevice    ? "EGL: no EGL devices"
                                                : "EGL: no surfaceless platform and no devices";
    return nullptr;
  }

  std::string reasons;
  for (const Candidate& c : candidates) {
    std::string reason;
    if (!AcquireDisplay(c.display)) {
      reason = std::string("eglInitialize failed: ") + EglErrorName(eglGetError());
    } else {
      Created created;
      if (CreateOnDisplay(c.display, &created, &reason)) {
        std::unique_ptr<EglContext> result(new EglContext());
        result->display_ = c.display;
        result->context_ = created.context;
        result->surface_ = created.surface;
        result->platform_name_ = c.name;
        return result;
      }
      ReleaseDisplay(c.display);
    }
    reasons += (reasons.empty() ? "" : "; ") + std::string(c.name) + ": " + reason;
  }
  *error = "EGL: " + reasons;
  return nullptr;
}

EglContext::~EglContext() {
  if (display_ == nullptr) return;
  if (eglGetCurrentContext() == context_) {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
  eglDestroyContext(display_, context_);
  if (surface_ != EGL_NO_SURFACE) eglDestroySurface(display_, surface_);
  ReleaseDisplay(display_);
}

bool EglContext::MakeCurrent() {
  if (IsCurrent()) return true;
  return eglBindAPI(EGL_OPENGL_API) == EGL_TRUE &&
         eglMakeCurrent(display_, surface_, surface_, context_) == EGL_TRUE;
}

bool EglContext::IsCurrent() const { return eglGetCurrentContext() == context_; }

}  // namespace spherecal
