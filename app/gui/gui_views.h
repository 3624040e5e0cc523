// The VTK part of the window, the façade the rest of the window uses: the 3D scene
// (views/scene.h, its samples merged into one actor per kind), the ΔD and r/R charts and the
// selected sample's in-plane profile (views/charts.h), rebuilt only when the result, the
// selection or the layout changed. Each view keeps its last image (CachedView: the 3D view a
// ProgressiveView3D, the charts ChartViews, one list); a ViewScheduler decides which render in a
// frame and the compositor's presenters (PresentViews) copy their images into place. Also the
// camera (trackball through a vtkGenericRenderWindowInteractor, reset, look along the laser
// plane, frame a sample) and picking (3D: the cell picker and the centre glyphs' projections;
// ΔD / r/R chart: the x axis), in gui_views_camera.cc. The frame times of each step are in the
// README.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <Eigen/Core>

#include "app/gui/chart_view.h"
#include "app/gui/cloud_view.h"
#include "app/gui/frame_path.h"
#include "app/gui/pixel_rect.h"
#include "app/gui/progressive_view.h"
#include "app/gui/view_scheduler.h"
#include "views/charts.h"
#include "views/scene.h"

class vtkRenderWindow;
class vtkGenericRenderWindowInteractor;
class vtkCamera;

namespace spherecal {

class AppState;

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

// A camera's axes in the base frame: the direction it looks along and the screen's right and
// up (unit vectors), so that a base-frame offset v moves (v·right, -v·up) window pixels per
// unit of scale on screen.
struct CameraAxes {
  Eigen::Vector3d forward, right, up;
};
CameraAxes ScreenAxes(vtkCamera* camera);

class GuiViews {
 public:
  // Frame path: CurrentFramePath() of the context current now (SetFramePath to choose).
  explicit GuiViews(vtkRenderWindow* window);
  ~GuiViews();
  GuiViews(const GuiViews&) = delete;
  GuiViews& operator=(const GuiViews&) = delete;

  void SetLayout(const ViewLayout& layout);
  const ViewLayout& layout() const { return layout_; }
  // Rebuilds what changed since the last call. Cheap when nothing did.
  void Update(const AppState& state);
  // The frame's VTK step, into the framebuffer bound now: RenderParts(), then Compose().
  // Returns true when a view rendered.
  bool Render(bool force = false);
  // Renders what the frame path says (ViewScheduler): on the progressive path (a software
  // rasterizer) at most one view whose image is out of date (a rebuild, the 3D camera, the
  // layout): the one out of date for the longest, the 3D view first among equals; on the plain
  // path every one. `force` renders every view at once, final (headless frames, tests). A chart
  // renders twice after a rebuild (the first render lays its axes out), the second once no
  // interaction is going on. Hover marks, tooltips and panels are ImGui's, drawn on top, so they
  // never need a VTK render. On the progressive path a frame in which Update() rebuilt something
  // (a new result or selection) renders no view: the views follow in the next frames, so that
  // no frame pays for both; not two frames in a row (a slider moved every frame still reaches
  // the views). True when a view rendered.
  bool RenderParts(bool force = false);
  // Copies the views' last images into the bound framebuffer (PresentViews), only inside `clip`
  // (whole pixels, top-left origin) when given, and everywhere when null.
  void Compose(const std::vector<IntBox>* clip = nullptr) const;
  // The rectangles of the views whose image changed in the last RenderParts(): each view
  // rendered, and every view after a layout change.
  const std::vector<IntBox>& changed() const { return scheduler_.changed(); }
  // The compositor's ClearToBackground (the page background; only inside `clip` when given, in
  // a framebuffer `height` pixels high).
  static void ClearToBackground(const std::vector<IntBox>* clip = nullptr, int height = 0);

  // How the views reach the screen (frame_path.h): the scheduler's and the 3D view's way.
  void SetFramePath(FramePath path);
  FramePath frame_path() const { return scheduler_.path(); }
  // The 3D view (ProgressiveView3D): drafts while what it shows changes, the final image once
  // nothing changed for the still delay and no interaction is going on (a camera drag, or
  // while SetInteractive(true): a slider held). A prop shown in it is registered there
  // (ProgressiveView3D::AddProp).
  ProgressiveView3D& view3d() { return view3d_; }
  const ProgressiveView3D& view3d() const { return view3d_; }
  void SetInteractive(bool interactive) { interactive_ = interactive; }
  // Default 0.15 s; 0 (headless frames): final on the frame after the change.
  void SetStillDelay(double seconds) { view3d_.SetStillDelay(seconds); }
  static constexpr int kDraftReduction = ProgressiveView3D::kDraftReduction;
  int reduction() const { return view3d_.reduction(); }       // Of the 3D image shown now.
  bool final_image() const { return view3d_.final_image(); }  // The 3D image shown is final.
  // The frames a final image takes (not forced): it is rendered in as many horizontal strips,
  // one a frame (each "final" in last_work()), the draft shown until the last.
  int final_strips() const { return view3d_.final_strips(); }
  // Whether the final image is rendered in strips (default true, the window's way: no frame
  // then renders all of it) or whole (headless frames: only the last one is seen).
  void SetFinalInStrips(bool v) { view3d_.SetFinalInStrips(v); }
  // Where the strips meet (ProgressiveView3D::final_seams).
  std::vector<int> final_seams() const { return view3d_.final_seams(); }
  // What the last Render() did: "blit", or the views it rendered, "+"-joined: "delta_d",
  // "ratio", "profile", "draft" or "final" (the 3D view).
  const std::string& last_work() const { return scheduler_.last_work(); }
  // No view's image is out of date or waits for its final render: Render() would only blit.
  bool settled() const;
  int renders() const { return scheduler_.renders(); }  // Frames in which a view rendered.
  int blits() const { return scheduler_.blits(); }      // Frames that only copied images.
  double last_render_ms() const { return scheduler_.last_render_ms(); }
  vtkRenderer* renderer3d() const { return view3d_.renderer(); }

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
  bool Project(const Eigen::Vector3d& p, float* x, float* y) const {
    return view3d_.Project(p, x, y);
  }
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
  // The 3D view's rectangle in whole window pixels, top-left origin.
  IntBox Rect3D() const { return BoxOf(layout_.view3d); }
  // After a new result: frames again as framing_ says (see ResetCamera).
  void Reframe(const AppState& state, const Eigen::Vector3d& sphere_moved_by);
  // The free bands of the 3D view above and below the scene, fractions of its height.
  double FreeTop() const;
  static constexpr double kFreeBottom = 0.16;  // The residual colour bar, the banner.

  vtkRenderWindow* window_;
  ProgressiveView3D view3d_;
  // The chart views, one list (composed in this order, after the 3D view in a frame's choice).
  enum ChartId { kDeltaD, kRatio, kProfile, kChartCount };
  struct ChartEntry {
    std::unique_ptr<ChartView> view;
    PixelRect ViewLayout::*rect = nullptr;
  };
  std::vector<ChartEntry> charts_;
  ChartView& chart(ChartId id) { return *charts_[id].view; }
  ViewScheduler scheduler_;
  unsigned long layout_version_ = 0;
  vtkSmartPointer<vtkGenericRenderWindowInteractor> interactor_;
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
  // The result drawn, kept alive so that a new result is never taken for it.
  std::shared_ptr<const CalibrationResult> built_for_;
  unsigned long built_pin_generation_ = 0;  // AppState::pin_generation() the charts show.
  int built_selected_ = -2;
  bool camera_set_ = false;
  Framing framing_ = Framing::kWhole;
  int framed_sample_ = -1;  // Of kSample, kAlongPlane and kFacePlane.
  float header_px_ = 0.0f;
  bool layout_dirty_ = true;
  int drag_button_ = -1;
  int rebuilds_ = 0;
  bool interactive_ = false;
  unsigned long composed_layout_ = ~0ul;  // layout_version_ of the last RenderParts().
};

}  // namespace spherecal
