#include "app/gui_command.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <memory>
#include <vector>

#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkUnsignedCharArray.h>
#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "app/gui/gui_frame.h"
#include "app/gui/recent.h"
#include "app/offscreen_window.h"
#include "app/paths.h"
#include "app/report_command.h"
#include "app/window_present.h"
#include "core/error.h"
#include "core/session_io.h"

namespace spherecal {
namespace {

// Dear ImGui's context and renderer backend for one run, shut down however the run ends.
class ImGuiSession {
 public:
  ImGuiSession() {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
  }
  ~ImGuiSession() {
    if (glfw_) ImGui_ImplGlfw_Shutdown();
    if (gl_) ImGui_ImplOpenGL3_Shutdown();
    ImGui::DestroyContext();
  }
  void InitGl(const char* glsl) { gl_ = ImGui_ImplOpenGL3_Init(glsl); }
  void InitGlfw(GLFWwindow* w) { glfw_ = ImGui_ImplGlfw_InitForOpenGL(w, true); }
  ImGuiSession(const ImGuiSession&) = delete;
  ImGuiSession& operator=(const ImGuiSession&) = delete;

 private:
  bool gl_ = false, glfw_ = false;
};

constexpr const char* kGlslVersion = "#version 150";  // GL 3.2 core.
constexpr const char* kLayoutEnv = "SPHERECAL_GUI_LAYOUT_JSON";

std::string LayoutPath(const GuiCommandOptions& o) {
  if (!o.layout_json.empty()) return o.layout_json;
  const char* env = std::getenv(kLayoutEnv);
  return env != nullptr ? env : "";
}

// Applies --select and the calibration flags to the opened state (not saved: a screenshot is
// a view).
void ApplyStartOptions(const GuiCommandOptions& o, GuiApp* app) {
  AppState* state = app->state();
  if (state == nullptr) return;
  if (!o.calibration.Empty()) {
    state->Preview(ApplyCalibrationFlags(o.calibration, state->session(),
                                         CalibrationOptions(state->decisions())));
  }
  if (!o.select.empty()) {
    const int index = state->IndexOf(o.select);
    if (index < 0) throw InputError("--select: no sample '" + o.select + "' in the session");
    app->Select(index);  // Framed in 3D with its sensor frame, as N frames it in the window.
  }
}

struct FrameStats {
  std::vector<double> ms;
  std::string Summary() const {
    if (ms.empty()) return "no frames";
    std::vector<double> s = ms;
    std::sort(s.begin(), s.end());
    double sum = 0;
    for (double v : s) sum += v;
    return Format("%zu frames: mean %.1f ms, median %.1f ms, p95 %.1f ms, max %.1f ms", s.size(),
                  sum / s.size(), s[s.size() / 2], s[std::min(s.size() - 1, s.size() * 95 / 100)],
                  s.back());
  }
};

// ---- Headless: one frame through EGL, no X server. ----
int RunScreenshot(const GuiCommandOptions& o, const std::array<int, 2>& size, std::ostream& out) {
  if (o.session.empty()) throw InputError("--screenshot: a SESSION folder is required");
  CheckOutputPath(o.screenshot, o.session, "--screenshot");
  std::string error;
  auto offscreen = OffscreenWindow::Create(size[0], size[1], &error);
  if (!offscreen) throw std::runtime_error("cannot create the off-screen renderer: " + error);
  int status = kExitOk;
  ImGuiSession imgui;
  SetUpImGuiStyle();
  imgui.InitGl(kGlslVersion);
  {
    GuiAppOptions ao;
    ao.persist = false;
    ao.measured_frames = false;
    ao.read = o.read;
    ao.still_delay_s = 0.0;      // Its frames come back to back: the final 3D image on the second,
    ao.final_in_strips = false;  // whole.
    ao.layout_json = LayoutPath(o);
    ao.always_render = o.always_render;
    GuiApp app(offscreen->render_window(), ao);
    if (!app.Open(o.session)) {
      // Re-read to get the error as the exception the CLI maps to an exit code.
      ReadSession(o.session, o.read);
    }
    ApplyStartOptions(o, &app);
    app.set_help_visible(o.help);
    app.views().cloud().SetShown(o.cloud);
    app.state()->WaitForSolve();
    // Frames as the window draws them, until ImGui's tables and auto-sized windows settled (4)
    // and the views did: each frame renders at most one view, so the last frame shows VTK's
    // cached images, all final, unless --always-render.
    constexpr int kMinFrames = 4, kMaxFrames = 40;
    for (int frame = 0; frame < kMaxFrames; ++frame) {
      NewHeadlessImGuiFrame(size[0], size[1]);
      app.Frame(size[0], size[1]);
      ImGui::Render();
      if (!offscreen->MakeCurrentAndBind()) {
        throw std::runtime_error("cannot make the EGL context current");
      }
      app.RenderVtk();
      app.DrawImGui();
      const GuiViews& views = app.views();
      if (frame + 1 >= kMinFrames && views.last_work() == "blit" && views.settled()) break;
      if (o.always_render && frame + 1 >= kMinFrames) break;
    }
    GLint draw_fbo = 0;
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &draw_fbo);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, static_cast<GLuint>(draw_fbo));
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    vtkNew<vtkImageData> image;
    image->SetDimensions(size[0], size[1], 1);
    image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, size[0], size[1], GL_RGB, GL_UNSIGNED_BYTE, image->GetScalarPointer());
    vtkNew<vtkPNGWriter> writer;
    writer->SetInputData(image);
    writer->WriteToMemoryOn();
    writer->Write();
    vtkUnsignedCharArray* png = writer->GetResult();
    if (png == nullptr || png->GetNumberOfValues() == 0) {
      throw std::runtime_error("PNG encoding failed");
    }
    WriteFileAtomically(o.screenshot, std::string(reinterpret_cast<const char*>(png->GetPointer(0)),
                                                  static_cast<size_t>(png->GetNumberOfValues())));
    out << "wrote " << o.screenshot << " (" << size[0] << "x" << size[1] << ")\n";
  }
  return status;
}

// ---- The window. ----

// A framebuffer of the window's size that keeps its pixels from frame to frame (the window's
// own need not: after a swap its back buffer's content is undefined), so that a frame can
// redraw only what changed (GuiAppOptions::retained_frame) and then be copied to the window.
class RetainedFramebuffer {
 public:
  RetainedFramebuffer() = default;
  RetainedFramebuffer(const RetainedFramebuffer&) = delete;
  RetainedFramebuffer& operator=(const RetainedFramebuffer&) = delete;
  ~RetainedFramebuffer() { Release(); }
  // Binds it for drawing, (re)made at width x height; false when it was (re)made: its pixels
  // are undefined and the frame must be drawn whole.
  bool Bind(int width, int height) {
    bool kept = fbo_ != 0 && width == width_ && height == height_;
    if (!kept) {
      Release();
      glGenFramebuffers(1, &fbo_);
      glGenRenderbuffers(1, &color_);
      glBindRenderbuffer(GL_RENDERBUFFER, color_);
      glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, std::max(1, width), std::max(1, height));
      glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_);
      width_ = width;
      height_ = height;
    }
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    return kept;
  }
  // Copies it to the window's back buffer (which is left bound).
  void CopyToWindow() {
    const GLboolean scissor = glIsEnabled(GL_SCISSOR_TEST);
    glDisable(GL_SCISSOR_TEST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    glBlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT,
                      GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (scissor) glEnable(GL_SCISSOR_TEST);
  }

 private:
  void Release() {
    if (fbo_ != 0) glDeleteFramebuffers(1, &fbo_);
    if (color_ != 0) glDeleteRenderbuffers(1, &color_);
    fbo_ = color_ = 0;
  }
  GLuint fbo_ = 0, color_ = 0;
  int width_ = 0, height_ = 0;
};

void OnMakeCurrent(vtkObject*, unsigned long, void* client, void*) {
  glfwMakeContextCurrent(static_cast<GLFWwindow*>(client));
}
void OnIsCurrent(vtkObject*, unsigned long, void* client, void* call_data) {
  *static_cast<bool*>(call_data) = glfwGetCurrentContext() == static_cast<GLFWwindow*>(client);
}

int RunWindow(const GuiCommandOptions& o, const std::array<int, 2>& size, std::ostream& out,
              std::ostream& err) {
  glfwSetErrorCallback([](int, const char* description) {
    std::fprintf(stderr, "spherecal: glfw: %s\n", description);
  });
  if (!glfwInit()) {
    err << "spherecal: cannot open a window (no X display?); for a picture without one use "
           "--screenshot out.png\n";
    return kExitInternal;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 2);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  // No GLFW_OPENGL_FORWARD_COMPAT: VTK's wide lines would collapse to 1 px.
  GLFWwindow* win = glfwCreateWindow(size[0], size[1], "spherecal", nullptr, nullptr);
  if (win == nullptr) {
    glfwTerminate();
    err << "spherecal: cannot create a GL 3.2 core window\n";
    return kExitInternal;
  }
  glfwMakeContextCurrent(win);
  glfwSwapInterval(1);

  auto rw = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
  rw->SetOwnContext(false);
  rw->SetIsCurrent(true);
  rw->SetReadyForRendering(true);
  rw->SetFrameBlitModeToBlitToCurrent();
  rw->SetMultiSamples(0);
  rw->SetSize(size[0], size[1]);
  vtkNew<vtkCallbackCommand> make_current;
  make_current->SetCallback(OnMakeCurrent);
  make_current->SetClientData(win);
  rw->AddObserver(vtkCommand::WindowMakeCurrentEvent, make_current);
  vtkNew<vtkCallbackCommand> is_current;
  is_current->SetCallback(OnIsCurrent);
  is_current->SetClientData(win);
  rw->AddObserver(vtkCommand::WindowIsCurrentEvent, is_current);

  // Key presses, queued for the frame (installed before ImGui's backend, which chains to it).
  struct KeyEvent {
    int key, mods;
  };
  struct WindowEvents {
    std::vector<KeyEvent> keys;
    bool exposed = true;  // The window's pixels need drawing again (shown, uncovered).
  } events;
  std::vector<KeyEvent>& keys = events.keys;
  glfwSetWindowUserPointer(win, &events);
  glfwSetKeyCallback(win, [](GLFWwindow* w, int key, int, int action, int mods) {
    if (action == GLFW_RELEASE) return;
    static_cast<WindowEvents*>(glfwGetWindowUserPointer(w))->keys.push_back({key, mods});
  });
  glfwSetWindowRefreshCallback(win, [](GLFWwindow* w) {
    static_cast<WindowEvents*>(glfwGetWindowUserPointer(w))->exposed = true;
  });
  FrameStats stats;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> frame_log(nullptr, &std::fclose);
  if (!o.frame_log.empty()) {
    frame_log.reset(std::fopen(o.frame_log.c_str(), "a"));
    if (!frame_log) throw InputError("--frame-log: cannot open " + o.frame_log);
    std::setvbuf(frame_log.get(), nullptr, _IOLBF, 0);  // Each line as it happens.
  }
  {
    ImGuiSession imgui;
    SetUpImGuiStyle();
    imgui.InitGlfw(win);
    imgui.InitGl(kGlslVersion);
    GuiAppOptions ao;
    ao.persist = true;
    ao.layout_json = LayoutPath(o);
    ao.recent_file = RecentFilePath().string();
    ao.window_context.release = [] { glfwMakeContextCurrent(nullptr); };
    ao.window_context.restore = [win] { glfwMakeContextCurrent(win); };
    ao.always_render = o.always_render;
    ao.read = o.read;
    ao.retained_frame = true;  // Into `frame` below, which keeps its pixels.
    GuiApp app(rw, ao);
    if (!o.session.empty() && app.Open(o.session)) {
      ApplyStartOptions(o, &app);
      if (app.state()) {
        glfwSetWindowTitle(win, ("spherecal — " + app.state()->session().folder.string()).c_str());
      }
    }
    app.set_help_visible(o.help);
    app.views().cloud().SetShown(o.cloud);
    int frames = 0;
    auto last = std::chrono::steady_clock::now();
    // The frame is drawn straight into the back buffer and shown by copying what changed,
    // or, without GLX_MESA_copy_sub_buffer, into `frame`, copied whole and swapped.
    const std::unique_ptr<SubBufferPresenter> present = SubBufferPresenter::Create(win);
    RetainedFramebuffer frame;
    int drawn_width = 0, drawn_height = 0;
    double wait_s = 0.0;  // The last frame did nothing: wait for input up to this long.
    while (!glfwWindowShouldClose(win) && !app.quit_requested()) {
      if (wait_s > 0.0) {
        // Nothing to show: wait for input, or for what the frames poll (a solve finishing,
        // the still delay before the final 3D image). Not counted as frame time.
        glfwWaitEventsTimeout(wait_s);
        last = std::chrono::steady_clock::now();
      } else {
        glfwPollEvents();
      }
      for (const KeyEvent& k : keys) {
        app.QueueKey(k.key, (k.mods & GLFW_MOD_CONTROL) != 0, (k.mods & GLFW_MOD_SHIFT) != 0);
      }
      keys.clear();
      if (glfwGetWindowAttrib(win, GLFW_ICONIFIED)) {
        glfwWaitEventsTimeout(0.1);
        continue;
      }
      int fw = 0, fh = 0;
      glfwGetFramebufferSize(win, &fw, &fh);
      ImGui_ImplOpenGL3_NewFrame();
      ImGui_ImplGlfw_NewFrame();
      ImGui::NewFrame();
      using Clock = std::chrono::steady_clock;
      const auto t_ui = Clock::now();
      app.Frame(fw, fh);
      ImGui::Render();
      const auto t_vtk = Clock::now();
      if (present) {
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        // A resized back buffer has lost its pixels.
        if (fw != drawn_width || fh != drawn_height || events.exposed) app.InvalidateFrame();
      } else if (!frame.Bind(fw, fh) || events.exposed) {
        app.InvalidateFrame();
      }
      drawn_width = fw;
      drawn_height = fh;
      events.exposed = false;
      glViewport(0, 0, fw, fh);
      rw->SetSize(fw, fh);
      app.RenderVtk();
      const auto t_imgui = Clock::now();
      app.DrawImGui();
      const auto t_swap = Clock::now();
      // A frame that changed nothing on screen is not shown; one that rendered nothing either
      // (the window shows it already) is not a frame: wait, 1/60 s at most, or 5 ms while a
      // view waits for its next render (the still delay, a final image's strips).
      const bool shown = !app.damage().empty();
      const bool rendered = app.state() != nullptr && app.views().last_work() != "blit";
      wait_s = 0.0;
      if (!shown && !rendered) {
        wait_s = app.state() == nullptr || app.views().settled() ? 1.0 / 60.0 : 0.005;
        if (o.frames > 0 && ++frames >= o.frames) break;
        continue;
      }
      if (shown && present) {
        for (const IntBox& b : app.damage()) present->Copy(b.x0, b.y0, b.x1, b.y1, fh);
      } else if (shown) {
        frame.CopyToWindow();
        glfwSwapBuffers(win);
      }
      const auto now = Clock::now();
      // The frame's time: since the last frame shown, or since waiting for input ended.
      const double ms = std::chrono::duration<double, std::milli>(now - last).count();
      app.ReportFrameTime(ms);
      if (frames > 2) {
        stats.ms.push_back(ms);
        if (frame_log) {
          auto span = [](Clock::time_point a, Clock::time_point b) {
            return std::chrono::duration<double, std::milli>(b - a).count();
          };
          // The frame, what VTK did, then the time of: the UI step (panels, GuiViews::Update),
          // VTK's calls, ImGui's draw calls, the swap (which waits for the GL work queued);
          // then the thousands of pixels redrawn and in how many boxes.
          long damaged = 0;
          for (const IntBox& b : app.damage()) damaged += b.area();
          std::fprintf(frame_log.get(), "%.2f %s %.2f %.2f %.2f %.2f %.0f %zu\n", ms,
                       app.state() ? app.views().last_work().c_str() : "none", span(t_ui, t_vtk),
                       span(t_vtk, t_imgui), span(t_imgui, t_swap), span(t_swap, now),
                       static_cast<double>(damaged) / 1000.0, app.damage().size());
        }
      }
      last = now;
      ++frames;
      if (o.frames > 0 && frames >= o.frames) break;
    }
    glfwMakeContextCurrent(win);
  }
  rw->Finalize();
  rw = nullptr;
  glfwDestroyWindow(win);
  glfwTerminate();
  out << "frame times: " << stats.Summary() << "\n";
  return kExitOk;
}

}  // namespace

void AddGuiOptions(CLI::App* gui, GuiCommandOptions* o) {
  gui->add_option("SESSION", o->session, "Session folder (default: choose in the window)");
  gui->add_option("--screenshot", o->screenshot,
                  "Render one frame without a display (EGL) to this PNG and exit");
  gui->add_option("--size", o->size, "Window or screenshot size WxH")->capture_default_str();
  gui->add_option("--select", o->select, "Select this sample id at start");
  // As calibrate's, for --screenshot (the window's own decisions are made in its panels).
  AddCalibrationOptions(gui, &o->calibration);
  gui->add_option(
      "--layout-json", o->layout_json,
      std::string("Test mode: write widget rectangles to this file (or set ") + kLayoutEnv + ")");
  gui->add_flag("--always-render", o->always_render,
                "Test mode: render the VTK views every frame instead of reusing the last image");
  gui->add_option("--frames", o->frames, "Quit after this many frames (0: until closed)");
  gui->add_option("--frame-log", o->frame_log,
                  "Measuring: append each frame's time (ms), what VTK did and the times of its UI "
                  "step, VTK, ImGui's draw and the swap, the pixels redrawn (thousands) and their "
                  "boxes to this file");
  gui->add_flag("--help-overlay", o->help, "Start with the F1 help overlay shown");
  gui->add_flag("--cloud", o->cloud,
                "Start with the base-frame cloud shown in the 3D view (the C key toggles it)");
}

int RunGuiCommand(const GuiCommandOptions& o, std::ostream& out, std::ostream& err) {
  const std::array<int, 2> size = ParseReportSize(o.size);
  CheckCalibrationFlags(o.calibration);  // Fails early on a bad spec.
  if (o.calibration.max_iterations != 0) {
    throw InputError("--max-iterations: not for the window (its solves use the method's own)");
  }
  KeepFreedMemoryForFrames();
  if (!o.screenshot.empty()) return RunScreenshot(o, size, out);
  if (!o.calibration.Empty()) {
    throw InputError(
        "--window and the other calibration flags are for --screenshot; in the window, use the "
        "Solve panel and the r/R sliders (the decisions are saved in review.json)");
  }
  return RunWindow(o, size, out, err);
}

}  // namespace spherecal
