// A view of the window that keeps its last image (a render window of its own in the window's GL
// context) and renders again only when what it shows changed: the unit ViewScheduler schedules
// and the compositor copies into place.
#pragma once

#include <chrono>

#include "app/gui/pixel_rect.h"

class vtkRenderWindow;

namespace spherecal {

using ViewClock = std::chrono::steady_clock;

// What a view's last image depends on: versions its owner bumps (the layout, the content), the
// camera's modification time (0 for a chart) and the size it was drawn at (pixels). Its image is
// out of date when its current key differs from the key it was drawn with.
struct ViewKey {
  unsigned long layout = 0, content = 0, camera = 0;
  int width = 0, height = 0;
  bool operator==(const ViewKey& o) const {
    return layout == o.layout && content == o.content && camera == o.camera && width == o.width &&
           height == o.height;
  }
  bool operator!=(const ViewKey& o) const { return !(*this == o); }
};

// A render's quality: a draft (reduced resolution, some props left out) or the final image.
enum class Quality { kNone, kDraft, kFinal };

// Where a view's last image is and where it goes: `source` of `window`'s display framebuffer to
// `target` of the frame's framebuffer (both GL pixels, origin bottom left), scaled if their
// sizes differ. `window` null: nothing to show.
struct ViewImage {
  vtkRenderWindow* window = nullptr;
  GlRect source, target;
};

class CachedView {
 public:
  virtual ~CachedView() = default;
  // The render the view needs now (kNone: its image is up to date). `force`: its final image
  // now, whatever it showed; `interacting`: the operator is dragging the camera or holding a
  // slider (renders that only refine an image wait).
  virtual Quality Needed(bool force, bool interacting, ViewClock::time_point now) const = 0;
  // Renders at `quality` (kDraft or kFinal); `whole`: a final image at once, not in parts over
  // several frames. True when the image to show changed (false: a part of a final image that is
  // not shown until its last part is done).
  virtual bool Render(Quality quality, bool whole) = 0;
  // The word a render at `quality` adds to ViewScheduler::last_work() ("delta_d", "draft", ...).
  virtual const char* Work(Quality quality) const = 0;
  // Its rectangle in the window (whole pixels, origin top left).
  virtual IntBox box() const = 0;
  virtual ViewImage image() const = 0;
};

}  // namespace spherecal
