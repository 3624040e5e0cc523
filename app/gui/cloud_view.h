// The base-frame cloud in the window's 3D view (issue 19: "the hand-eye's effect on the data"):
// the operator's toggle (C, or the checkbox over the 3D view), the cloud of the result shown
// (AppState::cloud()) drawn by a CloudScene in the draft's and the final image's renderers,
// and its colour scale, kept for the session as the views' other scales are (S rescales).
// Shown, it takes the place of the arc points (the same points, coloured by their distance to
// the cloud's sphere instead of their arc's circle) and of the residual bar, and the fan
// patches, their outlines and the fitted arcs, drawn over the points, are hidden; the selected
// sample's own fan, arc and sensor frame stay (they say which profile the operator is on).
#pragma once

#include <memory>
#include <vector>

#include "views/cloud_scene.h"

class vtkActor;
class vtkProp;

namespace spherecal {

class AppState;
class ProgressiveView3D;

class CloudView {
 public:
  CloudView();
  // Registers the points (left out of drafts, as the arc points are) and the bar (an overlay)
  // with `view`; `hidden` (actors) and `residual_bar` are the props hidden while it is shown,
  // shown again after it when they have cells (all outlive the view).
  void AddTo(ProgressiveView3D* view, std::vector<vtkActor*> hidden, vtkProp* residual_bar);
  // Takes the cloud of the result shown and applies the toggle; true when what the 3D view
  // shows changed (its image must be rendered again).
  bool Update(const AppState& state);
  bool shown() const { return shown_; }
  void SetShown(bool shown) { shown_ = shown; }
  // Takes the colour scale anew from the next cloud (with the views' S).
  void Rescale();
  const CloudScene& scene() const { return scene_; }

 private:
  void ApplyVisibility();

  CloudScene scene_{4.0, 14};
  std::vector<vtkActor*> hidden_;
  vtkProp* residual_bar_ = nullptr;
  // The BaseCloud drawn, kept alive so that a new cloud is never taken for it.
  std::shared_ptr<const BaseCloud> built_for_;
  double scale_mm_ = 0.0;  // 0: from the next cloud.
  bool shown_ = false, applied_ = false;
};

}  // namespace spherecal
