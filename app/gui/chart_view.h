// A chart view of the window (the ΔD chart, the r/R chart, the selected sample's profile): a
// render window of its own in the window's GL context with one renderer and one context actor
// holding the charts it shows. The actor is kept across rebuilds: its 2D device caches the
// textures of the strings it drew (tick labels, sample ids), most of which a new result keeps.
#pragma once

#include <initializer_list>
#include <optional>

#include <vtkSmartPointer.h>

#include "app/gui/cached_view.h"

class vtkChartXY;
class vtkContextActor;
class vtkGenericOpenGLRenderWindow;
class vtkRenderer;

namespace spherecal {

// A render window drawing into framebuffers of its own in the context current when it renders
// (the window's), for a view's image (FrameBlit off, no multisampling).
vtkSmartPointer<vtkGenericOpenGLRenderWindow> NewViewWindow();
// A renderer of `window` on the page's background colour.
vtkSmartPointer<vtkRenderer> NewViewRenderer(vtkRenderWindow* window, bool interactive);

class ChartView : public CachedView {
 public:
  // `name`: its Work() (a string literal).
  explicit ChartView(const char* name);
  ~ChartView() override;
  ChartView(const ChartView&) = delete;
  ChartView& operator=(const ChartView&) = delete;
  // Frees its GL objects (call with the window's context current, before the destructor).
  void Finalize();

  // Its rectangle in a window `window_height` pixels high (window pixels, origin top left): its
  // render window takes the rectangle's size. `layout_version`: bumped by every new layout.
  void Place(const PixelRect& rect, int window_height, unsigned long layout_version);
  // Shows `charts` (none: an empty view) in place of what it showed: its image is out of date.
  void SetCharts(std::initializer_list<vtkChartXY*> charts);

  // Out of date after a change, and once more after its first render of a change (the first
  // render lays its axes out) unless `interacting`. Never while smaller than 2 x 2 pixels.
  Quality Needed(bool force, bool interacting, ViewClock::time_point now) const override;
  bool Render(Quality quality, bool whole) override;
  const char* Work(Quality) const override { return name_; }
  IntBox box() const override;
  ViewImage image() const override;

 private:
  ViewKey Current() const;
  const char* name_;
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window_;
  vtkSmartPointer<vtkRenderer> renderer_;
  vtkSmartPointer<vtkContextActor> actor_;
  GlRect rect_;
  int window_height_ = 0;
  unsigned long layout_version_ = 0, content_version_ = 0;
  std::optional<ViewKey> drawn_;  // Unset: nothing rendered yet.
  bool settled_ = false;          // The last two renders drew the same key.
};

}  // namespace spherecal
