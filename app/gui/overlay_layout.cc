#include "app/gui/overlay_layout.h"

#include <algorithm>

namespace spherecal {

std::vector<PlacedLegendEntry> LayOutLegend(const std::vector<LegendEntry>& entries, float x,
                                            float y, float max_x, float row_height,
                                            const TextWidthFn& width) {
  std::vector<PlacedLegendEntry> out;
  float xx = x, yy = y;
  for (const LegendEntry& e : entries) {
    const float sw = width(e.symbol) + kLegendSymbolGap;
    const float w = sw + width(e.label);
    if (xx > x && xx + w > max_x) {
      xx = x;
      yy += row_height;
    }
    out.push_back({&e, xx, yy, xx + sw, xx + w});
    xx += w + kLegendEntryGap;
  }
  return out;
}

int LegendRows(const std::vector<LegendEntry>& entries, float width, const TextWidthFn& width_of) {
  if (entries.empty()) return 0;
  const std::vector<PlacedLegendEntry> p = LayOutLegend(entries, 0, 0, width, 1, width_of);
  return static_cast<int>(p.back().y) + 1;
}

}  // namespace spherecal
