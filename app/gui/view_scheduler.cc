#include "app/gui/view_scheduler.h"

#include <algorithm>

namespace spherecal {

void ViewScheduler::Add(CachedView* view, int rank) {
  entries_.push_back({view, rank, std::nullopt});
  views_.push_back(view);
}

bool ViewScheduler::Step(bool force, bool interacting, bool relaid, ViewClock::time_point now) {
  const auto t0 = ViewClock::now();
  last_work_.clear();
  const size_t n = entries_.size();
  std::vector<Quality> need(n, Quality::kNone);
  for (size_t i = 0; i < n; ++i) {
    Entry& e = entries_[i];
    need[i] = e.view->Needed(force, interacting, now);
    if (need[i] == Quality::kNone) e.pending_since.reset();
    if (need[i] != Quality::kNone && !e.pending_since) e.pending_since = now;
  }
  const bool plain = path_ == FramePath::kPlain;
  const bool defer = !force && !plain && rebuilt_ && !deferred_;
  deferred_ = defer;
  rebuilt_ = false;
  // Forced or plain: every view that needs it. Else the one out of date for the longest, the
  // lowest rank among equals.
  std::vector<bool> render(n, false);
  if (force || plain) {
    for (size_t i = 0; i < n; ++i) render[i] = need[i] != Quality::kNone;
  } else if (!defer) {
    std::optional<size_t> chosen;
    for (size_t i = 0; i < n; ++i) {
      if (need[i] == Quality::kNone) continue;
      const Entry& e = entries_[i];
      if (!chosen || *e.pending_since < *entries_[*chosen].pending_since ||
          (*e.pending_since == *entries_[*chosen].pending_since &&
           e.rank < entries_[*chosen].rank)) {
        chosen = i;
      }
    }
    if (chosen) render[*chosen] = true;
  }
  std::vector<bool> shown_changed(n, false);
  for (size_t i = 0; i < n; ++i) {
    if (!render[i]) continue;
    Entry& e = entries_[i];
    shown_changed[i] = e.view->Render(need[i], force || plain);
    e.pending_since.reset();
    last_work_ += std::string(last_work_.empty() ? "" : "+") + e.view->Work(need[i]);
  }
  // What changed on screen, lowest rank first.
  std::vector<size_t> by_rank(n);
  for (size_t i = 0; i < n; ++i) by_rank[i] = i;
  std::stable_sort(by_rank.begin(), by_rank.end(),
                   [this](size_t a, size_t b) { return entries_[a].rank < entries_[b].rank; });
  changed_.clear();
  for (size_t i : by_rank) {
    if (relaid || shown_changed[i]) changed_.push_back(entries_[i].view->box());
  }
  const bool rendered = !last_work_.empty();
  if (rendered) {
    last_render_ms_ = std::chrono::duration<double, std::milli>(ViewClock::now() - t0).count();
    ++renders_;
  } else {
    ++blits_;
    last_work_ = "blit";
  }
  return rendered;
}

bool ViewScheduler::Settled(bool interacting, ViewClock::time_point now) const {
  return std::all_of(entries_.begin(), entries_.end(), [&](const Entry& e) {
    return e.view->Needed(false, interacting, now) == Quality::kNone;
  });
}

}  // namespace spherecal
