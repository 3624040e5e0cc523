#include "app/gui/cloud_view.h"

#include <utility>

#include <vtkActor.h>
#include <vtkDataSet.h>
#include <vtkMapper.h>
#include <vtkProp.h>
#include <vtkRenderer.h>

#include "app/gui/app_state.h"
#include "app/gui/progressive_view.h"

namespace spherecal {

CloudView::CloudView() { ApplyVisibility(); }

void CloudView::AddTo(ProgressiveView3D* view, std::vector<vtkActor*> hidden,
                      vtkProp* residual_bar) {
  view->AddProp(scene_.points(), {/*in_drafts=*/false, /*pickable=*/false, /*overlay=*/false});
  view->AddProp(scene_.bar(), {/*in_drafts=*/true, /*pickable=*/false, /*overlay=*/true});
  hidden_ = std::move(hidden);
  residual_bar_ = residual_bar;
  ApplyVisibility();
}

bool CloudView::Update(const AppState& state) {
  const BaseCloud* cloud = state.cloud();
  bool changed = false;
  if (cloud != built_for_.get()) {
    built_for_ = state.cloud_shared();
    if (cloud != nullptr) {
      if (!(scale_mm_ > 0)) scale_mm_ = CloudScaleFor(*cloud);
      scene_.Update(*cloud, scale_mm_);
    } else {
      scene_.Clear();
    }
    changed = shown_;
  }
  changed |= shown_ != applied_;
  // Every frame while shown: a new result or selection shows the hidden props again.
  if (changed || shown_) ApplyVisibility();
  return changed;
}

void CloudView::Rescale() {
  scale_mm_ = 0.0;
  built_for_ = nullptr;
}

void CloudView::ApplyVisibility() {
  applied_ = shown_;
  scene_.points()->SetVisibility(shown_ && scene_.point_count() > 0);
  scene_.bar()->SetVisibility(shown_);
  if (residual_bar_ != nullptr) residual_bar_->SetVisibility(!shown_);
  for (vtkActor* a : hidden_) {
    vtkDataSet* data = vtkDataSet::SafeDownCast(a->GetMapper()->GetInputDataObject(0, 0));
    a->SetVisibility(!shown_ && data != nullptr && data->GetNumberOfCells() > 0);
  }
}

}  // namespace spherecal
