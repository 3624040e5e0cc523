// The VTK part of the window: the 3D scene (views/scene.h, its samples merged into one actor
// per kind), the ΔD and r/R charts and the selected sample's in-plane profile
// (views/charts.h), rebuilt only when the result, the selection or the layout changed. Each
// of the four views has a render window of its own in the GLFW window's (or the off-screen)
// GL context, and Render() composes their last images: moving the camera renders only the 3D
// view (at reduced resolution while the operator drags), a new selection only the 3D view and
// the profile, and no frame renders more than one view. Also the camera (trackball through a
// vtkGenericRenderWindowInteractor, reset, look along the laser plane, frame a sample) and
// picking (3D: vtkCellPicker and the centre glyphs' projections; ΔD / r/R chart: the x axis).
#pragma once

#include <algorithm>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <vtkRenderer.h>
#include <vtkSmartPointer.h>

#include "app/gui/cloud_view.h"
#include "views/charts.h"
#include "views/scene.h"

class vtkGenericOpenGLRenderWindow;
class vtkRenderWindow;
class vtkGenericRenderWindowInteractor;
class vtkCamera;
class vtkCellPicker;
class vtkContextActor;

namespace spherecal {

class AppState;

// A rectangle in window pixels, origin top left (ImGui's convention).
struct PixelRect {
  float x = 0, y = 0, w = 0, h = 0;
  bool Contains(float px, float py) const { return px >= x && py >= y && px < x + w && py < y + h; }
  bool operator==(const PixelRect& o) const { return x == o.x && y == o.y && w == o.w && h == o.h; }
};

// A rectangle in whole pixels, origin top left: [x0, x1) x [y0, y1).
struct IntBox {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
  long area() const { return empty() ? 0 : long{width()} * height(); }
  IntBox Intersect(const IntBox& o) const {
    return {std::max(x0, o.x0), std::max(y0, o.y0), std::min(x1, o.x1), std::min(y1, o.y1)};
  }
  bool operator==(const IntBox& o) const {
    return x0 == o.x0 && y0 == o.y0 && x1 == o.x1 && y1 == o.y1;
  }
};

// Runs `draw` once with no scissor test (`clip` null), or once for each non-empty box of `clip`
// with the scissor set to it, in the bound framebuffer `height` pixels high (GL's origin is its
// bottom left). The scissor state is left as found.
void ForEachScissor(const std::vector<IntBox>* clip, int height, const std::function<void()>& draw);

struct ViewLayout {
  PixelRect view3d, profile, delta_d, ratio;
  int width = 0, height = 0;  // The whole window.
  bool operator==(const ViewLayout& o) const {
    return view3d == o.view3d && profile == o.profile && delta_d == o.delta_d && ratio == o.ratio &&
           width == o.width && height == o.height;
  }
};

// Where a chart's axes rectangle is, in window pixels, and its data ranges.
struct ChartFrame {
  PixelRect axes;
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;
  bool valid = false;
  float XToPixel(double x) const {
    return axes.x + static_cast<float>((x - x_min) / (x_max - x_min)) * axes.w;
  }
  float YToPixel(double y) const {
    return axes.y + axes.h - static_cast<float>((y - y_min) / (y_max - y_min)) * axes.h;
  }
  double PixelToX(float px) const { return x_min + (px - axes.x) / axes.w * (x_max - x_min); }
};

// The scales the views keep for a session, so that one solve compares with the next (issue 19
// #6: the glyphs' exaggeration and the residual colour bar changed on every solve): taken from
// the first result drawn, kept until the operator rescales (GuiViews::Rescale). 0: not yet.
struct ViewScales {
  double delta_d_top_mm = 0.0;       // Top of the ΔD axis.
  double residual_max_mm = 0.0;      // Top of the arc points' residual colour scale.
  double center_exaggeration = 0.0;  // The centre observations' deviations drawn ×k.
  bool operator==(const ViewScales& o) const {
    return delta_d_top_mm == o.delta_d_top_mm && residual_max_mm == o.residual_max_mm &&
           center_exaggeration == o.center_exaggeration;
  }
  bool operator!=(const ViewScales& o) const { return !(*this == o); }
};

class GuiViews {
 public:
  explicit GuiViews(vtkRenderWindow* window);
  ~GuiViews();
  GuiViews(const GuiViews&) = delete;
  GuiViews& operator=(const GuiViews&) = delete;

  void SetLayout(const ViewLayout& layout);
  const ViewLayout& layout() const { return layout_; }
  // Rebuilds what changed since the last call. Cheap when nothing did.
  void Update(const AppState& state);
  // The frame's VTK step, into the framebuffer bound now: the views' last images, copied
  // into their rectangles (a blit, ~0.2 ms each), after rendering at most one view whose
  // image is out of date (a rebuild, the 3D camera, the layout): the one out of date for the
  // longest, the 3D view first among equals. The views are the 3D view, the ΔD chart, the r/R
  // chart and the profile, each in a render window of its own; with llvmpipe a render costs
  // 2-25 ms, so one a frame keeps the frames of an interaction near 33 ms (README: measured)
  // while a new result (every view) or a new selection (3D and profile) reaches the views
  // over the next frames. `force` renders
  // every view at once, final (headless frames, tests). A chart renders twice after a
  // rebuild (the first render lays its axes out), the second once no interaction is going
  // on. Hover marks, tooltips and panels are ImGui's, drawn on top, so they never need a VTK
  // render. A frame in which Update() rebuilt something (a new result or selection: 3-5 ms of
  // props and charts, besides the panels' redraw) renders no view: the views follow in the next
  // frames, so that no frame pays for both. Not two frames in a row: a result every frame (a
  // slider moved every frame) still reaches the views. Returns true when a view rendered.
  bool Render(bool force = false);
  // Render() in two steps, for a frame that redraws only what changed: RenderParts() renders
  // (at most one view, or all with `force`) and returns true when a view rendered; Compose()
  // then copies the views' images into the bound framebuffer, only inside `clip` (whole
  // pixels, top-left origin) when given, and everywhere when null.
  bool RenderParts(bool force = false);
  void Compose(const std::vector<IntBox>* clip = nullptr) const;
  // The rectangles of the views whose image changed in the last RenderParts(): each view
  // rendered, and every view after a layout change.
  const std::vector<IntBox>& changed() const { return changed_; }
  // Clears the bound framebuffer to the page background (what Render() composes on; the
  // window without a session), or only inside `clip` when given (a framebuffer `height`
  // pixels high).
  static void ClearToBackground(const std::vector<IntBox>* clip = nullptr, int height = 0);
  // The 3D view renders a draft (1/kDraftReduction of its resolution in each direction, scaled
  // up, no anti-aliasing, no fan patches or arc points; text keeps its size) whenever what it
  // shows changed, and its final image (full resolution, FXAA, everything) once nothing
  // changed for `still_delay_s` and no interaction is going on: a camera drag, or while
  // SetInteractive(true) (a slider held). With llvmpipe a draft costs ~10 ms and a final
  // image ~45-120 ms, so only one frame after the interaction pays for the final image.
  // `force` renders final images at once. Default delay 0.15 s; 0 (headless frames): final on
  // the frame after the change.
  void SetInteractive(bool interactive) { interactive_ = interactive; }
  void SetStillDelay(double seconds) { still_delay_s_ = seconds; }
  static constexpr int kDraftReduction = 2;
  int reduction() const { return drawn_reduction_; }  // Of the 3D image shown now.
  bool final_image() const { return final3d_; }       // The 3D image shown is final.
  // The frames a final image takes (not forced): it is rendered in as many horizontal strips,
  // one a frame (each "final" in last_work()), the draft shown until the last.
  int final_strips() const { return strips_ ? final_strips_ : 1; }
  // Whether the final image is rendered in strips (default true, the window's way: no frame
  // then renders all of it) or whole (headless frames: only the last one is seen).
  void SetFinalInStrips(bool v) { strips_ = v; }
  // Where the strips meet: rows from the top of the 3D view. FXAA, applied to each strip, looks
  // up to ~24 pixels along an edge and not across a seam, so pixels near one may differ from
  // the final image rendered whole; the others are the same.
  std::vector<int> final_seams() const;
  // What the last Render() did: "blit", or the views it rendered, "+"-joined: "delta_d",
  // "ratio", "profile", "draft" or "final" (the 3D view).
  const std::string& last_work() const { return last_work_; }
  // No view's image is out of date or waits for its final render: Render() would only blit.
  bool settled() const;
  int renders() const { return renders_; }  // Frames in which a view rendered.
  int blits() const { return blits_; }      // Frames that only copied images.
  double last_render_ms() const { return last_render_ms_; }
  vtkRenderer* renderer3d() const { return view3d_; }

  const ViewScales& scales() const { return scales_; }
  // Takes the scales anew from the result shown (the operator's S key): the views rebuild.
  void Rescale();

  // Camera. Each framing is kept when a new result moves the scene (issue 19 #4): reset, a
  // sample (N), along or facing a laser plane (L, F) frame again on the new result; a camera
  // the operator moved follows the sphere's move and, if the sphere then leaves the view, is
  // framed on it and the arcs along its own direction.
  void ResetCamera();                               // Framed on the sphere and the arcs.
  void LookAlongLaserPlane(const AppState& state);  // Edge-on: the plane of the selection.
  void FaceLaserPlane(const AppState& state);       // Face-on: the arc as a circle.
  void FrameSample(const AppState& state, int sample);
  // The rows at the top of the 3D view that its header and legend take (window pixels): the
  // camera frames the scene below them. Default 0.
  void SetHeaderHeight(float px);
  // How the window measures its overlay text (ImGui's font): with it, the charts leave room
  // above their axes for every row of the legends the window draws (LayOutLegend), the profile
  // chart's legend among them (not VTK's, over the plot). Default none: one row, VTK's legend.
  void SetTextMeasure(std::function<float(const std::string&)> width, float line_height) {
    text_width_ = std::move(width);
    text_line_height_ = line_height;
  }
  enum class Framing { kWhole, kSample, kAlongPlane, kFacePlane, kOperator };
  Framing framing() const { return framing_; }
  // The sphere's projected disc (window pixels, top-left origin) is inside the 3D view below
  // its header.
  bool SphereInView() const;

  // Mouse, in window pixels. A press starts a trackball drag only inside the 3D view.
  void MouseDown(int button, float x, float y, bool ctrl, bool shift);
  void MouseMove(float x, float y);
  void MouseUp(int button, float x, float y);
  void MouseWheel(float steps, float x, float y);
  bool dragging() const { return drag_button_ >= 0; }

  // The sample at (x, y): a centre glyph or an arc in 3D, a point column in the ΔD or r/R
  // chart; -1 for none. `exact` uses the cell picker in 3D (a click), else only the glyphs'
  // projections (hover, every frame).
  int SampleAt(const AppState& state, float x, float y, bool exact);

  // The base-frame cloud in the 3D view (shown with C or its checkbox).
  CloudView& cloud() { return cloud_; }
  const CloudView& cloud() const { return cloud_; }
  const Scene* scene() const { return scene_ ? &*scene_ : nullptr; }
  // The selected sample's own scene (its whole fan and sensor frame); null without a selection.
  const Scene* selection() const { return selection_ ? &*selection_ : nullptr; }
  const ChartFrame& delta_d_frame() const { return delta_d_frame_; }
  const ChartFrame& ratio_frame() const { return ratio_frame_; }
  const DeltaDChart* delta_d() const { return delta_d_ ? &*delta_d_ : nullptr; }
  const RatioChart* ratio() const { return ratio_ ? &*ratio_ : nullptr; }
  // The residual colour bar drawn over the 3D view (also when no result is shown).
  vtkScalarBarActor* residual_bar() const { return live_.residual_bar(); }
  // The selected sample's profile chart; null without a selection.
  const ProfileChart* profile() const { return profile_ ? &*profile_ : nullptr; }
  const std::string& delta_d_title() const { return delta_d_title_; }
  const std::string& ratio_title() const { return ratio_title_; }
  // Projection of a base-frame point to window pixels (top-left origin).
  bool Project(const Eigen::Vector3d& p, float* x, float* y) const;
  int rebuilds() const { return rebuilds_; }

 private:
  void Rebuild3D(const AppState& state, const CalibrationResult& result);
  // The selected sample's fan and sensor frame over the scene (which is built unselected).
  // `new_scene`: scene_ was rebuilt (live_ takes all of it, else only the patches).
  void ApplySelection(const AppState& state, const CalibrationResult& result, bool new_scene);
  // With the session's scales (scales_) where they are set.
  SceneOptions SceneOptionsFor(int selected, bool only_selected) const;
  void RebuildCharts(const AppState& state, const CalibrationResult& result);
  void RebuildProfile(const AppState& state, const CalibrationResult& result);
  void PlaceViewports();
  ChartFrame FrameOf(const vtkChartXY* chart, const PixelRect& rect) const;
  // What a part's last rendered image depends on: versions bumped by its rebuilds, the 3D
  // camera (0 for the charts) and the size it was drawn at.
  struct Drawn {
    unsigned long layout = 0, content = 0, more = 0, camera_mtime = 0;
    int width = 0, height = 0;
    bool operator==(const Drawn& o) const {
      return layout == o.layout && content == o.content && more == o.more &&
             camera_mtime == o.camera_mtime && width == o.width && height == o.height;
    }
  };
  // The 3D view's rectangle in whole window pixels, top-left origin.
  IntBox Rect3D() const;
  Drawn Current3D() const;
  // Window pixel (top-left origin) to the 3D render window's display coordinates.
  void ToDisplay3D(float x, float y, int* dx, int* dy) const;
  // Shows or hides the props a draft leaves out (fan patches and arc points).
  void SetDraftVisibility(bool visible);
  // A rectangle in GL pixels, origin bottom left.
  struct GlRect {
    int x = 0, y = 0, w = 0, h = 0;
  };
  static GlRect ToGl(const PixelRect& p, int window_height);
  static vtkSmartPointer<vtkGenericOpenGLRenderWindow> NewPartWindow();
  // Copies `src` of render window `from`'s last image (its display framebuffer) to `dst` of the
  // bound framebuffer, scaled (linear) if the sizes differ, inside the scissor box if the
  // scissor test is on. False on a GL error.
  static bool BlitImage(vtkRenderWindow* from, const GlRect& src, const GlRect& dst);
  struct Part {
    std::optional<Drawn> drawn;  // Unset: nothing rendered yet.
    bool settled = false;        // The last two renders drew the same state.
    // Since when its image is out of date (or waits for its final render); unset: it is not.
    std::optional<std::chrono::steady_clock::time_point> pending_since;
  };
  // A chart view: a render window of its own with one renderer and one context actor (kept
  // across rebuilds: its 2D device caches the textures of the strings it drew).
  struct ChartView {
    const char* name = "";
    PixelRect ViewLayout::*rect = nullptr;
    const unsigned long* version = nullptr;  // Bumped by the chart's rebuilds.
    vtkSmartPointer<vtkGenericOpenGLRenderWindow> window;
    vtkSmartPointer<vtkRenderer> renderer;
    vtkSmartPointer<vtkContextActor> actor;
    Part part;
    Drawn Current(const ViewLayout& layout, unsigned long layout_version) const;
    // Its image is out of date, or waits for its second render (not while `interacting`).
    bool Stale(const ViewLayout& layout, unsigned long layout_version, bool interacting) const;
  };
  ChartView NewChartView(const char* name, PixelRect ViewLayout::*rect,
                         const unsigned long* version);
  // What the 3D view would render now, if anything: a draft or the final image.
  enum class Render3D { kNone, kDraft, kFinal };
  Render3D Needed3D(bool force, std::chrono::steady_clock::time_point now) const;
  // Renders a draft, or the next strip of the final image (the whole final image when
  // `whole`); true when the image to show changed (a draft, the final image's last strip).
  bool RenderView3D(bool final_image, bool whole);

  vtkRenderWindow* window_;
  // The 3D view's windows (in the same context): drafts at 1/kDraftReduction of the view's
  // size, and final images at its size, each with its renderer for the view (the same props
  // and cameras). The draft's renderer is the one the mouse, picking and Project() use. The
  // base axes triad is not VTK's: the window's overlay draws it (GuiApp).
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window3d_, window3d_final_;
  vtkSmartPointer<vtkRenderer> view3d_, view3d_final_, bar_final_;
  vtkSmartPointer<vtkCamera> final_camera_;  // view3d_final_'s, a copy of the view's.
  static constexpr int kMaxFinalStrips = 6;
  int final_strips_ = 1;  // The final image's strips, one rendered a frame.
  int strips_done_ = 0;   // Of the final image being rendered.
  bool strips_ = true;
  unsigned long layout_version_ = 0, scene_version_ = 0, charts_version_ = 0;
  unsigned long profile_version_ = 0;
  ChartView delta_view_, ratio_view_, profile_view_;
  vtkSmartPointer<vtkGenericRenderWindowInteractor> interactor_;
  vtkSmartPointer<vtkCellPicker> picker_;
  ViewLayout layout_;
  // Every sample, none selected: geometry and numbers, drawn by live_.
  std::optional<Scene> scene_;
  ViewScales scales_;
  LiveScene live_{SceneOptionsFor(-1, false)};  // scene_ but the selected sample's patch.
  CloudView cloud_;
  std::optional<Scene> selection_;  // The selected sample only (its fan and frame are shown).
  int selection_hidden_ = -1;       // The sample whose patch live_ leaves out.
  std::optional<DeltaDChart> delta_d_;
  std::optional<RatioChart> ratio_;
  std::optional<ProfileChart> profile_;
  std::function<float(const std::string&)> text_width_;  // SetTextMeasure.
  float text_line_height_ = 0.0f;
  ChartFrame delta_d_frame_, ratio_frame_;
  std::string delta_d_title_, ratio_title_;
  ChartStyle chart_style_;
  const CalibrationResult* built_for_ = nullptr;
  unsigned long built_generation_ = ~0ul;
  unsigned long built_pin_generation_ = 0;  // AppState::pin_generation() the charts show.
  int built_selected_ = -2;
  bool camera_set_ = false;
  Framing framing_ = Framing::kWhole;
  int framed_sample_ = -1;  // Of kSample, kAlongPlane and kFacePlane.
  float header_px_ = 0.0f;
  // After a new result: frames again as framing_ says (see ResetCamera).
  void Reframe(const AppState& state, const Eigen::Vector3d& sphere_moved_by);
  // The free bands of the 3D view above and below the scene, fractions of its height.
  double FreeTop() const;
  static constexpr double kFreeBottom = 0.16;  // The residual colour bar, the banner.
  bool layout_dirty_ = true;
  int drag_button_ = -1;
  int rebuilds_ = 0;
  // Update() rebuilt props or charts since the last RenderParts(), which then renders no view
  // unless the frame before did not render for the same reason (see RenderParts).
  bool rebuilt_ = false, deferred_ = false;
  Part part3d_;
  bool interactive_ = false;
  int drawn_reduction_ = 1;  // Of the 3D image rendered last.
  bool final3d_ = false;     // The 3D image rendered last is final.
  double still_delay_s_ = 0.15;
  std::chrono::steady_clock::time_point last_change_;  // Of the 3D view's last draft.
  int image3d_width_ = 0, image3d_height_ = 0;         // Of the 3D image rendered last.
  int renders_ = 0, blits_ = 0;
  std::string last_work_;
  double last_render_ms_ = 0.0;
  std::vector<IntBox> changed_;
  unsigned long composed_layout_ = ~0ul;  // layout_version_ of the last RenderParts().
  // A GL rectangle (origin bottom left) as a box in window pixels (origin top left).
  IntBox BoxOf(const GlRect& r) const;
};

}  // namespace spherecal
