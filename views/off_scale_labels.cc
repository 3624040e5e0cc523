#include "views/off_scale_labels.h"

#include <algorithm>
#include <numeric>

#include "core/error.h"

namespace spherecal {

std::string OffScaleGroupText(int count, double max_value) {
  return count == 1 ? OffScaleLabel(max_value) : Format("↑%d up to %.3g", count, max_value);
}

std::vector<OffScaleGroup> GroupOffScaleLabels(const std::vector<SampleChart::OffScale>& points,
                                               const std::vector<float>& marker_x, float left,
                                               float right, float gap, const TextWidthFn& width) {
  constexpr float kBeside = 5.0f;  // A label's distance from its marker.
  std::vector<int> order(points.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return marker_x[a] < marker_x[b]; });
  std::vector<OffScaleGroup> groups;
  // The group's text, width and place from its points: right of its first marker, or left of
  // it where it would pass the right edge, never left of `left`.
  auto settle = [&](OffScaleGroup& g) {
    double top = points[g.points.front()].value;
    g.status = points[g.points.front()].status;
    g.mixed = false;
    for (int k : g.points) {
      top = std::max(top, points[k].value);
      g.mixed |= points[k].status != g.status;
    }
    if (g.mixed) g.status = SampleStatus::kUsed;
    g.text = OffScaleGroupText(static_cast<int>(g.points.size()), top);
    g.width = width(g.text);
    g.x = marker_x[g.points.front()] + kBeside;
    if (g.x + g.width > right) g.x = std::min(g.x, right - g.width);
    g.x = std::max(g.x, left);
  };
  for (int k : order) {
    OffScaleGroup g;
    g.points = {k};
    settle(g);
    groups.push_back(g);
    // Merged into the one before while they would overlap (a merged label is longer and may
    // reach the next one before it in turn).
    while (groups.size() > 1) {
      OffScaleGroup& prev = groups[groups.size() - 2];
      const OffScaleGroup& last = groups.back();
      if (last.x >= prev.x + prev.width + gap) break;
      prev.points.insert(prev.points.end(), last.points.begin(), last.points.end());
      groups.pop_back();
      settle(groups.back());
    }
  }
  return groups;
}

}  // namespace spherecal
