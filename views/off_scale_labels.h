// The labels of values above a chart's axis (issue 19 #6): one row at the top edge, an arrow and
// the value beside each marker; neighbours whose labels would overlap share one ("↑3 up to
// 15.2"). Pure geometry: the caller measures text (ImGui's font in the window, VTK's in the
// report).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/calibration.h"
#include "views/charts.h"

namespace spherecal {

// The width of a text in pixels.
using TextWidthFn = std::function<float(const std::string&)>;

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
