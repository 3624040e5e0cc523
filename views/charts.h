// 2D charts of a calibration (vtkChartXY): eq. 13's deviation per sample, r/R per sample, and
// one sample's in-plane profile with its fitted circle and residuals. Pure builders from core
// results: a caller puts the chart into a vtkContextScene and sizes it (PlaceChart).
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <vtkChartXY.h>
#include <vtkPlot.h>
#include <vtkPlotArea.h>
#include <vtkSmartPointer.h>
#include <Eigen/Geometry>

#include "core/calibration.h"
#include "core/session.h"
#include "core/verify.h"
#include "views/style.h"

namespace spherecal {

struct ChartStyle {
  int font_px = 14;          // Axis labels and legend; titles are 1.15 times larger. Default 14.
  float line_width = 2.0f;   // Data lines, px. Default 2.
  float marker_size = 8.0f;  // Markers, px. Default 8.
};

// Margins around a chart's axes rectangle, px: room for tick labels, axis titles and the title.
struct ChartMargins {
  int left = 0, bottom = 0, right = 0, top = 0;
};

// Margins fitting `style`'s fonts: tick labels and a title on every side that has them.
// `bottom_label_lines` is the height of the bottom tick labels in font heights (about 1, or
// more for rotated sample ids); `top_axis` reserves room for labels on the top axis.
ChartMargins DefaultMargins(const ChartStyle& style, double bottom_label_lines = 1.0,
                            bool top_axis = false);

// Puts the axes rectangle of `chart` at the margins inside a scene of width x height px.
void PlaceChart(vtkChartXY* chart, int width, int height, const ChartMargins& margins);

// The x axis shared by the per-sample charts: samples grouped by group (in order of first
// appearance), session order within a group, one unit apart, no gap between groups.
struct SampleAxis {
  std::vector<int> order;             // Session indices in chart order.
  std::vector<double> x;              // Per session index: the sample's x position.
  std::vector<std::string> groups;    // Group names, chart order.
  std::vector<double> group_centers;  // x of each group's middle.
  // x between consecutive labelled blocks: a group of 3 or more samples is a block, and so is
  // a run of consecutive smaller groups (single samples at their own orientation).
  std::vector<double> separators;
  std::vector<double> label_centers;     // x of each block's label.
  std::vector<std::string> label_texts;  // "group x", or "e01–e06" for a run of small groups.
  double min = -0.5, max = 0.5;          // Axis range.
};
SampleAxis MakeSampleAxis(const CalibrationResult& result);

// Default flag threshold for eq. 13: twice the pooled group sigma (eq. 12), or twice the RMS
// of the used samples' deviations when no group has two used samples; 0 if nothing is used.
double DefaultDeltaDThreshold(const CalibrationResult& result);

// One entry of a legend a page draws itself (the per-sample charts have no VTK legend, so that
// it never hides data): a symbol in a colour, then a label.
struct LegendEntry {
  std::string symbol;  // e.g. "●", "×", "◆", "╌╌", "█" (UTF-8).
  Rgb color;
  std::string label;
};

// Common parts of the two per-sample charts.
struct SampleChart {
  vtkSmartPointer<vtkChartXY> chart;
  SampleAxis axis;
  std::vector<vtkPlot*> used;                 // Used samples: one line with markers a group.
  std::map<SampleStatus, vtkPlot*> rejected;  // Rejected samples with a value, per status.
  std::vector<vtkPlot*> separators;           // Vertical lines between groups.
  double y_min = 0.0, y_max = 1.0;            // Fixed y range.
  // Values above y_max (used or rejected): drawn just inside the top edge, marked by the page
  // with an arrow and their value (OffScaleLabel), never pinned silently.
  struct OffScale {
    int sample = 0;  // Session order.
    double value = 0.0;
    SampleStatus status = SampleStatus::kUsed;
  };
  std::vector<OffScale> off_scale_points;
  int off_scale = 0;  // off_scale_points.size().
  std::vector<LegendEntry> legend;
  // An earlier result of the same session drawn under this one, for comparison (the window's
  // pinned A): its used samples' values as grey circles larger than this result's markers (a
  // grey ring shows where the two agree), its rejected ones as grey crosses, at this result's
  // x; its values above y_max drawn just inside the top edge and counted. Null without one.
  vtkPlot* overlay_used = nullptr;
  vtkPlot* overlay_rejected = nullptr;
  int overlay_off_scale = 0;
};

// The colour of an overlaid earlier result (SampleChart::overlay_used).
inline constexpr Rgb kOverlayColor = {0.62, 0.62, 0.64};

// Eq. 13: deviation of each sample's sphere centre from its group mean, mm, with a threshold
// line (DefaultDeltaDThreshold unless given). Fit-failed samples have no value and leave a gap.
struct DeltaDChart : SampleChart {
  vtkPlot* threshold = nullptr;
  double threshold_mm = 0.0;
};
// `y_max`: the top of the ΔD axis, mm (the window keeps its first for a session, so that
// solves compare); default 1.12 times the largest used sample's ΔD or the threshold.
// `overlay`: an earlier result of the session drawn under this one (SampleChart::overlay_used);
// default none.
DeltaDChart BuildDeltaDChart(const CalibrationResult& result, const ChartStyle& style,
                             std::optional<double> threshold_mm = std::nullopt,
                             std::optional<double> y_max = std::nullopt,
                             const CalibrationResult* overlay = nullptr);

// The mark of an off-scale value at the top edge: "↑0.665" (3 significant decimals).
std::string OffScaleLabel(double value);

// r/R of each sample with the r/R window shaded: the calibration's window, or the paper's
// [0.6, 0.92] (lighter, labelled "not applied") when none was applied. `overlay` as in
// BuildDeltaDChart.
struct RatioChart : SampleChart {
  vtkPlotArea* window = nullptr;
  std::array<double, 2> window_bounds = {0.6, 0.92};
  bool window_applied = false;
};
RatioChart BuildRatioChart(const CalibrationResult& result, const ChartStyle& style,
                           const CalibrationResult* overlay = nullptr);

// One sample's profile in the laser plane (columns profile_axes[0], profile_axes[1], mm):
// inliers and outliers of the arc fit, the fitted circle (solid over the arc, dashed elsewhere),
// and below it the signed residual ||p - c|| - r of every point, mm, against the same x axis.
struct ProfileChart {
  vtkSmartPointer<vtkChartXY> profile;
  vtkSmartPointer<vtkChartXY> residuals;
  vtkPlot* inliers = nullptr;
  vtkPlot* outliers = nullptr;  // Null when every point is an inlier.
  vtkPlot* arc = nullptr;       // Null without a circle.
  vtkPlot* circle = nullptr;    // The rest of the circle, dashed; null without a circle.
  vtkPlot* inlier_residuals = nullptr;
  vtkPlot* outlier_residuals = nullptr;
  // What the profile chart should show, mm: the fitted arc (and its dashed continuation) with
  // a margin when the fit succeeded, so the arc is large; else every point.
  Eigen::AlignedBox2d data_bounds;
  int points_outside_view = 0;      // Points outside data_bounds (not visible), e.g. the table.
  std::vector<LegendEntry> legend;  // The profile chart's legend, for a page to draw instead.
  double residual_limit_mm = 0.0;   // The residual axis shows +- this; larger values clamp.
  int clamped_residuals = 0;        // Points drawn at the residual axis' edge.
};
ProfileChart BuildProfileChart(const Session& session, const CalibrationResult& result, int sample,
                               const ChartStyle& style,
                               double inlier_threshold_mm = ArcFitOptions().inlier_threshold_mm);

// spherecal verify: per used pose, how far its sphere centre lies from the common one under
// the reference, in its 1 sigma (bars; beyond 3 sigma in vermillion), with the 3 sigma line.
vtkSmartPointer<vtkChartXY> BuildVerifyChart(const VerifyResult& result, const ChartStyle& style);

// Sets both axes of `chart` (already placed with PlaceChart in a width x height scene) so that
// `bounds` is shown whole with one millimetre the same length on both axes.
void SetEqualAspect(vtkChartXY* chart, const Eigen::AlignedBox2d& bounds, int width, int height,
                    const ChartMargins& margins);

}  // namespace spherecal
