// Where the window's overlays over the charts go (pure geometry, no ImGui: the caller gives the
// text measure): a chart's legend in rows that fit its width (issue 19 #10); the labels of values
// above the axis are GroupOffScaleLabels' (views/off_scale_labels.h, shared with the report).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/calibration.h"
#include "views/charts.h"
#include "views/off_scale_labels.h"

namespace spherecal {

// Gaps of a legend, pixels: between an entry's symbol and its label, and between entries.
constexpr float kLegendSymbolGap = 4.0f, kLegendEntryGap = 14.0f;

struct PlacedLegendEntry {
  const LegendEntry* entry = nullptr;
  float x = 0, y = 0;  // The symbol's top left, pixels.
  float label_x = 0;   // The label's left.
  float right = 0;     // The label's right end.
};

// Every entry, left to right from (x, y), a new row (row_height below) where the next would pass
// max_x (an entry wider than the whole width alone on its row). Nothing is dropped.
std::vector<PlacedLegendEntry> LayOutLegend(const std::vector<LegendEntry>& entries, float x,
                                            float y, float max_x, float row_height,
                                            const TextWidthFn& width);
// The number of rows LayOutLegend takes for `entries` in `width` pixels (0 for none).
int LegendRows(const std::vector<LegendEntry>& entries, float width, const TextWidthFn& width_of);

}  // namespace spherecal
