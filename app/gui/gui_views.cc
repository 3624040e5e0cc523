#include "app/gui/gui_views.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <initializer_list>

#include <vtkActor.h>
#include <vtkAxis.h>
#include <vtkBillboardTextActor3D.h>
#include <vtkCamera.h>
#include <vtkCellPicker.h>
#include <vtkContextActor.h>
#include <vtkContextScene.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkMapper.h>
#include <vtkMatrix4x4.h>
#include <vtkOpenGLFramebufferObject.h>
#include <vtkOpenGLRenderWindow.h>
#include <vtkPolyDataMapper.h>
#include <vtkProp.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>

#include "app/gui/app_state.h"
#include "app/gui/overlay_layout.h"
#include "views/style.h"

namespace spherecal {
namespace {

vtkSmartPointer<vtkRenderer> NewRenderer(vtkRenderWindow* window, bool interactive) {
  auto r = vtkSmartPointer<vtkRenderer>::New();
  r->SetBackground(kPageBackground[0], kPageBackground[1], kPageBackground[2]);
  r->SetBackgroundAlpha(1.0);
  r->SetInteractive(interactive ? 1 : 0);
  window->AddRenderer(r);
  return r;
}

// A chart view's one context actor: kept across rebuilds, since its 2D device caches the
// textures of the strings it drew (tick labels, sample ids), most of which a new result keeps.
vtkSmartPointer<vtkContextActor> NewContextActor(vtkRenderer* renderer) {
  auto actor = vtkSmartPointer<vtkContextActor>::New();
  renderer->AddActor(actor);
  return actor;
}

void SetCharts(vtkContextActor* actor, std::initializer_list<vtkChartXY*> charts) {
  actor->GetScene()->ClearItems();
  for (vtkChartXY* chart : charts) actor->GetScene()->AddItem(chart);
}

void SetViewport(vtkRenderer* r, const PixelRect& p, int width, int height) {
  const double w = std::max(1, width), h = std::max(1, height);
  const double x0 = std::clamp(p.x / w, 0.0, 1.0), x1 = std::clamp((p.x + p.w) / w, 0.0, 1.0);
  const double y0 = std::clamp(1.0 - (p.y + p.h) / h, 0.0, 1.0);
  const double y1 = std::clamp(1.0 - p.y / h, 0.0, 1.0);
  r->SetViewport(x0, y0, std::max(x1, x0 + 1e-3), std::max(y1, y0 + 1e-3));
  r->SetDraw(p.w >= 2 && p.h >= 2 ? 1 : 0);
}

int Vtk(float v) { return static_cast<int>(std::lround(v)); }

}  // namespace

GuiViews::GuiViews(vtkRenderWindow* window) : window_(window) {
  // Every view has a render window of its own (see Render()); Render() composes the window's
  // image itself from their framebuffers.
  window3d_ = NewPartWindow();
  window3d_final_ = NewPartWindow();
  if (auto* gl = vtkOpenGLRenderWindow::SafeDownCast(window_)) gl->SetFrameBlitModeToNoBlit();
  // The base axes triad is the window's overlay (GuiApp draws it with ImGui from the camera):
  // a renderer of its own here cleared a white box over the scene (issue 19 #4).
  view3d_ = NewRenderer(window3d_, true);
  // The final image's renderer: the same props, camera and background.
  view3d_final_ = NewRenderer(window3d_final_, true);
  // The final image is rendered in strips (RenderView3D), each with its own projection: its
  // camera is a copy of the view's, and the residual bar (placed in its renderer's viewport)
  // is drawn over it by a renderer of its own.
  window3d_final_->SetNumberOfLayers(2);
  final_camera_ = vtkSmartPointer<vtkCamera>::New();
  view3d_final_->SetActiveCamera(final_camera_);
  view3d_final_->SetUseFXAA(true);
  bar_final_ = vtkSmartPointer<vtkRenderer>::New();
  bar_final_->SetLayer(1);
  bar_final_->SetPreserveColorBuffer(1);
  bar_final_->SetInteractive(0);
  window3d_final_->AddRenderer(bar_final_);
  delta_view_ = NewChartView("delta_d", &ViewLayout::delta_d, &charts_version_);
  ratio_view_ = NewChartView("ratio", &ViewLayout::ratio, &charts_version_);
  profile_view_ = NewChartView("profile", &ViewLayout::profile, &profile_version_);
  live_.AddTo(view3d_);
  live_.AddTo(view3d_final_);
  view3d_final_->RemoveViewProp(live_.residual_bar());
  bar_final_->AddViewProp(live_.residual_bar());
  cloud_.AddTo(view3d_, view3d_final_, bar_final_,
               {live_.points(), live_.patches(), live_.outlines(), live_.arcs()},
               live_.residual_bar());
  interactor_ = vtkSmartPointer<vtkGenericRenderWindowInteractor>::New();
  interactor_->SetRenderWindow(window3d_);
  interactor_->EnableRenderOff();  // The frame loop renders, once a frame.
  // Takes mouse events from now on (else only after window3d_'s first render, which a first
  // frame forced final, in window3d_final_, is not).
  interactor_->Initialize();
  vtkNew<vtkInteractorStyleTrackballCamera> style;
  style->SetDefaultRenderer(view3d_);
  interactor_->SetInteractorStyle(style);
  picker_ = vtkSmartPointer<vtkCellPicker>::New();
  picker_->SetTolerance(0.004);
  picker_->PickFromListOn();
}

GuiViews::~GuiViews() {
  if (interactor_) interactor_->SetRenderWindow(nullptr);
  // Free the 3D window's GL objects in their context (the main window's).
  window_->MakeCurrent();
  window3d_->Finalize();
  window3d_final_->Finalize();
  for (ChartView* v : {&delta_view_, &ratio_view_, &profile_view_}) v->window->Finalize();
  if (auto* gl = vtkOpenGLRenderWindow::SafeDownCast(window_))
    gl->SetFrameBlitModeToBlitToCurrent();
}

void GuiViews::SetLayout(const ViewLayout& layout) {
  if (layout == layout_) return;
  layout_ = layout;
  layout_dirty_ = true;
}

void GuiViews::PlaceViewports() {
  const IntBox r = Rect3D();
  const float w3 = static_cast<float>(r.width()), h3 = static_cast<float>(r.height());
  for (vtkRenderer* v : {view3d_.Get(), view3d_final_.Get()})
    SetViewport(v, {0, 0, w3, h3}, r.width(), r.height());
  SetViewport(bar_final_, {0, 0, w3, h3}, r.width(), r.height());
  // Strips at least 90 pixels high: each render of a strip pays for all the scene's geometry,
  // so thinner ones would save little. The residual bar (a renderer of its own, over the view)
  // is drawn with the last strip, over the strips done before it.
  final_strips_ = std::clamp(r.height() / 90, 1, kMaxFinalStrips);
  for (ChartView* v : {&delta_view_, &ratio_view_, &profile_view_}) {
    const GlRect rect = ToGl(layout_.*(v->rect), layout_.height);
    SetViewport(v->renderer, {0, 0, static_cast<float>(rect.w), static_cast<float>(rect.h)}, rect.w,
                rect.h);
    v->window->SetSize(std::max(1, rect.w), std::max(1, rect.h));
  }
  // Each window keeps its size: resizing one window between a draft and a final image
  // reallocated its framebuffers, which cost the final image 25-45 ms in the window.
  const int w = std::max(1, r.width() / kDraftReduction),
            h = std::max(1, r.height() / kDraftReduction);
  window3d_->SetSize(w, h);
  // Text is sized in points at the window's DPI (72 by default): keep its size on screen.
  window3d_->SetDPI(std::max(1, 72 / kDraftReduction));
  interactor_->UpdateSize(w, h);
  window3d_final_->SetSize(std::max(1, r.width()), std::max(1, r.height()));
  ++layout_version_;
}

GuiViews::ChartView GuiViews::NewChartView(const char* name, PixelRect ViewLayout::*rect,
                                           const unsigned long* version) {
  ChartView v;
  v.name = name;
  v.rect = rect;
  v.version = version;
  v.window = NewPartWindow();
  v.renderer = NewRenderer(v.window, false);
  v.actor = NewContextActor(v.renderer);
  return v;
}

GuiViews::Drawn GuiViews::ChartView::Current(const ViewLayout& layout,
                                             unsigned long layout_version) const {
  Drawn d;
  d.layout = layout_version;
  d.content = *version;
  const GlRect r = ToGl(layout.*rect, layout.height);
  d.width = r.w;
  d.height = r.h;
  return d;
}

void GuiViews::SetDraftVisibility(bool visible) {
  const bool any_patch = live_.patches()->GetMapper()->GetInput()->GetNumberOfCells() > 0;
  const bool any_point = live_.points()->GetMapper()->GetInput()->GetNumberOfCells() > 0;
  live_.patches()->SetVisibility(visible && any_patch && !cloud_.shown());
  live_.points()->SetVisibility(visible && any_point && !cloud_.shown());
  cloud_.SetDraftVisibility(visible);
  if (!selection_) return;
  for (const SampleProps& s : selection_->samples) {
    if (s.patch != nullptr) s.patch->SetVisibility(visible);
  }
}

vtkSmartPointer<vtkGenericOpenGLRenderWindow> GuiViews::NewPartWindow() {
  // Draws into its own framebuffers in the context that is current (the main window's);
  // Render() copies its image into place.
  auto w = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
  w->SetOwnContext(false);
  w->SetIsCurrent(true);
  w->SetReadyForRendering(true);
  w->SetFrameBlitModeToNoBlit();
  w->SetMultiSamples(0);
  w->SetSize(1, 1);
  return w;
}

GuiViews::GlRect GuiViews::ToGl(const PixelRect& p, int window_height) {
  GlRect r;
  r.x = Vtk(p.x);
  r.w = std::max(0, Vtk(p.x + p.w) - r.x);
  const int top = Vtk(p.y), bottom = Vtk(p.y + p.h);
  r.h = std::max(0, bottom - top);
  r.y = window_height - bottom;
  return r;
}

IntBox GuiViews::Rect3D() const {
  const PixelRect& p = layout_.view3d;
  IntBox r;
  r.x0 = Vtk(p.x);
  r.y0 = Vtk(p.y);
  r.x1 = std::max(r.x0, Vtk(p.x + p.w));
  r.y1 = std::max(r.y0, Vtk(p.y + p.h));
  return r;
}

void GuiViews::ToDisplay3D(float x, float y, int* dx, int* dy) const {
  const IntBox r = Rect3D();
  const int* size = window3d_->GetSize();
  const float sx = r.width() > 0 ? static_cast<float>(size[0]) / r.width() : 1.0f;
  const float sy = r.height() > 0 ? static_cast<float>(size[1]) / r.height() : 1.0f;
  *dx = static_cast<int>(std::floor((x - r.x0) * sx));
  *dy = size[1] - 1 - static_cast<int>(std::floor((y - r.y0) * sy));
}

ChartFrame GuiViews::FrameOf(const vtkChartXY* chart_const, const PixelRect& rect) const {
  ChartFrame f;
  auto* chart = const_cast<vtkChartXY*>(chart_const);
  if (chart == nullptr) return f;
  const vtkRectf r = chart->GetSize();
  f.axes = {rect.x + r.GetX(), rect.y + rect.h - r.GetY() - r.GetHeight(), r.GetWidth(),
            r.GetHeight()};
  f.x_min = chart->GetAxis(vtkAxis::BOTTOM)->GetMinimum();
  f.x_max = chart->GetAxis(vtkAxis::BOTTOM)->GetMaximum();
  f.y_min = chart->GetAxis(vtkAxis::LEFT)->GetMinimum();
  f.y_max = chart->GetAxis(vtkAxis::LEFT)->GetMaximum();
  f.valid = f.x_max > f.x_min && f.y_max > f.y_min && r.GetWidth() > 0;
  return f;
}

void GuiViews::Update(const AppState& state) {
  const CalibrationResult* result = state.last_good();
  const bool result_changed = result != built_for_;
  const bool selection_changed = state.selected != built_selected_;
  const bool layout_changed = layout_dirty_;
  const bool pin_changed = state.pin_generation() != built_pin_generation_;  // A/B: A's overlay.
  if (layout_dirty_) {
    PlaceViewports();
    layout_dirty_ = false;
  }
  if (result == nullptr) {
    built_for_ = nullptr;
    return;
  }
  const bool had_scene = scene_.has_value() && camera_set_;
  const Eigen::Vector3d old_center = scene_ ? scene_->sphere_center : Eigen::Vector3d::Zero();
  if (result_changed) Rebuild3D(state, *result);
  if (result_changed || selection_changed) ApplySelection(state, *result, result_changed);
  if (result_changed || layout_changed || pin_changed) RebuildCharts(state, *result);
  if (result_changed || selection_changed || layout_changed) RebuildProfile(state, *result);
  if (!camera_set_) {
    ResetCamera();
  } else if (result_changed && had_scene) {
    Reframe(state, scene_->sphere_center - old_center);
  } else if (layout_changed && framing_ == Framing::kWhole) {
    ResetCamera();
  }
  if (result_changed || selection_changed || layout_changed || pin_changed) rebuilt_ = true;
  if (cloud_.Update(state)) ++scene_version_;
  built_for_ = result;
  built_pin_generation_ = state.pin_generation();
  built_selected_ = state.selected;
  built_generation_ = state.result_generation();
}

void GuiViews::Rebuild3D(const AppState& state, const CalibrationResult& result) {
  ++rebuilds_;
  ++scene_version_;
  // Geometry and numbers only: live_ draws them (ApplySelection, which follows, updates it and
  // the selection's props).
  scene_ = BuildScene(state.session(), result, SceneOptionsFor(-1, false));
  // The first result's scales are the session's (until Rescale).
  if (!(scales_.residual_max_mm > 0)) scales_.residual_max_mm = scene_->residual_max_mm;
  if (!(scales_.center_exaggeration > 0)) scales_.center_exaggeration = scene_->center_exaggeration;
}

void GuiViews::Rescale() {
  scales_ = ViewScales();
  cloud_.Rescale();
  built_for_ = nullptr;  // The next Update rebuilds the scene and the charts at new scales.
}

SceneOptions GuiViews::SceneOptionsFor(int selected, bool only_selected) const {
  SceneOptions so;
  so.residual_max_mm = scales_.residual_max_mm;
  so.center_exaggeration = scales_.center_exaggeration;
  so.selected_sample = selected;
  so.only_selected = only_selected;
  so.font_px = 14;
  so.point_size_px = 3.0;
  so.line_width_px = 2.0;
  // The full scene is drawn by live_; the selection by its own props over it.
  so.props = only_selected;
  so.context = !only_selected;
  so.highlight_selected_arc = only_selected;
  // Framed on the sphere, the selection shows its fan near it (issue 19 #5: the whole fan and
  // its rays shot off the view); the overlay points to the sensor when it is out of view.
  so.selected_patch_margin = 1.6;
  so.fan_rays = false;
  return so;
}

namespace {

// The props of a one-sample selection scene, in a fixed order.
std::vector<vtkProp*> SelectionProps(const Scene& s) {
  std::vector<vtkProp*> props;
  for (const SampleProps& p : s.samples) {
    for (vtkActor* a : {p.arc_highlight.Get(), p.patch_outline.Get(), p.patch.Get()}) {
      if (a != nullptr) props.push_back(a);
    }
  }
  for (const auto& p : s.sensor_frame) props.push_back(p);
  return props;
}

// Makes each prop of `to` show what the matching prop of `from` shows, if both have the same
// kinds of props in the same order; false (nothing changed) if not. Actors take the new data and
// property (not the visibility, the draft's business); labels the new text and position (their
// fonts and colours are fixed by the scene options), so that a text is laid out again only
// when it changes.
bool CopyInto(const std::vector<vtkProp*>& from, const std::vector<vtkProp*>& to) {
  if (from.size() != to.size()) return false;
  for (size_t i = 0; i < from.size(); ++i) {
    if (std::string(from[i]->GetClassName()) != to[i]->GetClassName()) return false;
  }
  for (size_t i = 0; i < from.size(); ++i) {
    if (auto* a = vtkActor::SafeDownCast(from[i])) {
      auto* b = vtkActor::SafeDownCast(to[i]);
      b->GetMapper()->SetInputDataObject(a->GetMapper()->GetInputDataObject(0, 0));
      b->GetProperty()->DeepCopy(a->GetProperty());
    } else if (auto* t = vtkBillboardTextActor3D::SafeDownCast(from[i])) {
      auto* u = vtkBillboardTextActor3D::SafeDownCast(to[i]);
      u->SetInput(t->GetInput());
      u->SetPosition(t->GetPosition());
    } else {
      return false;  // Not reached: a selection scene has only these.
    }
  }
  return true;
}

}  // namespace

void GuiViews::ApplySelection(const AppState& state, const CalibrationResult& result,
                              bool new_scene) {
  ++scene_version_;
  const int sel = state.selected;
  const bool selected = sel >= 0 && sel < static_cast<int>(result.samples.size());
  // The selected sample's whole fan and sensor frame from a one-sample scene, instead of its
  // narrow patch in the merged props: a new selection costs one sample's props, not a scene.
  selection_hidden_ = selected ? sel : -1;
  if (new_scene) {
    live_.Update(*scene_, selection_hidden_);
  } else {
    live_.UpdatePatches(*scene_, selection_hidden_);
  }
  picker_->InitializePickList();
  for (vtkActor* a : live_.Pickable()) picker_->AddPickList(a);
  std::optional<Scene> next;
  if (selected) next = BuildScene(state.session(), result, SceneOptionsFor(sel, true));
  // The props already in the view show the new selection if they can (a new prop costs its
  // first render: buffers, shaders, a text texture); else they are replaced.
  if (selection_ && next && next->samples.size() == selection_->samples.size() &&
      CopyInto(SelectionProps(*next), SelectionProps(*selection_))) {
    // The new scene's numbers with the props in the view (showing it now).
    for (size_t i = 0; i < next->samples.size(); ++i) {
      next->samples[i].patch = selection_->samples[i].patch;
      next->samples[i].patch_outline = selection_->samples[i].patch_outline;
      next->samples[i].arc_highlight = selection_->samples[i].arc_highlight;
    }
    next->sensor_frame = selection_->sensor_frame;
  } else {
    if (selection_) {
      for (vtkProp* p : SelectionProps(*selection_)) {
        view3d_->RemoveViewProp(p);
        view3d_final_->RemoveViewProp(p);
      }
    }
    if (next) {
      for (vtkProp* p : SelectionProps(*next)) {
        view3d_->AddViewProp(p);
        view3d_final_->AddViewProp(p);
      }
    }
  }
  selection_ = std::move(next);
}

void GuiViews::RebuildCharts(const AppState& state, const CalibrationResult& result) {
  ++charts_version_;
  chart_style_.font_px = 13;
  chart_style_.line_width = 1.5f;
  chart_style_.marker_size = 7.0f;
  size_t longest = 1;
  for (const SampleResult& s : result.samples) longest = std::max(longest, s.id.size());
  ChartMargins m =
      DefaultMargins(chart_style_, 0.62 * static_cast<double>(std::min<size_t>(longest, 12)), true);
  // The window draws each chart's title and legend itself (ImGui, above the group names).
  m.top += 2 * chart_style_.font_px + 6;
  // Its legend's rows beyond the first (LayOutLegend from 8 px in to the axes' right end).
  auto legend_room = [&](const SampleChart& c, float box_w) {
    ChartMargins cm = m;
    if (text_width_ && text_line_height_ > 0) {
      const int rows = LegendRows(c.legend, box_w - 8 - static_cast<float>(m.right), text_width_);
      cm.top += std::max(0, rows - 1) * Vtk(text_line_height_ + 2);
    }
    return cm;
  };
  delta_d_ = BuildDeltaDChart(
      result, chart_style_, std::nullopt,
      scales_.delta_d_top_mm > 0 ? std::optional<double>(scales_.delta_d_top_mm) : std::nullopt,
      state.pinned_a());
  scales_.delta_d_top_mm = delta_d_->y_max;
  delta_d_title_ = delta_d_->chart->GetTitle();
  delta_d_->chart->SetTitle("");
  PlaceChart(delta_d_->chart, Vtk(layout_.delta_d.w), Vtk(layout_.delta_d.h),
             legend_room(*delta_d_, layout_.delta_d.w));
  SetCharts(delta_view_.actor, {delta_d_->chart});
  ratio_ = BuildRatioChart(result, chart_style_, state.pinned_a());
  ratio_title_ = ratio_->chart->GetTitle();
  ratio_->chart->SetTitle("");
  PlaceChart(ratio_->chart, Vtk(layout_.ratio.w), Vtk(layout_.ratio.h),
             legend_room(*ratio_, layout_.ratio.w));
  SetCharts(ratio_view_.actor, {ratio_->chart});
  delta_d_frame_ = FrameOf(delta_d_->chart, layout_.delta_d);
  ratio_frame_ = FrameOf(ratio_->chart, layout_.ratio);
}

void GuiViews::RebuildProfile(const AppState& state, const CalibrationResult& result) {
  ++profile_version_;
  profile_view_.actor->GetScene()->ClearItems();
  profile_.reset();
  const int sel = state.selected;
  if (sel < 0 || sel >= static_cast<int>(result.samples.size())) return;
  profile_ = BuildProfileChart(state.session(), result, sel, chart_style_,
                               CalibrationOptions().arc.inlier_threshold_mm);
  // As the report's gallery: the profile with equal axes on top, the residuals below on the
  // same x axis (whose labels only the residuals carry).
  const int w = Vtk(layout_.profile.w), h = Vtk(layout_.profile.h);
  const int f = chart_style_.font_px;
  const ChartMargins base = DefaultMargins(chart_style_, 1.0);
  const int plot_h = h - base.bottom - 2 * f;
  const int resid_h = static_cast<int>(plot_h * 0.26);
  ChartMargins rm = base;
  rm.top = h - base.bottom - resid_h;
  ChartMargins pm = base;
  pm.top = 2 * f;
  if (text_width_ && text_line_height_ > 0) {
    // The window draws the legend above the plot in rows (LayOutLegend from 8 px in), not VTK
    // over its top.
    profile_->profile->SetShowLegend(false);
    const int rows = LegendRows(profile_->legend, layout_.profile.w - 16, text_width_);
    pm.top = std::max(pm.top, Vtk(rows * (text_line_height_ + 2) + 8));
  }
  pm.bottom = base.bottom + resid_h + f;
  PlaceChart(profile_->profile, w, h, pm);
  if (!profile_->data_bounds.isEmpty()) {
    SetEqualAspect(profile_->profile, profile_->data_bounds, w, h, pm);
  }
  vtkAxis* pb = profile_->profile->GetAxis(vtkAxis::BOTTOM);
  pb->SetTitle("");
  pb->SetLabelsVisible(false);
  PlaceChart(profile_->residuals, w, h, rm);
  vtkAxis* rb = profile_->residuals->GetAxis(vtkAxis::BOTTOM);
  rb->SetBehavior(vtkAxis::FIXED);
  rb->SetMinimum(pb->GetMinimum());
  rb->SetMaximum(pb->GetMaximum());
  rb->SetRange(pb->GetMinimum(), pb->GetMaximum());
  SetCharts(profile_view_.actor, {profile_->profile, profile_->residuals});
}

GuiViews::Drawn GuiViews::Current3D() const {
  Drawn d;
  d.layout = layout_version_;
  d.content = scene_version_;
  d.camera_mtime = view3d_->GetActiveCamera()->GetMTime();
  // Not the renderer's MTime: Project() (hover, every frame) sets its world point.
  const IntBox r = Rect3D();
  d.width = r.width();
  d.height = r.height();
  return d;
}

bool GuiViews::BlitImage(vtkRenderWindow* from, const GlRect& src, const GlRect& dst) {
  auto* gl = vtkOpenGLRenderWindow::SafeDownCast(from);
  vtkOpenGLFramebufferObject* image = gl != nullptr ? gl->GetDisplayFramebuffer() : nullptr;
  if (image == nullptr || image->GetFBOIndex() == 0) return false;
  while (glGetError() != GL_NO_ERROR) {
  }
  GLint read = 0;
  glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &read);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, image->GetFBOIndex());
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  const bool scaled = src.w != dst.w || src.h != dst.h;
  glBlitFramebuffer(src.x, src.y, src.x + src.w, src.y + src.h, dst.x, dst.y, dst.x + dst.w,
                    dst.y + dst.h, GL_COLOR_BUFFER_BIT, scaled ? GL_LINEAR : GL_NEAREST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, static_cast<GLuint>(read));
  return glGetError() == GL_NO_ERROR;
}

GuiViews::Render3D GuiViews::Needed3D(bool force, std::chrono::steady_clock::time_point now) const {
  const IntBox r = Rect3D();
  if (r.width() < 2 || r.height() < 2) return Render3D::kNone;
  if (force) return Render3D::kFinal;
  const Drawn current = Current3D();
  const bool changed = !part3d_.drawn || !(*part3d_.drawn == current);
  // A draft for every change, then once nothing changed for still_delay after the last draft
  // and no interaction is going on, the final image (full resolution, FXAA), which is kept
  // until the next change.
  if (changed) return Render3D::kDraft;
  const bool still = !interactive_ && !dragging() &&
                     std::chrono::duration<double>(now - last_change_).count() >= still_delay_s_;
  return !final3d_ && still ? Render3D::kFinal : Render3D::kNone;
}

bool GuiViews::RenderView3D(bool final_image, bool whole) {
  if (!final_image) {
    // Drafts leave out the translucent fan patches and the arc points: with llvmpipe they are
    // most of a frame (overdraw, sphere impostors), the more so zoomed in on a selection (a
    // draft with them took 30 ms of VTK in the window, 10 ms without). Outlines, arcs, glyphs
    // and the sphere show the geometry and the status colours while the camera turns, a
    // slider is held or samples are stepped through; the final image has everything.
    strips_done_ = 0;
    SetDraftVisibility(false);
    window3d_->Render();
    SetDraftVisibility(true);
    final3d_ = false;
    drawn_reduction_ = kDraftReduction;
    image3d_width_ = window3d_->GetSize()[0];
    image3d_height_ = window3d_->GetSize()[1];
    part3d_.drawn = Current3D();  // After the render, which may touch the clipping range.
    last_change_ = std::chrono::steady_clock::now();
    return true;
  }
  // The final image, whole or in final_strips_ horizontal strips, one a frame, each rendered
  // with the whole view's projection remapped to the strip (the same pixels, but for FXAA a
  // few pixels from the strips' edges); the draft is shown until the last strip is done.
  const int w = window3d_final_->GetSize()[0], h = window3d_final_->GetSize()[1];
  const int n = whole ? 1 : final_strips();
  if (whole) strips_done_ = 0;
  if (strips_done_ == 0) final_camera_->DeepCopy(view3d_->GetActiveCamera());
  const int strip_h = (h + n - 1) / n;
  // Rows from the top; the last strip is as high as the others, over the one before it.
  const int top = std::min(strips_done_ * strip_h, h - strip_h);
  SetViewport(view3d_final_,
              {0, static_cast<float>(top), static_cast<float>(w), static_cast<float>(strip_h)}, w,
              h);
  if (n > 1) {
    // Clip y of the strip, rows [top, top + strip_h), to [-1, 1].
    const double y0 = 1.0 - 2.0 * (top + strip_h) / h, y1 = 1.0 - 2.0 * top / h;
    vtkNew<vtkMatrix4x4> remap;
    remap->SetElement(1, 1, 2.0 / (y1 - y0));
    remap->SetElement(1, 3, -(y0 + y1) / (y1 - y0));
    vtkNew<vtkMatrix4x4> projection;
    vtkMatrix4x4::Multiply4x4(remap,
                              view3d_->GetActiveCamera()->GetProjectionTransformMatrix(
                                  static_cast<double>(w) / std::max(1, h), -1.0, 1.0),
                              projection);
    final_camera_->SetExplicitProjectionTransformMatrix(projection);
    final_camera_->UseExplicitProjectionTransformMatrixOn();
  } else {
    final_camera_->UseExplicitProjectionTransformMatrixOff();
  }
  bar_final_->SetDraw(strips_done_ == n - 1);
  window3d_final_->Render();
  bar_final_->SetDraw(1);
  if (++strips_done_ < n) return false;
  strips_done_ = 0;
  final3d_ = true;
  drawn_reduction_ = 1;
  image3d_width_ = w;
  image3d_height_ = h;
  part3d_.drawn = Current3D();
  return true;
}

std::vector<int> GuiViews::final_seams() const {
  const int h = window3d_final_->GetSize()[1], n = final_strips();
  const int strip_h = (h + n - 1) / n;
  std::vector<int> seams;
  for (int k = 1; k < n; ++k) seams.push_back(std::min(k * strip_h, h - strip_h));
  return seams;
}

bool GuiViews::settled() const {
  if (Needed3D(false, std::chrono::steady_clock::now()) != Render3D::kNone) return false;
  const bool interacting = interactive_ || dragging();
  for (const ChartView* v : {&delta_view_, &ratio_view_, &profile_view_}) {
    if (v->Stale(layout_, layout_version_, interacting)) return false;
  }
  return true;
}

bool GuiViews::ChartView::Stale(const ViewLayout& layout, unsigned long layout_version,
                                bool interacting) const {
  const Drawn current = Current(layout, layout_version);
  if (current.width < 2 || current.height < 2) return false;
  const bool same = part.drawn && *part.drawn == current;
  return !same || (!part.settled && !interacting);
}

void ForEachScissor(const std::vector<IntBox>* clip, int height,
                    const std::function<void()>& draw) {
  const GLboolean scissor = glIsEnabled(GL_SCISSOR_TEST);
  GLint box[4];
  glGetIntegerv(GL_SCISSOR_BOX, box);
  if (clip == nullptr) {
    glDisable(GL_SCISSOR_TEST);
    draw();
  } else {
    glEnable(GL_SCISSOR_TEST);
    for (const IntBox& b : *clip) {
      if (b.empty()) continue;
      glScissor(b.x0, height - b.y1, b.width(), b.height());
      draw();
    }
  }
  glScissor(box[0], box[1], box[2], box[3]);
  if (scissor) {
    glEnable(GL_SCISSOR_TEST);
  } else {
    glDisable(GL_SCISSOR_TEST);
  }
}

void GuiViews::ClearToBackground(const std::vector<IntBox>* clip, int height) {
  glClearColor(static_cast<float>(kPageBackground[0]), static_cast<float>(kPageBackground[1]),
               static_cast<float>(kPageBackground[2]), 1.0f);
  ForEachScissor(clip, height, [] { glClear(GL_COLOR_BUFFER_BIT); });
}

IntBox GuiViews::BoxOf(const GlRect& r) const {
  return {r.x, layout_.height - r.y - r.h, r.x + r.w, layout_.height - r.y};
}

bool GuiViews::Render(bool force) {
  const bool rendered = RenderParts(force);
  Compose();
  return rendered;
}

bool GuiViews::RenderParts(bool force) {
  const auto t0 = std::chrono::steady_clock::now();
  last_work_.clear();
  auto did = [this](const char* what) {
    last_work_ += std::string(last_work_.empty() ? "" : "+") + what;
  };
  // What is out of date, and since when.
  const bool interacting = interactive_ || dragging();
  ChartView* views[] = {&delta_view_, &ratio_view_, &profile_view_};
  bool stale[3] = {false, false, false};
  for (int k = 0; k < 3; ++k) {
    ChartView& v = *views[k];
    const Drawn current = v.Current(layout_, layout_version_);
    stale[k] = current.width >= 2 && current.height >= 2 &&
               (force || v.Stale(layout_, layout_version_, interacting));
    if (!stale[k]) v.part.pending_since.reset();
    if (stale[k] && !v.part.pending_since) v.part.pending_since = t0;
  }
  const Render3D need3d = Needed3D(force, t0);
  if (need3d == Render3D::kNone) part3d_.pending_since.reset();
  if (need3d != Render3D::kNone && !part3d_.pending_since) part3d_.pending_since = t0;

  // Render: everything when forced, else the view out of date for the longest (3D first
  // among equals).
  int chosen = -2;  // -1: the 3D view; 0..2: views[k].
  const bool defer = !force && rebuilt_ && !deferred_;
  deferred_ = defer;
  rebuilt_ = false;
  if (!force && !defer) {
    std::optional<std::chrono::steady_clock::time_point> oldest;
    if (need3d != Render3D::kNone) {
      chosen = -1;
      oldest = part3d_.pending_since;
    }
    for (int k = 0; k < 3; ++k) {
      if (stale[k] && (!oldest || *views[k]->part.pending_since < *oldest)) {
        chosen = k;
        oldest = views[k]->part.pending_since;
      }
    }
  }
  bool rendered_chart[3] = {false, false, false};
  for (int k = 0; k < 3; ++k) {
    if (!stale[k] || !(force || chosen == k)) continue;
    rendered_chart[k] = true;
    ChartView& v = *views[k];
    const Drawn current = v.Current(layout_, layout_version_);
    v.part.settled = v.part.drawn && *v.part.drawn == current;
    v.window->Render();
    v.part.drawn = current;
    v.part.pending_since.reset();
    did(v.name);
  }
  const bool rendered3d = need3d != Render3D::kNone && (force || chosen == -1);
  bool shown3d_changed = false;
  if (rendered3d) {
    shown3d_changed = RenderView3D(need3d == Render3D::kFinal, force);
    part3d_.pending_since.reset();
    did(need3d == Render3D::kFinal ? "final" : "draft");
  }

  // What changed on screen: the views rendered, or all after a layout change.
  changed_.clear();
  const bool relaid = composed_layout_ != layout_version_;
  composed_layout_ = layout_version_;
  const IntBox r = Rect3D();
  if (relaid || shown3d_changed) changed_.push_back(r);
  for (int k = 0; k < 3; ++k) {
    if (relaid || rendered_chart[k]) {
      changed_.push_back(BoxOf(ToGl(layout_.*(views[k]->rect), layout_.height)));
    }
  }
  const bool rendered = !last_work_.empty();
  if (rendered) {
    last_render_ms_ =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ++renders_;
  } else {
    ++blits_;
    last_work_ = "blit";
  }
  return rendered;
}

void GuiViews::Compose(const std::vector<IntBox>* clip) const {
  // The background, for any gap between the views (the panels cover the rest, and with
  // llvmpipe every copied pixel costs), then each view's last image, scaled to its rectangle
  // if it was drawn at another size.
  ClearToBackground(clip, layout_.height);
  ForEachScissor(clip, layout_.height, [this] {
    for (const ChartView* v : {&delta_view_, &ratio_view_, &profile_view_}) {
      const GlRect rect = ToGl(layout_.*(v->rect), layout_.height);
      if (!v->part.drawn || rect.w < 2 || rect.h < 2) continue;
      BlitImage(v->window, {0, 0, v->part.drawn->width, v->part.drawn->height}, rect);
    }
    const IntBox r = Rect3D();
    if (part3d_.drawn && r.width() >= 2 && r.height() >= 2) {
      BlitImage(final3d_ ? window3d_final_.Get() : window3d_.Get(),
                {0, 0, image3d_width_, image3d_height_},
                {r.x0, layout_.height - r.y1, r.width(), r.height()});
    }
  });
}

void GuiViews::ResetCamera() {
  if (!scene_) return;
  const double aspect = layout_.view3d.h > 0 ? layout_.view3d.w / layout_.view3d.h : 1.6;
  // Framed on the sphere and the arcs (issue 19 #5): not on the patches, a selected sample's
  // sensor and fan, or whatever else is far away and would shrink the sphere to a few pixels.
  FrameCameraOn(*scene_, scene_->focus_points, aspect, view3d_, FreeTop(), kFreeBottom);
  camera_set_ = true;
  framing_ = Framing::kWhole;
}

double GuiViews::FreeTop() const {
  if (!(layout_.view3d.h > 0)) return 0.12;
  return std::clamp(header_px_ / layout_.view3d.h + 0.02, 0.02, 0.4);
}

void GuiViews::SetHeaderHeight(float px) {
  if (std::abs(px - header_px_) < 0.5f) return;
  header_px_ = px;
  if (camera_set_ && framing_ == Framing::kWhole) ResetCamera();
}

bool GuiViews::SphereInView() const {
  if (!scene_) return false;
  vtkCamera* cam = view3d_->GetActiveCamera();
  double dop[3], up[3];
  cam->GetDirectionOfProjection(dop);
  cam->GetViewUp(up);
  const Eigen::Vector3d d(dop[0], dop[1], dop[2]), u0(up[0], up[1], up[2]);
  const Eigen::Vector3d right = d.cross(u0).normalized(), u = right.cross(d).normalized();
  const Eigen::Vector3d c = scene_->sphere_center;
  const double R = scene_->sphere_radius_mm;
  const PixelRect& v = layout_.view3d;
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(c), Eigen::Vector3d(c + R * right), Eigen::Vector3d(c - R * right),
        Eigen::Vector3d(c + R * u), Eigen::Vector3d(c - R * u)}) {
    float x = 0, y = 0;
    if (!Project(p, &x, &y)) return false;
    if (x < v.x || x > v.x + v.w || y < v.y + header_px_ || y > v.y + v.h) return false;
  }
  return true;
}

void GuiViews::Reframe(const AppState& state, const Eigen::Vector3d& moved) {
  switch (framing_) {
    case Framing::kWhole:
      ResetCamera();
      return;
    case Framing::kSample:
      FrameSample(state, framed_sample_);
      return;
    case Framing::kAlongPlane:
      LookAlongLaserPlane(state);
      return;
    case Framing::kFacePlane:
      FaceLaserPlane(state);
      return;
    case Framing::kOperator:
      break;
  }
  // The operator's camera follows the sphere, and frames it again if it left the view.
  vtkCamera* cam = view3d_->GetActiveCamera();
  double f[3], p[3];
  cam->GetFocalPoint(f);
  cam->GetPosition(p);
  cam->SetFocalPoint(f[0] + moved.x(), f[1] + moved.y(), f[2] + moved.z());
  cam->SetPosition(p[0] + moved.x(), p[1] + moved.y(), p[2] + moved.z());
  view3d_->ResetCameraClippingRange();
  if (!SphereInView()) {
    const double aspect = layout_.view3d.h > 0 ? layout_.view3d.w / layout_.view3d.h : 1.6;
    FrameAlongView(scene_->focus_points, aspect, view3d_, FreeTop(), kFreeBottom);
  }
}

namespace {
// The selection, or the first sample with an arc.
int PlaneSample(const AppState& state, const CalibrationResult& r) {
  if (state.selected >= 0 && state.selected < static_cast<int>(r.samples.size())) {
    return state.selected;
  }
  for (size_t i = 0; i < r.samples.size(); ++i) {
    if (r.samples[i].arc.ok) return static_cast<int>(i);
  }
  return r.samples.empty() ? -1 : 0;
}

void PlaceCamera(vtkRenderer* renderer, const Eigen::Vector3d& focal,
                 const Eigen::Vector3d& direction, const Eigen::Vector3d& up, double extent) {
  vtkCamera* cam = renderer->GetActiveCamera();
  const double half = 0.5 * cam->GetViewAngle() * 3.14159265358979 / 180.0;
  const double dist = extent / std::tan(half);
  const Eigen::Vector3d pos = focal - direction.normalized() * dist;
  cam->SetFocalPoint(focal.x(), focal.y(), focal.z());
  cam->SetPosition(pos.x(), pos.y(), pos.z());
  cam->SetViewUp(up.x(), up.y(), up.z());
  cam->OrthogonalizeViewUp();
  renderer->ResetCameraClippingRange();
}
}  // namespace

void GuiViews::LookAlongLaserPlane(const AppState& state) {
  const CalibrationResult* r = state.last_good();
  const int i = r ? PlaneSample(state, *r) : -1;
  if (i < 0) return;
  const Eigen::Isometry3d T = BaseFromSensor(state.session(), *r, i);
  const Eigen::Vector3d beam = T.linear().col(state.session().profile_axes[1]);
  const Eigen::Vector3d normal = T.linear().col(state.session().NormalAxis());
  // The camera in the plane (issue 19 #4: looking at the sphere centre, off the plane, showed
  // the plane as a quad): at the sphere centre's foot in the plane.
  const Eigen::Vector3d c = r->solution.sphere_center;
  const Eigen::Vector3d foot = c - (c - T.translation()).dot(normal) * normal;
  PlaceCamera(view3d_, foot, beam, normal, 2.2 * r->solution.sphere_radius);
  framing_ = Framing::kAlongPlane;
  framed_sample_ = i;
}

void GuiViews::FaceLaserPlane(const AppState& state) {
  const CalibrationResult* r = state.last_good();
  const int i = r ? PlaneSample(state, *r) : -1;
  if (i < 0) return;
  const Eigen::Isometry3d T = BaseFromSensor(state.session(), *r, i);
  const Eigen::Vector3d beam = T.linear().col(state.session().profile_axes[1]);
  const Eigen::Vector3d normal = T.linear().col(state.session().NormalAxis());
  PlaceCamera(view3d_, r->solution.sphere_center, normal, -beam, 2.2 * r->solution.sphere_radius);
  framing_ = Framing::kFacePlane;
  framed_sample_ = i;
}

void GuiViews::FrameSample(const AppState& state, int sample) {
  const CalibrationResult* r = state.last_good();
  if (r == nullptr || sample < 0 || sample >= static_cast<int>(r->samples.size())) return;
  const SampleResult& s = r->samples[sample];
  const Eigen::Isometry3d T = BaseFromSensor(state.session(), *r, sample);
  const double R = r->solution.sphere_radius;
  const Eigen::Vector3d focal = s.arc.ok
                                    ? Eigen::Vector3d(T * state.session().SensorPoint(s.arc.center))
                                    : r->solution.sphere_center;
  vtkCamera* cam = view3d_->GetActiveCamera();
  double dop[3];
  cam->GetDirectionOfProjection(dop);
  double up[3];
  cam->GetViewUp(up);
  PlaceCamera(view3d_, focal, Eigen::Vector3d(dop[0], dop[1], dop[2]),
              Eigen::Vector3d(up[0], up[1], up[2]), 1.6 * std::max(s.arc.radius, 0.5 * R));
  framing_ = Framing::kSample;
  framed_sample_ = sample;
}

void GuiViews::MouseDown(int button, float x, float y, bool ctrl, bool shift) {
  if (!layout_.view3d.Contains(x, y) || drag_button_ >= 0) return;
  drag_button_ = button;
  framing_ = Framing::kOperator;
  int dx = 0, dy = 0;
  ToDisplay3D(x, y, &dx, &dy);
  interactor_->SetEventInformation(dx, dy, ctrl ? 1 : 0, shift ? 1 : 0);
  if (button == 0) interactor_->LeftButtonPressEvent();
  if (button == 1) interactor_->RightButtonPressEvent();
  if (button == 2) interactor_->MiddleButtonPressEvent();
}

void GuiViews::MouseMove(float x, float y) {
  if (drag_button_ < 0) return;
  int dx = 0, dy = 0;
  ToDisplay3D(x, y, &dx, &dy);
  interactor_->SetEventInformation(dx, dy, interactor_->GetControlKey(),
                                   interactor_->GetShiftKey());
  interactor_->MouseMoveEvent();
  view3d_->ResetCameraClippingRange();
}

void GuiViews::MouseUp(int button, float x, float y) {
  if (button != drag_button_) return;
  int dx = 0, dy = 0;
  ToDisplay3D(x, y, &dx, &dy);
  interactor_->SetEventInformation(dx, dy, interactor_->GetControlKey(),
                                   interactor_->GetShiftKey());
  if (button == 0) interactor_->LeftButtonReleaseEvent();
  if (button == 1) interactor_->RightButtonReleaseEvent();
  if (button == 2) interactor_->MiddleButtonReleaseEvent();
  drag_button_ = -1;
}

void GuiViews::MouseWheel(float steps, float x, float y) {
  if (!layout_.view3d.Contains(x, y) || steps == 0) return;
  framing_ = Framing::kOperator;
  vtkCamera* cam = view3d_->GetActiveCamera();
  cam->Dolly(std::pow(1.1, steps));
  view3d_->ResetCameraClippingRange();
}

bool GuiViews::Project(const Eigen::Vector3d& p, float* x, float* y) const {
  view3d_->SetWorldPoint(p.x(), p.y(), p.z(), 1.0);
  view3d_->WorldToDisplay();
  double d[3];
  view3d_->GetDisplayPoint(d);
  if (d[2] < 0 || d[2] > 1) return false;
  const IntBox r = Rect3D();
  const int* size = window3d_->GetSize();
  const double sx = static_cast<double>(r.width()) / std::max(1, size[0]);
  const double sy = static_cast<double>(r.height()) / std::max(1, size[1]);
  *x = static_cast<float>(r.x0 + d[0] * sx);
  *y = static_cast<float>(r.y0 + r.height() - d[1] * sy);
  return true;
}

int GuiViews::SampleAt(const AppState& state, float x, float y, bool exact) {
  if (!scene_ || state.last_good() == nullptr) return -1;
  const std::pair<const ChartFrame*, const SampleChart*> charts[] = {
      {&delta_d_frame_, delta_d_ ? static_cast<const SampleChart*>(&*delta_d_) : nullptr},
      {&ratio_frame_, ratio_ ? static_cast<const SampleChart*>(&*ratio_) : nullptr}};
  for (const auto& [f, chart] : charts) {
    if (!f->valid || chart == nullptr || !f->axes.Contains(x, y)) continue;
    const double xd = f->PixelToX(x);
    int best = -1;
    double best_d = 0.5;
    for (size_t i = 0; i < chart->axis.x.size(); ++i) {
      const double d = std::abs(chart->axis.x[i] - xd);
      if (d < best_d) {
        best_d = d;
        best = static_cast<int>(i);
      }
    }
    return best;
  }
  if (!layout_.view3d.Contains(x, y)) return -1;
  // Centre glyphs first: they sit inside the sphere and would lose to arcs in front of them.
  int best = -1;
  float best_d2 = 10.0f * 10.0f;
  for (const SampleProps& s : scene_->samples) {
    if (!s.has_arc) continue;
    float px, py;
    if (!Project(s.center_drawn, &px, &py)) continue;
    const float d2 = (px - x) * (px - x) + (py - y) * (py - y);
    if (d2 < best_d2) {
      best_d2 = d2;
      best = s.index;
    }
  }
  if (best >= 0 || !exact) return best;
  int dx = 0, dy = 0;
  ToDisplay3D(x, y, &dx, &dy);
  if (picker_->Pick(dx, dy, 0.0, view3d_) == 0) return -1;
  return live_.SampleOf(picker_->GetViewProp(), picker_->GetCellId());
}

}  // namespace spherecal
