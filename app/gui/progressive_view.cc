#include "app/gui/progressive_view.h"

#include <algorithm>
#include <cmath>

#include <vtkCamera.h>
#include <vtkCellPicker.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkProp.h>
#include <vtkRenderer.h>

#include "app/gui/chart_view.h"

namespace spherecal {
namespace {

// `r`'s viewport: rectangle `p` (pixels, origin top left) of a window `width` x `height`.
void SetViewport(vtkRenderer* r, const PixelRect& p, int width, int height) {
  const double w = std::max(1, width), h = std::max(1, height);
  const double x0 = std::clamp(p.x / w, 0.0, 1.0), x1 = std::clamp((p.x + p.w) / w, 0.0, 1.0);
  const double y0 = std::clamp(1.0 - (p.y + p.h) / h, 0.0, 1.0);
  const double y1 = std::clamp(1.0 - p.y / h, 0.0, 1.0);
  r->SetViewport(x0, y0, std::max(x1, x0 + 1e-3), std::max(y1, y0 + 1e-3));
  r->SetDraw(p.w >= 2 && p.h >= 2 ? 1 : 0);
}

}  // namespace

ProgressiveView3D::ProgressiveView3D() {
  draft_window_ = NewViewWindow();
  final_window_ = NewViewWindow();
  draft_renderer_ = NewViewRenderer(draft_window_, true);
  final_renderer_ = NewViewRenderer(final_window_, true);
  // The final image is rendered in strips, each with its own projection: its camera is a copy
  // of the view's, and the overlays (placed in their renderer's viewport) are drawn over it by
  // a renderer of their own.
  final_window_->SetNumberOfLayers(2);
  final_camera_ = vtkSmartPointer<vtkCamera>::New();
  final_renderer_->SetActiveCamera(final_camera_);
  final_renderer_->SetUseFXAA(true);
  final_overlay_ = vtkSmartPointer<vtkRenderer>::New();
  final_overlay_->SetLayer(1);
  final_overlay_->SetPreserveColorBuffer(1);
  final_overlay_->SetInteractive(0);
  final_window_->AddRenderer(final_overlay_);
  picker_ = vtkSmartPointer<vtkCellPicker>::New();
  picker_->SetTolerance(0.004);
  picker_->PickFromListOn();
}

ProgressiveView3D::~ProgressiveView3D() = default;

void ProgressiveView3D::Finalize() {
  draft_window_->Finalize();
  final_window_->Finalize();
}

void ProgressiveView3D::AddProp(vtkProp* prop, PropOptions options) {
  if (options.overlay) {
    draft_renderer_->AddViewProp(prop);
    final_overlay_->AddViewProp(prop);
  } else {
    draft_renderer_->AddViewProp(prop);
    final_renderer_->AddViewProp(prop);
  }
  if (options.pickable) picker_->AddPickList(prop);
  props_.push_back({prop, options, prop->GetVisibility()});
  ContentChanged();
}

void ProgressiveView3D::RemoveProp(vtkProp* prop) {
  for (vtkRenderer* r : {draft_renderer_.Get(), final_renderer_.Get(), final_overlay_.Get()}) {
    r->RemoveViewProp(prop);
  }
  picker_->DeletePickList(prop);
  props_.erase(std::remove_if(props_.begin(), props_.end(),
                              [prop](const Registered& r) { return r.prop == prop; }),
               props_.end());
  ContentChanged();
}

std::vector<vtkProp*> ProgressiveView3D::props() const {
  std::vector<vtkProp*> out;
  for (const Registered& r : props_) out.push_back(r.prop);
  return out;
}

void ProgressiveView3D::Place(const IntBox& box, int window_height, unsigned long layout_version) {
  box_ = box;
  window_height_ = window_height;
  layout_version_ = layout_version;
  const float w3 = static_cast<float>(box.width()), h3 = static_cast<float>(box.height());
  for (vtkRenderer* v : {draft_renderer_.Get(), final_renderer_.Get(), final_overlay_.Get()}) {
    SetViewport(v, {0, 0, w3, h3}, box.width(), box.height());
  }
  // Strips at least 90 pixels high: each render of a strip pays for all the scene's geometry,
  // so thinner ones would save little.
  strips_for_box_ = std::clamp(box.height() / 90, 1, kMaxFinalStrips);
  // Each window keeps its size: resizing one window between a draft and a final image
  // reallocated its framebuffers, which made the final image much slower (README).
  const int w = std::max(1, box.width() / kDraftReduction),
            h = std::max(1, box.height() / kDraftReduction);
  draft_window_->SetSize(w, h);
  // Text is sized in points at the window's DPI (72 by default): keep its size on screen.
  draft_window_->SetDPI(std::max(1, 72 / kDraftReduction));
  final_window_->SetSize(std::max(1, box.width()), std::max(1, box.height()));
}

vtkRenderWindow* ProgressiveView3D::interaction_window() const { return draft_window_; }

int ProgressiveView3D::final_strips() const {
  return strips_ && path_ == FramePath::kProgressive ? strips_for_box_ : 1;
}

std::vector<int> ProgressiveView3D::final_seams() const {
  const int h = final_window_->GetSize()[1], n = final_strips();
  const int strip_h = (h + n - 1) / n;
  std::vector<int> seams;
  for (int k = 1; k < n; ++k) seams.push_back(std::min(k * strip_h, h - strip_h));
  return seams;
}

ViewKey ProgressiveView3D::Current() const {
  ViewKey k;
  k.layout = layout_version_;
  k.content = content_version_;
  // Not the renderer's MTime: Project() (hover, every frame) sets its world point.
  k.camera = draft_renderer_->GetActiveCamera()->GetMTime();
  k.width = box_.width();
  k.height = box_.height();
  return k;
}

Quality ProgressiveView3D::Needed(bool force, bool interacting, ViewClock::time_point now) const {
  if (box_.width() < 2 || box_.height() < 2) return Quality::kNone;
  if (force) return Quality::kFinal;
  const bool changed = !drawn_ || *drawn_ != Current();
  if (path_ == FramePath::kPlain) return changed ? Quality::kFinal : Quality::kNone;
  // A draft for every change, then once nothing changed for still_delay after the last draft
  // and no interaction is going on, the final image, which is kept until the next change.
  if (changed) return Quality::kDraft;
  const bool still =
      !interacting && std::chrono::duration<double>(now - last_draft_).count() >= still_delay_s_;
  return !final_ && still ? Quality::kFinal : Quality::kNone;
}

void ProgressiveView3D::HideFromDrafts(bool hidden) {
  for (Registered& r : props_) {
    if (r.options.in_drafts) continue;
    if (hidden) {
      r.saved_visibility = r.prop->GetVisibility();
      r.prop->SetVisibility(0);
    } else {
      r.prop->SetVisibility(r.saved_visibility);
    }
  }
}

const char* ProgressiveView3D::Work(Quality quality) const {
  return quality == Quality::kDraft ? "draft" : "final";
}

bool ProgressiveView3D::Render(Quality quality, bool whole) {
  if (quality == Quality::kDraft) {
    strips_done_ = 0;
    HideFromDrafts(true);
    draft_window_->Render();
    HideFromDrafts(false);
    final_ = false;
    drawn_reduction_ = kDraftReduction;
    image_width_ = draft_window_->GetSize()[0];
    image_height_ = draft_window_->GetSize()[1];
    drawn_ = Current();  // After the render, which may touch the clipping range.
    last_draft_ = ViewClock::now();
    return true;
  }
  // The final image, whole or in final_strips() horizontal strips, one a frame, each rendered
  // with the whole view's projection remapped to the strip (the same pixels, but for FXAA a
  // few pixels from the strips' edges).
  const int w = final_window_->GetSize()[0], h = final_window_->GetSize()[1];
  const int n = whole ? 1 : final_strips();
  if (whole) strips_done_ = 0;
  if (strips_done_ == 0) final_camera_->DeepCopy(draft_renderer_->GetActiveCamera());
  const int strip_h = (h + n - 1) / n;
  // Rows from the top; the last strip is as high as the others, over the one before it.
  const int top = std::min(strips_done_ * strip_h, h - strip_h);
  SetViewport(final_renderer_,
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
                              draft_renderer_->GetActiveCamera()->GetProjectionTransformMatrix(
                                  static_cast<double>(w) / std::max(1, h), -1.0, 1.0),
                              projection);
    final_camera_->SetExplicitProjectionTransformMatrix(projection);
    final_camera_->UseExplicitProjectionTransformMatrixOn();
  } else {
    final_camera_->UseExplicitProjectionTransformMatrixOff();
  }
  // The overlays with the last strip, over the strips done before it.
  final_overlay_->SetDraw(strips_done_ == n - 1);
  final_window_->Render();
  final_overlay_->SetDraw(1);
  if (++strips_done_ < n) return false;
  strips_done_ = 0;
  final_ = true;
  drawn_reduction_ = 1;
  image_width_ = w;
  image_height_ = h;
  drawn_ = Current();
  return true;
}

ViewImage ProgressiveView3D::image() const {
  ViewImage im;
  if (!drawn_ || box_.width() < 2 || box_.height() < 2) return im;
  im.window = final_ ? final_window_.Get() : draft_window_.Get();
  im.source = {0, 0, image_width_, image_height_};
  im.target = {box_.x0, window_height_ - box_.y1, box_.width(), box_.height()};
  return im;
}

void ProgressiveView3D::ToDisplay(float x, float y, int* dx, int* dy) const {
  const int* size = draft_window_->GetSize();
  const float sx = box_.width() > 0 ? static_cast<float>(size[0]) / box_.width() : 1.0f;
  const float sy = box_.height() > 0 ? static_cast<float>(size[1]) / box_.height() : 1.0f;
  *dx = static_cast<int>(std::floor((x - box_.x0) * sx));
  *dy = size[1] - 1 - static_cast<int>(std::floor((y - box_.y0) * sy));
}

bool ProgressiveView3D::Project(const Eigen::Vector3d& p, float* x, float* y) const {
  draft_renderer_->SetWorldPoint(p.x(), p.y(), p.z(), 1.0);
  draft_renderer_->WorldToDisplay();
  double d[3];
  draft_renderer_->GetDisplayPoint(d);
  if (d[2] < 0 || d[2] > 1) return false;
  const int* size = draft_window_->GetSize();
  const double sx = static_cast<double>(box_.width()) / std::max(1, size[0]);
  const double sy = static_cast<double>(box_.height()) / std::max(1, size[1]);
  *x = static_cast<float>(box_.x0 + d[0] * sx);
  *y = static_cast<float>(box_.y0 + box_.height() - d[1] * sy);
  return true;
}

vtkProp* ProgressiveView3D::Pick(float x, float y, vtkIdType* cell) const {
  int dx = 0, dy = 0;
  ToDisplay(x, y, &dx, &dy);
  if (picker_->Pick(dx, dy, 0.0, draft_renderer_) == 0) return nullptr;
  *cell = picker_->GetCellId();
  return picker_->GetViewProp();
}

}  // namespace spherecal
