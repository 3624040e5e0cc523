// One frame of the window, shared by the GLFW window and the headless screenshot (the same
// steps in the same order; only the platform around them differs):
//
//   platform new frame (GLFW or io.DisplaySize/DeltaTime by hand), ImGui::NewFrame()
//   app.Frame(width, height)   panels, shortcuts, mouse to the views, views updated
//   ImGui::Render()
//   bind the target framebuffer; app.RenderVtk(); app.DrawImGui()
//   swap / read pixels
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "app/gui/app_state.h"
#include "app/gui/compositor.h"
#include "app/gui/export.h"
#include "app/gui/gui_views.h"
#include "app/gui/imgui_draw.h"
#include "app/gui/layout.h"
#include "app/gui/panels.h"

class vtkRenderWindow;

namespace spherecal {

struct GuiAppOptions {
  bool persist = true;             // Save decisions to review.json (false: screenshots).
  std::string layout_json;         // Test mode: write widget rectangles here.
  std::string recent_file;         // recent.json; empty: none kept.
  std::string export_folder;       // Initial export folder.
  GlContextSwitch window_context;  // Releases / restores the window's GL context.
  bool measured_frames = true;     // Frame times are real (false: a headless frame).
  bool always_render = false;      // Render VTK every frame (test mode; default: only
                                   // when the views changed, else the last image).
  // How long the 3D view must stay unchanged before its final image replaces the draft, s
  // (GuiViews::SetStillDelay). Default 0.15; headless frames use 0.
  double still_delay_s = 0.15;
  // The 3D view's final image in strips, one a frame (GuiViews::SetFinalInStrips). Default
  // true; headless frames render it whole.
  bool final_in_strips = true;
  SessionReadOptions read;  // Read limits for every session opened. Defaults of the struct.
  // The framebuffer drawn into keeps its pixels from one frame to the next (the window's own
  // framebuffer, the off-screen one): each frame redraws only the boxes where the views'
  // images or ImGui's drawing changed (ImGuiDamage), and nothing when nothing did. Default
  // false: every frame drawn whole.
  bool retained_frame = false;
};

// Makes glibc's malloc keep the memory a frame frees for the next frame (call once, before the
// first frame; it is process-wide). By default glibc gives the top of the heap back to the
// system once 128 KiB of it is free, and Mesa's llvmpipe frees and allocates buffers of the
// image's size for every render, so each render paid for fresh zeroed pages: rendering the
// 3D view at full resolution over and over took 50-53 ms a frame, half of it page faults on
// the main thread, and 23-26 ms with the memory kept (gui_benchmark). The window's final
// images gain less (BM_GuiRenderFinalImage 45-47 -> 42-44 ms): they alternate with drafts.
// Keeps up to 256 MiB free; no effect without glibc.
void KeepFreedMemoryForFrames();

// Sets ImGui's fonts and colours (call once after ImGui::CreateContext()).
void SetUpImGuiStyle();

// The platform step of a headless frame (the screenshot, tests, benchmarks): the renderer's new
// frame, a width x height display at scale 1, 1/30 s after the last frame, then
// ImGui::NewFrame(). The mouse is at (mouse_x, mouse_y) (display pixels), by default nowhere.
void NewHeadlessImGuiFrame(int width, int height, float mouse_x = -1e30f, float mouse_y = -1e30f);

class GuiApp {
 public:
  GuiApp(vtkRenderWindow* window, GuiAppOptions options);
  ~GuiApp();

  // Opens a session folder; false and the reason shown in the session panel on failure.
  bool Open(const std::string& folder);
  AppState* state() { return state_.get(); }
  // Selects sample `index` (session order) as N does in the window: everywhere, and the 3D view
  // frames it at the next frame (with its fan and sensor frame).
  void Select(int index);
  GuiViews& views() { return *views_; }

  // A key press seen by the platform since the last frame (GLFW key code and modifiers).
  // Dear ImGui 1.86 has no input queue: a press and release inside one frame (xdotool, a fast
  // typist) never shows in io.KeysDown, so shortcuts are taken from these events.
  void QueueKey(int key, bool ctrl, bool shift) { keys_.push_back({key, ctrl, shift}); }

  // The frame's UI step (between ImGui::NewFrame() and ImGui::Render()).
  void Frame(int width, int height);
  // The frame's drawing steps into the bound framebuffer: the VTK viewports, then ImGui's
  // draw data on top.
  void RenderVtk();
  void DrawImGui();
  // With GuiAppOptions::retained_frame: the boxes this frame redraws (after RenderVtk), empty
  // when it looks as the last one; InvalidateFrame() makes the next frame redraw everything
  // (its framebuffer was recreated or lost its pixels).
  const std::vector<IntBox>& damage() const { return compositor_.damage(); }
  void InvalidateFrame() { compositor_.Invalidate(); }
  void set_retained_frame(bool v) {
    options_.retained_frame = v;
    compositor_.Invalidate();
  }
  // Whether the panels' backgrounds are cleared by DrawImGui (default, the same pixels at a
  // fraction of llvmpipe's cost) or drawn by ImGui. Takes effect at the next Frame.
  void set_clear_panels(bool v) { compositor_.set_clear_panels(v); }

  bool quit_requested() const { return quit_; }
  bool help_visible() const { return help_; }
  void set_help_visible(bool v) { help_ = v; }
  // Frame time, ms: exponential average of the times the platform reports for the frames it
  // drew (the status bar shows it, updated twice a second). The frames of a session's start,
  // until its views first settle, are left out: their first renders compile shaders and
  // allocate buffers, which no later frame does.
  void ReportFrameTime(double ms);
  double frame_ms() const { return frame_ms_; }
  const LayoutRecorder& layout() const { return layout_; }
  // The report PNG being rendered off the UI thread, if any.
  const ReportExport& report_export() const { return report_; }
  ReportExport& report_export() { return report_; }

 private:
  void Shortcuts();
  void Mouse();
  void Overlays();
  // An arrow at the edge of `band` (the 3D view below its header) to the selected sample's
  // sensor when it is out of view, with its name and distance from the sphere.
  void SensorPointer(const PixelRect& band);
  // The base axes triad in the bottom left corner of the 3D view `view`.
  void Triad(const PixelRect& view);
  void StatusBar(const PixelRect& rect);
  void HelpOverlay();

  vtkRenderWindow* window_;
  GuiAppOptions options_;
  std::unique_ptr<AppState> state_;
  std::unique_ptr<GuiViews> views_;
  // The report PNG rendering off the UI thread (after state_: it goes first, waiting for the
  // render, which reads the state's session). While it runs no VTK view renders.
  ReportExport report_;
  LayoutRecorder layout_;
  PanelContext ctx_;
  int width_ = 0, height_ = 0;
  bool quit_ = false;
  bool help_ = false;
  double frame_ms_ = 0.0, shown_frame_ms_ = 0.0;
  bool started_ = false;  // The session's views have settled once since Open().
  unsigned long announced_generation_ = ~0ul;  // The result whose change the status bar took.
  std::string framed_;                         // The sample the 3D view framed last.
  std::string undo_word_;  // "undone" / "redone" while that solve's result is awaited.
  std::chrono::steady_clock::time_point frame_ms_shown_at_;
  bool press_in_views_ = false;
  int hovered_ = -1;
  struct KeyEvent {
    int key;
    bool ctrl, shift;
  };
  std::vector<KeyEvent> keys_;
  // The frame's layers: the views' images, the panels' clears, ImGui; the damage of a retained
  // frame.
  FrameCompositor compositor_;
};

}  // namespace spherecal
