// GuiViews' camera (framings, the trackball), picking and projection.
#include <algorithm>
#include <cmath>

#include <vtkCamera.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkProp.h>
#include <vtkRenderer.h>

#include "app/gui/app_state.h"
#include "app/gui/gui_views.h"

namespace spherecal {

CameraAxes ScreenAxes(vtkCamera* camera) {
  double dop[3], up[3];
  camera->GetDirectionOfProjection(dop);
  camera->GetViewUp(up);
  CameraAxes a;
  a.forward = Eigen::Vector3d(dop[0], dop[1], dop[2]);
  a.right = a.forward.cross(Eigen::Vector3d(up[0], up[1], up[2])).normalized();
  a.up = a.right.cross(a.forward).normalized();
  return a;
}

void GuiViews::ResetCamera() {
  if (!scene_) return;
  const double aspect = layout_.view3d.h > 0 ? layout_.view3d.w / layout_.view3d.h : 1.6;
  // Framed on the sphere and the arcs (issue 19 #5): not on the patches, a selected sample's
  // sensor and fan, or whatever else is far away and would shrink the sphere to a few pixels.
  FrameCameraOn(*scene_, scene_->focus_points, aspect, view3d_.renderer(), FreeTop(), kFreeBottom);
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
  const CameraAxes axes = ScreenAxes(view3d_.renderer()->GetActiveCamera());
  const Eigen::Vector3d &right = axes.right, &u = axes.up;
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
  vtkCamera* cam = view3d_.renderer()->GetActiveCamera();
  double f[3], p[3];
  cam->GetFocalPoint(f);
  cam->GetPosition(p);
  cam->SetFocalPoint(f[0] + moved.x(), f[1] + moved.y(), f[2] + moved.z());
  cam->SetPosition(p[0] + moved.x(), p[1] + moved.y(), p[2] + moved.z());
  view3d_.renderer()->ResetCameraClippingRange();
  if (!SphereInView()) {
    const double aspect = layout_.view3d.h > 0 ? layout_.view3d.w / layout_.view3d.h : 1.6;
    FrameAlongView(scene_->focus_points, aspect, view3d_.renderer(), FreeTop(), kFreeBottom);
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
  PlaceCamera(view3d_.renderer(), foot, beam, normal, 2.2 * r->solution.sphere_radius);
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
  PlaceCamera(view3d_.renderer(), r->solution.sphere_center, normal, -beam,
              2.2 * r->solution.sphere_radius);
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
  vtkCamera* cam = view3d_.renderer()->GetActiveCamera();
  double dop[3];
  cam->GetDirectionOfProjection(dop);
  double up[3];
  cam->GetViewUp(up);
  PlaceCamera(view3d_.renderer(), focal, Eigen::Vector3d(dop[0], dop[1], dop[2]),
              Eigen::Vector3d(up[0], up[1], up[2]), 1.6 * std::max(s.arc.radius, 0.5 * R));
  framing_ = Framing::kSample;
  framed_sample_ = sample;
}

void GuiViews::MouseDown(int button, float x, float y, bool ctrl, bool shift) {
  if (!layout_.view3d.Contains(x, y) || drag_button_ >= 0) return;
  drag_button_ = button;
  framing_ = Framing::kOperator;
  int dx = 0, dy = 0;
  view3d_.ToDisplay(x, y, &dx, &dy);
  interactor_->SetEventInformation(dx, dy, ctrl ? 1 : 0, shift ? 1 : 0);
  if (button == 0) interactor_->LeftButtonPressEvent();
  if (button == 1) interactor_->RightButtonPressEvent();
  if (button == 2) interactor_->MiddleButtonPressEvent();
}

void GuiViews::MouseMove(float x, float y) {
  if (drag_button_ < 0) return;
  int dx = 0, dy = 0;
  view3d_.ToDisplay(x, y, &dx, &dy);
  interactor_->SetEventInformation(dx, dy, interactor_->GetControlKey(),
                                   interactor_->GetShiftKey());
  interactor_->MouseMoveEvent();
  view3d_.renderer()->ResetCameraClippingRange();
}

void GuiViews::MouseUp(int button, float x, float y) {
  if (button != drag_button_) return;
  int dx = 0, dy = 0;
  view3d_.ToDisplay(x, y, &dx, &dy);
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
  vtkCamera* cam = view3d_.renderer()->GetActiveCamera();
  cam->Dolly(std::pow(1.1, steps));
  view3d_.renderer()->ResetCameraClippingRange();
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
  vtkIdType cell = -1;
  const vtkProp* prop = view3d_.Pick(x, y, &cell);
  return prop != nullptr ? live_.SampleOf(prop, cell) : -1;
}

}  // namespace spherecal
