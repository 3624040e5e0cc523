// Where the window's overlays over the charts go (pure geometry, no ImGui: the caller gives the
// text measure): a chart's legend in rows that fit its width, and the labels of values above the
// ΔD axis merged where neighbours would overlap (issue 19 #6, #10).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/calibration.h"
#include "views/charts.h"

namespace spherecal {

// The width of a text in pixels (ImGui's font in the window).
using TextWidthFn = std::function<float(const std::string&)>;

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

// One label over the top edge of a chart for the values above its axis.
struct OffScaleGroup {
  std::vector<int> points;  // Indices into the off-scale points given, left to right.
  std::string text;         // "↑0.665" for one value, "↑3 up to 15.2" for several.
  float x = 0, width = 0;   // Where the label goes, pixels.
  SampleStatus status = SampleStatus::kUsed;  // Its points' status (kUsed when mixed).
  bool mixed = false;                         // Its points have different statuses.
};

// The off-scale points at pixel columns marker_x[k] (the chart's samples, with their values and
// statuses in `points`), labelled in one row between left and right: each label starts just right
// of its first marker (or ends left of it at the right edge); a point whose label would overlap
// the one before joins it, which then reads "↑N up to MAX". Labels never overlap (gap pixels
// apart) and every point is in one.
std::vector<OffScaleGroup> GroupOffScaleLabels(const std::vector<SampleChart::OffScale>& points,
                                               const std::vector<float>& marker_x, float left,
                                               float right, float gap, const TextWidthFn& width);
// The text of a label for `count` values whose largest is `max_value` (mm or r/R).
std::string OffScaleGroupText(int count, double max_value);

}  // namespace spherecal
