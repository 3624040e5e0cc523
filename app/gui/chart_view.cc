#include "app/gui/chart_view.h"

#include <algorithm>

#include <vtkChartXY.h>
#include <vtkContextActor.h>
#include <vtkContextScene.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkRenderer.h>

#include "views/style.h"

namespace spherecal {

vtkSmartPointer<vtkGenericOpenGLRenderWindow> NewViewWindow() {
  auto w = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
  w->SetOwnContext(false);
  w->SetIsCurrent(true);
  w->SetReadyForRendering(true);
  w->SetFrameBlitModeToNoBlit();
  w->SetMultiSamples(0);
  w->SetSize(1, 1);
  return w;
}

vtkSmartPointer<vtkRenderer> NewViewRenderer(vtkRenderWindow* window, bool interactive) {
  auto r = vtkSmartPointer<vtkRenderer>::New();
  r->SetBackground(kPageBackground[0], kPageBackground[1], kPageBackground[2]);
  r->SetBackgroundAlpha(1.0);
  r->SetInteractive(interactive ? 1 : 0);
  window->AddRenderer(r);
  return r;
}

ChartView::ChartView(const char* name) : name_(name) {
  window_ = NewViewWindow();
  renderer_ = NewViewRenderer(window_, false);
  actor_ = vtkSmartPointer<vtkContextActor>::New();
  renderer_->AddActor(actor_);
}

ChartView::~ChartView() = default;

void ChartView::Finalize() { window_->Finalize(); }

void ChartView::Place(const PixelRect& rect, int window_height, unsigned long layout_version) {
  rect_ = ToGl(rect, window_height);
  window_height_ = window_height;
  layout_version_ = layout_version;
  renderer_->SetViewport(0, 0, 1, 1);
  renderer_->SetDraw(rect_.w >= 2 && rect_.h >= 2 ? 1 : 0);
  window_->SetSize(std::max(1, rect_.w), std::max(1, rect_.h));
}

void ChartView::SetCharts(std::initializer_list<vtkChartXY*> charts) {
  actor_->GetScene()->ClearItems();
  for (vtkChartXY* chart : charts) actor_->GetScene()->AddItem(chart);
  ++content_version_;
}

ViewKey ChartView::Current() const {
  ViewKey k;
  k.layout = layout_version_;
  k.content = content_version_;
  k.width = rect_.w;
  k.height = rect_.h;
  return k;
}

Quality ChartView::Needed(bool force, bool interacting, ViewClock::time_point) const {
  const ViewKey current = Current();
  if (current.width < 2 || current.height < 2) return Quality::kNone;
  if (force) return Quality::kFinal;
  const bool same = drawn_ && *drawn_ == current;
  return !same || (!settled_ && !interacting) ? Quality::kFinal : Quality::kNone;
}

bool ChartView::Render(Quality, bool) {
  const ViewKey current = Current();
  settled_ = drawn_ && *drawn_ == current;
  window_->Render();
  drawn_ = current;
  return true;
}

IntBox ChartView::box() const { return BoxOf(rect_, window_height_); }

ViewImage ChartView::image() const {
  ViewImage im;
  if (!drawn_ || rect_.w < 2 || rect_.h < 2) return im;
  im.window = window_;
  im.source = {0, 0, drawn_->width, drawn_->height};
  im.target = rect_;
  return im;
}

}  // namespace spherecal
