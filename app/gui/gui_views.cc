#include "app/gui/gui_views.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <vtkActor.h>
#include <vtkAxis.h>
#include <vtkBillboardTextActor3D.h>
#include <vtkCamera.h>
#include <vtkContextActor.h>
#include <vtkContextScene.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkMapper.h>
#include <vtkOpenGLRenderWindow.h>
#include <vtkProp.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>

#include "app/gui/app_state.h"
#include "app/gui/compositor.h"
#include "app/gui/overlay_layout.h"
#include "views/style.h"

namespace spherecal {
namespace {

int Vtk(float v) { return static_cast<int>(std::lround(v)); }

}  // namespace

GuiViews::GuiViews(vtkRenderWindow* window) : window_(window) {
  // Every view has a render window of its own; Compose() puts the window's image together from
  // their framebuffers.
  if (auto* gl = vtkOpenGLRenderWindow::SafeDownCast(window_)) gl->SetFrameBlitModeToNoBlit();
  // The charts: one entry each, composed before the 3D view (in a frame's choice the 3D view
  // comes first among equals: rank 0).
  const std::pair<const char*, PixelRect ViewLayout::*> charts[kChartCount] = {
      {"delta_d", &ViewLayout::delta_d},
      {"ratio", &ViewLayout::ratio},
      {"profile", &ViewLayout::profile}};
  for (const auto& [name, rect] : charts) {
    charts_.push_back({std::make_unique<ChartView>(name), rect});
  }
  int rank = 1;
  for (ChartEntry& c : charts_) scheduler_.Add(c.view.get(), rank++);
  scheduler_.Add(&view3d_, 0);
  // The merged samples: fan patches and arc points are left out of drafts (with a software
  // rasterizer they are most of a frame: overdraw, sphere impostors, the more so zoomed in on
  // a selection); outlines, arcs, glyphs and the sphere show the geometry and the status
  // colours while the camera turns. Points and arcs are what a click picks.
  view3d_.AddProp(live_.points(), {/*in_drafts=*/false, /*pickable=*/true, false});
  view3d_.AddProp(live_.arcs(), {true, /*pickable=*/true, false});
  view3d_.AddProp(live_.centers());
  view3d_.AddProp(live_.outlines());
  view3d_.AddProp(live_.patches(), {/*in_drafts=*/false, false, false});
  view3d_.AddProp(live_.sphere());
  view3d_.AddProp(live_.residual_bar(), {true, false, /*overlay=*/true});
  // The base axes triad is the window's overlay (GuiApp draws it with ImGui from the camera):
  // a renderer of its own here cleared a white box over the scene (issue 19 #4).
  // The base-frame cloud (C): its points and bar, registered like the props above.
  cloud_.AddTo(&view3d_, {live_.points(), live_.patches(), live_.outlines(), live_.arcs()},
               live_.residual_bar());
  interactor_ = vtkSmartPointer<vtkGenericRenderWindowInteractor>::New();
  interactor_->SetRenderWindow(view3d_.interaction_window());
  interactor_->EnableRenderOff();  // The frame loop renders, once a frame.
  // Takes mouse events from now on (else only after the draft window's first render, which a
  // first frame forced final does not do).
  interactor_->Initialize();
  vtkNew<vtkInteractorStyleTrackballCamera> style;
  style->SetDefaultRenderer(view3d_.renderer());
  interactor_->SetInteractorStyle(style);
  SetFramePath(CurrentFramePath());
}

GuiViews::~GuiViews() {
  if (interactor_) interactor_->SetRenderWindow(nullptr);
  // Free the views' GL objects in their context (the main window's).
  window_->MakeCurrent();
  view3d_.Finalize();
  for (ChartEntry& c : charts_) c.view->Finalize();
  if (auto* gl = vtkOpenGLRenderWindow::SafeDownCast(window_))
    gl->SetFrameBlitModeToBlitToCurrent();
}

void GuiViews::SetFramePath(FramePath path) {
  scheduler_.SetPath(path);
  view3d_.SetPath(path);
}

void GuiViews::SetLayout(const ViewLayout& layout) {
  if (layout == layout_) return;
  layout_ = layout;
  layout_dirty_ = true;
}

void GuiViews::PlaceViewports() {
  ++layout_version_;
  view3d_.Place(Rect3D(), layout_.height, layout_version_);
  const int* size = view3d_.interaction_window()->GetSize();
  interactor_->UpdateSize(size[0], size[1]);
  for (ChartEntry& c : charts_) c.view->Place(layout_.*(c.rect), layout_.height, layout_version_);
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
  const bool result_changed = result != built_for_.get();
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
  if (result_changed || selection_changed || layout_changed || pin_changed) {
    scheduler_.NoteRebuilt();
  }
  if (cloud_.Update(state)) view3d_.ContentChanged();
  built_for_ = state.last_good_shared();
  built_pin_generation_ = state.pin_generation();
  built_selected_ = state.selected;
}

void GuiViews::Rebuild3D(const AppState& state, const CalibrationResult& result) {
  ++rebuilds_;
  view3d_.ContentChanged();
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
  view3d_.ContentChanged();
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
      for (vtkProp* p : SelectionProps(*selection_)) view3d_.RemoveProp(p);
    }
    if (next) {
      // The selection's fan patch, like the scene's, is left out of drafts.
      std::vector<vtkProp*> patches;
      for (const SampleProps& p : next->samples) patches.push_back(p.patch);
      for (vtkProp* p : SelectionProps(*next)) {
        ProgressiveView3D::PropOptions o;
        o.in_drafts = std::find(patches.begin(), patches.end(), p) == patches.end();
        view3d_.AddProp(p, o);
      }
    }
  }
  selection_ = std::move(next);
}

void GuiViews::RebuildCharts(const AppState& state, const CalibrationResult& result) {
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
  chart(kDeltaD).SetCharts({delta_d_->chart});
  ratio_ = BuildRatioChart(result, chart_style_, state.pinned_a());
  ratio_title_ = ratio_->chart->GetTitle();
  ratio_->chart->SetTitle("");
  PlaceChart(ratio_->chart, Vtk(layout_.ratio.w), Vtk(layout_.ratio.h),
             legend_room(*ratio_, layout_.ratio.w));
  chart(kRatio).SetCharts({ratio_->chart});
  delta_d_frame_ = FrameOf(delta_d_->chart, layout_.delta_d);
  ratio_frame_ = FrameOf(ratio_->chart, layout_.ratio);
}

void GuiViews::RebuildProfile(const AppState& state, const CalibrationResult& result) {
  chart(kProfile).SetCharts({});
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
  chart(kProfile).SetCharts({profile_->profile, profile_->residuals});
}

void GuiViews::ClearToBackground(const std::vector<IntBox>* clip, int height) {
  spherecal::ClearToBackground(clip, height);
}

bool GuiViews::Render(bool force) {
  const bool rendered = RenderParts(force);
  Compose();
  return rendered;
}

bool GuiViews::RenderParts(bool force) {
  const bool relaid = composed_layout_ != layout_version_;
  composed_layout_ = layout_version_;
  return scheduler_.Step(force, interactive_ || dragging(), relaid, ViewClock::now());
}

void GuiViews::Compose(const std::vector<IntBox>* clip) const {
  PresentViews(scheduler_.views(), clip, layout_.height);
}

bool GuiViews::settled() const {
  return scheduler_.Settled(interactive_ || dragging(), ViewClock::now());
}

}  // namespace spherecal
