// Which of the window's cached views render in a frame (FramePath::kProgressive: at most one,
// the one out of date for the longest; kPlain: every one out of date), and what changed on
// screen.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "app/gui/cached_view.h"
#include "app/gui/frame_path.h"

namespace spherecal {

class ViewScheduler {
 public:
  // Adds `view` (not owned: it outlives the scheduler). Views render (when several do in one
  // frame) and are composed in the order added, later ones over earlier ones; among views out of
  // date since the same frame the lowest `rank` renders first.
  void Add(CachedView* view, int rank);
  const std::vector<CachedView*>& views() const { return views_; }

  // kProgressive (default): a frame renders at most one view, the one out of date for the
  // longest, its final image in parts when it renders so. kPlain: every view out of date renders
  // whole each frame.
  void SetPath(FramePath path) { path_ = path; }
  FramePath path() const { return path_; }

  // Props or charts were rebuilt for this frame (a new result or selection, a layout): on the
  // progressive path the next Step renders no view, so that no frame pays for both, unless the
  // Step before rendered none for the same reason (a result every frame still reaches the views).
  void NoteRebuilt() { rebuilt_ = true; }

  // One frame's renders: every view that needs one with `force` (final and whole), else as the
  // path says. `relaid`: the layout changed since the last Step (every view's box changed on
  // screen). True when a view rendered.
  bool Step(bool force, bool interacting, bool relaid, ViewClock::time_point now);

  // What the last Step did: "blit", or the Work() of the views it rendered, "+"-joined, in the
  // order added.
  const std::string& last_work() const { return last_work_; }
  // The boxes of the views whose shown image changed in the last Step (every view's when
  // relaid), lowest rank first.
  const std::vector<IntBox>& changed() const { return changed_; }
  // No view needs a render (not forced): a Step would only blit.
  bool Settled(bool interacting, ViewClock::time_point now) const;
  int renders() const { return renders_; }                   // Steps in which a view rendered.
  int blits() const { return blits_; }                       // Steps that rendered none.
  double last_render_ms() const { return last_render_ms_; }  // Wall time of the last render.

 private:
  struct Entry {
    CachedView* view = nullptr;
    int rank = 0;
    // Since when its image is out of date (or waits for a refining render); unset: it is not.
    std::optional<ViewClock::time_point> pending_since;
  };
  std::vector<Entry> entries_;
  std::vector<CachedView*> views_;
  FramePath path_ = FramePath::kProgressive;
  bool rebuilt_ = false, deferred_ = false;
  std::string last_work_;
  std::vector<IntBox> changed_;
  int renders_ = 0, blits_ = 0;
  double last_render_ms_ = 0.0;
};

}  // namespace spherecal
