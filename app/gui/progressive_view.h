// The window's 3D view: the props registered with it, drawn by two render windows in the
// window's GL context that share the props and the camera. While what it shows changes
// (FramePath::kProgressive) it renders drafts, at 1/kDraftReduction of its resolution in each
// direction (scaled up, no anti-aliasing, without the props registered as left out of drafts;
// text keeps its size), and once nothing changed for the still delay and no interaction is going
// on, its final image (full resolution, FXAA, every prop) in horizontal strips, one a frame, the
// draft shown until the last. On FramePath::kPlain it renders its final image whole at every
// change. The draft's renderer is the one the camera, the mouse, picking and Project() use.
#pragma once

#include <optional>
#include <vector>

#include <vtkSmartPointer.h>
#include <vtkType.h>
#include <Eigen/Core>

#include "app/gui/cached_view.h"
#include "app/gui/frame_path.h"

class vtkCamera;
class vtkCellPicker;
class vtkGenericOpenGLRenderWindow;
class vtkProp;
class vtkRenderer;

namespace spherecal {

class ProgressiveView3D : public CachedView {
 public:
  ProgressiveView3D();
  ~ProgressiveView3D() override;
  ProgressiveView3D(const ProgressiveView3D&) = delete;
  ProgressiveView3D& operator=(const ProgressiveView3D&) = delete;
  // Frees its GL objects (call with the window's context current, before the destructor).
  void Finalize();

  // How a prop takes part. Defaults: in drafts, not picked, in the scene.
  struct PropOptions {
    // Drafts show it. False for what is most of a software rasterizer's work and not needed to
    // follow the geometry while it moves (translucent fan patches, arc points).
    bool in_drafts = true;
    // Pick() may return it (a click's cell picker).
    bool pickable = false;
    // A 2D overlay (the residual colour bar): drawn over the whole view, also when the final
    // image renders in strips (then with the last strip).
    bool overlay = false;
  };
  // Shows `prop` in every image from now on (drafts as `options` say) until RemoveProp. The one
  // call a new 3D prop needs. The view keeps a reference.
  void AddProp(vtkProp* prop, PropOptions options);
  void AddProp(vtkProp* prop) { AddProp(prop, PropOptions()); }
  void RemoveProp(vtkProp* prop);
  // The props registered now, in the order added.
  std::vector<vtkProp*> props() const;

  // Its rectangle in a window `window_height` pixels high (whole pixels, origin top left).
  // `layout_version`: bumped by every new layout.
  void Place(const IntBox& box, int window_height, unsigned long layout_version);
  // What the props show changed: the image is out of date.
  void ContentChanged() { ++content_version_; }

  void SetPath(FramePath path) { path_ = path; }
  FramePath path() const { return path_; }
  // How long nothing must change before the final image replaces the draft, s. Default 0.15;
  // 0: on the frame after the change.
  void SetStillDelay(double seconds) { still_delay_s_ = seconds; }
  // Whether the final image renders in strips (default true: no frame renders all of it) or
  // whole (headless frames: only the last image is seen).
  void SetFinalInStrips(bool v) { strips_ = v; }
  static constexpr int kDraftReduction = 2;
  int reduction() const { return drawn_reduction_; }  // Of the image shown now.
  bool final_image() const { return final_; }         // The image shown is final.
  // The frames a final image takes (one strip a frame, at least 90 pixels high, at most 6).
  int final_strips() const;
  // Where the strips meet: rows from the top of the view. FXAA, applied to each strip, looks up
  // to ~24 pixels along an edge and not across a seam, so pixels near one may differ from the
  // final image rendered whole; the others are the same.
  std::vector<int> final_seams() const;

  // The draft's renderer (its camera is the view's), and the window the mouse's display
  // coordinates are in (ToDisplay).
  vtkRenderer* renderer() const { return draft_renderer_; }
  vtkRenderWindow* interaction_window() const;
  // Window pixel (top-left origin) to interaction_window()'s display coordinates.
  void ToDisplay(float x, float y, int* dx, int* dy) const;
  // A base-frame point to window pixels (top-left origin); false behind the camera.
  bool Project(const Eigen::Vector3d& p, float* x, float* y) const;
  // The pickable prop under window pixel (x, y) and its cell; null for none.
  vtkProp* Pick(float x, float y, vtkIdType* cell) const;

  Quality Needed(bool force, bool interacting, ViewClock::time_point now) const override;
  bool Render(Quality quality, bool whole) override;
  const char* Work(Quality quality) const override;
  IntBox box() const override { return box_; }
  ViewImage image() const override;

 private:
  ViewKey Current() const;
  void HideFromDrafts(bool hidden);
  struct Registered {
    vtkSmartPointer<vtkProp> prop;
    PropOptions options;
    int saved_visibility = 1;
  };
  std::vector<Registered> props_;
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> draft_window_, final_window_;
  vtkSmartPointer<vtkRenderer> draft_renderer_, final_renderer_, final_overlay_;
  vtkSmartPointer<vtkCamera> final_camera_;  // final_renderer_'s, a copy of the view's.
  vtkSmartPointer<vtkCellPicker> picker_;
  FramePath path_ = FramePath::kProgressive;
  IntBox box_;
  int window_height_ = 0;
  unsigned long layout_version_ = 0, content_version_ = 0;
  std::optional<ViewKey> drawn_;  // Of the image shown; unset: nothing rendered yet.
  static constexpr int kMaxFinalStrips = 6;
  int strips_for_box_ = 1;
  int strips_done_ = 0;  // Of the final image being rendered.
  bool strips_ = true;
  int drawn_reduction_ = 1;
  bool final_ = false;
  double still_delay_s_ = 0.15;
  ViewClock::time_point last_draft_;
  int image_width_ = 0, image_height_ = 0;  // Of the image shown.
};

}  // namespace spherecal
