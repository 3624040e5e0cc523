// The VTK part of the window: the 3D scene (views/scene.h), the ΔD and r/R charts and the
// selected sample's in-plane profile (views/charts.h), each in a viewport of one
// vtkRenderWindow (the GLFW window's or the off-screen one), rebuilt only when the result, the
// selection or the layout changed. Also the camera (trackball through a
// vtkGenericRenderWindowInteractor, reset, look along the laser plane, frame a sample) and
// picking (3D: vtkCellPicker and the centre glyphs' projections; ΔD / r/R chart: the x axis).
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <vtkSmartPointer.h>

#include "views/charts.h"
#include "views/scene.h"

class vtkRenderWindow;
class vtkRenderer;
class vtkGenericRenderWindowInteractor;
class vtkCellPicker;

namespace spherecal {

class AppState;

// A rectangle in window pixels, origin top left (ImGui's convention).
struct PixelRect {
  float x = 0, y = 0, w = 0, h = 0;
  bool Contains(float px, float py) const { return px >= x && py >= y && px < x + w && py < y + h; }
  bool operator==(const PixelRect& o) const { return x == o.x && y == o.y && w == o.w && h == o.h; }
};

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
  // The frame's VTK step, into the framebuffer bound now. Renders every viewport when anything
  // drawn changed since the last render (a rebuild, the 3D camera, the layout, the window
  // size) or when `force`; otherwise copies the last image (the render window's display
  // framebuffer): a blit of ~1 ms instead of a render of ~50 ms with llvmpipe. Hover marks,
  // tooltips and panels are ImGui's, drawn on top, so they never need a VTK render.
  // Returns true when it rendered.
  bool Render(bool force = false);
  int renders() const { return renders_; }
  int blits() const { return blits_; }
  double last_render_ms() const { return last_render_ms_; }

  // Camera.
  void ResetCamera();
  void LookAlongLaserPlane(const AppState& state);  // Edge-on: the plane of the selection.
  void FaceLaserPlane(const AppState& state);       // Face-on: the arc as a circle.
  void FrameSample(const AppState& state, int sample);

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

  const Scene* scene() const { return scene_ ? &*scene_ : nullptr; }
  const ChartFrame& delta_d_frame() const { return delta_d_frame_; }
  const ChartFrame& ratio_frame() const { return ratio_frame_; }
  const DeltaDChart* delta_d() const { return delta_d_ ? &*delta_d_ : nullptr; }
  const RatioChart* ratio() const { return ratio_ ? &*ratio_ : nullptr; }
  const std::string& delta_d_title() const { return delta_d_title_; }
  const std::string& ratio_title() const { return ratio_title_; }
  // Projection of a base-frame point to window pixels (top-left origin).
  bool Project(const Eigen::Vector3d& p, float* x, float* y) const;
  int rebuilds() const { return rebuilds_; }

 private:
  void Rebuild3D(const AppState& state, const CalibrationResult& result);
  // The selected sample's fan and sensor frame over the scene (which is built unselected).
  void ApplySelection(const AppState& state, const CalibrationResult& result);
  static SceneOptions SceneOptionsFor(int selected, bool only_selected);
  void RebuildCharts(const AppState& state, const CalibrationResult& result);
  void RebuildProfile(const AppState& state, const CalibrationResult& result);
  void PlaceViewports();
  ChartFrame FrameOf(const vtkChartXY* chart, const PixelRect& rect) const;
  // What the last rendered image depends on: a version per group of viewports (bumped by
  // their rebuilds), the 3D camera and the window size.
  struct Drawn {
    unsigned long layout = 0, scene = 0, charts = 0, profile = 0;
    unsigned long camera_mtime = 0;
    int width = 0, height = 0;
    bool operator==(const Drawn& o) const {
      return layout == o.layout && scene == o.scene && charts == o.charts && profile == o.profile &&
             camera_mtime == o.camera_mtime && width == o.width && height == o.height;
    }
  };
  Drawn Current() const;
  bool BlitLastImage();

  vtkRenderWindow* window_;
  vtkSmartPointer<vtkRenderer> view3d_, triad_, delta_view_, ratio_view_, profile_view_;
  vtkSmartPointer<vtkGenericRenderWindowInteractor> interactor_;
  vtkSmartPointer<vtkCellPicker> picker_;
  ViewLayout layout_;
  std::optional<Scene> scene_;      // Every sample, none selected.
  std::optional<Scene> selection_;  // The selected sample only (its fan and frame are shown).
  int selection_hidden_ = -1;       // The sample whose patch in scene_ the selection covers.
  std::optional<DeltaDChart> delta_d_;
  std::optional<RatioChart> ratio_;
  std::optional<ProfileChart> profile_;
  ChartFrame delta_d_frame_, ratio_frame_;
  std::string delta_d_title_, ratio_title_;
  ChartStyle chart_style_;
  const CalibrationResult* built_for_ = nullptr;
  unsigned long built_generation_ = ~0ul;
  int built_selected_ = -2;
  bool camera_set_ = false;
  bool layout_dirty_ = true;
  int drag_button_ = -1;
  int rebuilds_ = 0;
  Drawn version_;               // Bumped by every rebuild and viewport placement.
  std::optional<Drawn> drawn_;  // Unset: nothing rendered yet.
  bool settled_ = false;        // The last two renders drew the same state.
  int renders_ = 0, blits_ = 0;
  double last_render_ms_ = 0.0;
};

}  // namespace spherecal
