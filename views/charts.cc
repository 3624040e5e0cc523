#include "views/charts.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <vtkAxis.h>
#include <vtkBrush.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkDoubleArray.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPlotArea.h>
#include <vtkPlotBar.h>
#include <vtkPlotPoints.h>
#include <vtkStringArray.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>

#include "views/scene.h"
#include "views/style.h"

namespace spherecal {
namespace {

constexpr double kPi = 3.14159265358979323846;

vtkSmartPointer<vtkTable> XyTable(const std::vector<double>& x, const std::vector<double>& y,
                                  const char* y_name = "y") {
  auto table = vtkSmartPointer<vtkTable>::New();
  vtkNew<vtkDoubleArray> xs, ys;
  xs->SetName("x");
  ys->SetName(y_name);
  for (size_t i = 0; i < x.size(); ++i) {
    xs->InsertNextValue(x[i]);
    ys->InsertNextValue(y[i]);
  }
  table->AddColumn(xs);
  table->AddColumn(ys);
  return table;
}

vtkPlot* AddSeries(vtkChartXY* chart, int type, const std::vector<double>& x,
                   const std::vector<double>& y, const Rgb& color, float width,
                   const std::string& label) {
  vtkPlot* plot = chart->AddPlot(type);
  plot->SetInputData(XyTable(x, y), 0, 1);
  plot->SetColor(color[0], color[1], color[2]);
  plot->SetWidth(width);
  plot->SetLabel(DisplayText(label));
  plot->SetLegendVisibility(!label.empty());
  return plot;
}

vtkPlot* AddPoints(vtkChartXY* chart, const std::vector<double>& x, const std::vector<double>& y,
                   const Rgb& color, int marker, float size, const std::string& label) {
  vtkPlot* plot = AddSeries(chart, vtkChart::POINTS, x, y, color, 1.5f, label);
  auto* points = vtkPlotPoints::SafeDownCast(plot);
  points->SetMarkerStyle(marker);
  points->SetMarkerSize(size);
  return plot;
}

vtkPlot* AddLine(vtkChartXY* chart, const std::vector<double>& x, const std::vector<double>& y,
                 const Rgb& color, float width, int line_type, const std::string& label) {
  vtkPlot* plot = AddSeries(chart, vtkChart::LINE, x, y, color, width, label);
  vtkPlotPoints::SafeDownCast(plot)->SetMarkerStyle(vtkPlotPoints::NONE);
  plot->GetPen()->SetLineType(line_type);
  return plot;
}

void StyleAxis(vtkAxis* axis, const std::string& title, const ChartStyle& style) {
  axis->SetTitle(DisplayText(title));
  ApplyFont(axis->GetTitleProperties(), FontFace::kSans, style.font_px);
  ApplyFont(axis->GetLabelProperties(), FontFace::kSans, style.font_px, kMutedTextColor);
  axis->GetGridPen()->SetColorF(kGridColor[0], kGridColor[1], kGridColor[2]);
  axis->GetPen()->SetColorF(kMutedTextColor[0], kMutedTextColor[1], kMutedTextColor[2]);
}

vtkSmartPointer<vtkChartXY> NewChart(const std::string& title, const ChartStyle& style) {
  auto chart = vtkSmartPointer<vtkChartXY>::New();
  chart->SetAutoAxes(false);
  chart->SetTitle(DisplayText(title));
  ApplyFont(chart->GetTitleProperties(), FontFace::kSansBold,
            static_cast<int>(std::lround(style.font_px * 1.15)));
  chart->GetAxis(vtkAxis::RIGHT)->SetVisible(false);
  chart->GetAxis(vtkAxis::TOP)->SetVisible(false);
  for (int a : {vtkAxis::LEFT, vtkAxis::BOTTOM}) {
    chart->GetAxis(a)->SetBehavior(vtkAxis::FIXED);
  }
  chart->SetShowLegend(true);
  vtkChartLegend* legend = chart->GetLegend();
  legend->SetLabelSize(style.font_px);
  ApplyFont(legend->GetLabelProperties(), FontFace::kSans, style.font_px);
  legend->GetBrush()->SetColor(255, 255, 255, 230);
  legend->GetPen()->SetColor(200, 200, 205, 255);
  legend->SetHorizontalAlignment(vtkChartLegend::RIGHT);
  legend->SetVerticalAlignment(vtkChartLegend::TOP);
  return chart;
}

void SetRange(vtkAxis* axis, double lo, double hi) {
  axis->SetBehavior(vtkAxis::FIXED);
  axis->SetMinimum(lo);
  axis->SetMaximum(hi);
  axis->SetRange(lo, hi);
}

// The x axis of the per-sample charts: sample ids as tick labels (every k-th when crowded),
// group names on the top axis, vertical separators between groups.
void SetUpSampleAxis(SampleChart* c, const CalibrationResult& result, const ChartStyle& style) {
  vtkChartXY* chart = c->chart;
  vtkAxis* bottom = chart->GetAxis(vtkAxis::BOTTOM);
  StyleAxis(bottom, "sample", style);
  SetRange(bottom, c->axis.min, c->axis.max);
  vtkNew<vtkDoubleArray> positions;
  vtkNew<vtkStringArray> labels;
  const size_t n = c->axis.order.size();
  const size_t every = std::max<size_t>(1, (n + 39) / 40);
  for (size_t k = 0; k < n; k += every) {
    positions->InsertNextValue(static_cast<double>(k));
    labels->InsertNextValue(result.samples[c->axis.order[k]].id);
  }
  bottom->SetCustomTickPositions(positions, labels);
  bottom->GetLabelProperties()->SetOrientation(90);
  bottom->GetLabelProperties()->SetJustificationToRight();
  bottom->GetLabelProperties()->SetVerticalJustificationToCentered();
  bottom->SetGridVisible(false);

  vtkAxis* top = chart->GetAxis(vtkAxis::TOP);
  top->SetVisible(true);
  StyleAxis(top, "", style);
  ApplyFont(top->GetLabelProperties(), FontFace::kSansBold, style.font_px);
  SetRange(top, c->axis.min, c->axis.max);
  vtkNew<vtkDoubleArray> group_positions;
  vtkNew<vtkStringArray> group_labels;
  for (size_t b = 0; b < c->axis.label_texts.size(); ++b) {
    group_positions->InsertNextValue(c->axis.label_centers[b]);
    group_labels->InsertNextValue(DisplayText(c->axis.label_texts[b]));
  }
  top->SetCustomTickPositions(group_positions, group_labels);
  top->SetTickLength(0);
  top->SetGridVisible(false);

  for (double s : c->axis.separators) {
    c->separators.push_back(AddLine(chart, {s, s}, {c->y_min, c->y_max}, kMutedTextColor, 1.0f,
                                    vtkPen::SOLID_LINE, ""));
  }
}

// Used samples as one line a group, rejected ones as markers per status; values above y_max
// are drawn just inside the top edge (so their markers show whole) and listed as off-scale.
void AddSampleSeries(SampleChart* c, const CalibrationResult& result,
                     const std::vector<std::optional<double>>& values, const ChartStyle& style) {
  vtkChartXY* chart = c->chart;
  const double top = c->y_max - 0.015 * (c->y_max - c->y_min);
  auto drawn = [&](int i) {
    if (*values[i] > top) c->off_scale_points.push_back({i, *values[i], result.samples[i].status});
    return std::min(*values[i], top);
  };
  bool first_used = true;
  size_t k = 0;
  for (size_t g = 0; g < c->axis.groups.size(); ++g) {
    std::vector<double> x, y;
    for (; k < c->axis.order.size() && result.samples[c->axis.order[k]].group == c->axis.groups[g];
         ++k) {
      const int i = c->axis.order[k];
      if (result.samples[i].status != SampleStatus::kUsed || !values[i]) continue;
      x.push_back(c->axis.x[i]);
      y.push_back(drawn(i));
    }
    if (x.empty()) continue;
    // A line needs two points (vtkContext2D complains otherwise): a lone sample is a marker.
    vtkPlot* line =
        AddSeries(chart, x.size() >= 2 ? vtkChart::LINE : vtkChart::POINTS, x, y,
                  StatusColor(SampleStatus::kUsed), style.line_width, first_used ? "used" : "");
    if (first_used) c->legend.push_back({"●", StatusColor(SampleStatus::kUsed), "used"});
    auto* points = vtkPlotPoints::SafeDownCast(line);
    points->SetMarkerStyle(vtkPlotPoints::CIRCLE);
    points->SetMarkerSize(style.marker_size);
    c->used.push_back(line);
    first_used = false;
  }
  const int off_scale_before = c->off_scale;
  const std::map<SampleStatus, int> markers = {{SampleStatus::kOutsideWindow, vtkPlotPoints::CROSS},
                                               {SampleStatus::kOperator, vtkPlotPoints::DIAMOND},
                                               {SampleStatus::kFitFailed, vtkPlotPoints::SQUARE},
                                               {SampleStatus::kSolveRejected, vtkPlotPoints::PLUS}};
  for (const auto& [status, marker] : markers) {
    std::vector<double> x, y;
    for (int i : c->axis.order) {
      if (result.samples[i].status != status || !values[i]) continue;
      x.push_back(c->axis.x[i]);
      y.push_back(drawn(i));
    }
    if (x.empty()) continue;
    vtkPlot* plot = AddPoints(chart, x, y, StatusColor(status), marker, style.marker_size * 1.4f,
                              StatusLabel(status));
    plot->SetWidth(style.line_width);
    c->rejected[status] = plot;
    const char* symbol = marker == vtkPlotPoints::CROSS     ? "×"
                         : marker == vtkPlotPoints::DIAMOND ? "◆"
                         : marker == vtkPlotPoints::PLUS    ? "+"
                                                            : "■";
    c->legend.push_back({symbol, StatusColor(status), StatusLabel(status)});
  }
  c->off_scale = static_cast<int>(c->off_scale_points.size());
  if (c->off_scale > off_scale_before) {
    c->legend.push_back(
        {"↑", kMutedTextColor,
         Format("%d above the axis (value shown)", c->off_scale - off_scale_before)});
  }
}

// The overlaid earlier result (values per session index, nullopt: none), under the series
// added after it; returns its legend entries, for after this result's.
std::vector<LegendEntry> AddOverlaySeries(SampleChart* c, const CalibrationResult& overlay,
                                          const std::vector<std::optional<double>>& values,
                                          const ChartStyle& style) {
  const double top = c->y_max - 0.015 * (c->y_max - c->y_min);
  std::vector<double> ux, uy, rx, ry;
  for (int i : c->axis.order) {
    if (i >= static_cast<int>(values.size()) || !values[i]) continue;
    const bool used = overlay.samples[i].status == SampleStatus::kUsed;
    c->overlay_off_scale += *values[i] > top;
    (used ? ux : rx).push_back(c->axis.x[i]);
    (used ? uy : ry).push_back(std::min(*values[i], top));
  }
  std::vector<LegendEntry> legend;
  const std::string above =
      c->overlay_off_scale > 0 ? Format(", %d above the axis", c->overlay_off_scale) : "";
  if (!ux.empty()) {
    c->overlay_used = AddPoints(c->chart, ux, uy, kOverlayColor, vtkPlotPoints::CIRCLE,
                                style.marker_size * 1.7f, "A");
    legend.push_back({"●", kOverlayColor, "A (pinned)" + above});
  }
  if (!rx.empty()) {
    c->overlay_rejected = AddPoints(c->chart, rx, ry, kOverlayColor, vtkPlotPoints::CROSS,
                                    style.marker_size * 1.4f, "A rejected");
    c->overlay_rejected->SetWidth(style.line_width);
    legend.push_back({"×", kOverlayColor, ux.empty() ? "A rejected" + above : "A rejected"});
  }
  return legend;
}

// The values of `overlay` when it is a result of the same session as `result` (its samples
// in the same order); empty otherwise.
std::vector<std::optional<double>> OverlayValues(const CalibrationResult& result,
                                                 const CalibrationResult* overlay,
                                                 double SampleResult::*value) {
  std::vector<std::optional<double>> values;
  if (overlay == nullptr || overlay->samples.size() != result.samples.size()) return values;
  values.resize(overlay->samples.size());
  for (size_t i = 0; i < overlay->samples.size(); ++i) {
    const SampleResult& s = overlay->samples[i];
    if (s.id != result.samples[i].id) return {};
    if (s.arc.ok) values[i] = s.*value;
  }
  return values;
}

}  // namespace

ChartMargins DefaultMargins(const ChartStyle& style, double bottom_label_lines, bool top_axis) {
  const int f = style.font_px;
  ChartMargins m;
  m.left = static_cast<int>(f * 5.2);
  m.bottom = static_cast<int>(f * (2.6 + bottom_label_lines));
  m.right = static_cast<int>(f * 1.2);
  m.top = static_cast<int>(f * (top_axis ? 3.9 : 2.6));
  return m;
}

void PlaceChart(vtkChartXY* chart, int width, int height, const ChartMargins& m) {
  chart->SetLayoutStrategy(vtkChart::AXES_TO_RECT);
  chart->SetSize(vtkRectf(static_cast<float>(m.left), static_cast<float>(m.bottom),
                          static_cast<float>(std::max(10, width - m.left - m.right)),
                          static_cast<float>(std::max(10, height - m.bottom - m.top))));
}

SampleAxis MakeSampleAxis(const CalibrationResult& result) {
  SampleAxis axis;
  const int n = static_cast<int>(result.samples.size());
  axis.x.assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    const std::string& g = result.samples[i].group;
    if (std::find(axis.groups.begin(), axis.groups.end(), g) == axis.groups.end()) {
      axis.groups.push_back(g);
    }
  }
  std::vector<int> sizes;
  for (size_t g = 0; g < axis.groups.size(); ++g) {
    const double first = static_cast<double>(axis.order.size());
    for (int i = 0; i < n; ++i) {
      if (result.samples[i].group != axis.groups[g]) continue;
      axis.x[i] = static_cast<double>(axis.order.size());
      axis.order.push_back(i);
    }
    const double last = static_cast<double>(axis.order.size()) - 1;
    axis.group_centers.push_back(0.5 * (first + last));
    sizes.push_back(static_cast<int>(last - first + 1));
  }
  // Blocks: each group of 3 or more, and each run of smaller groups.
  constexpr int kBlock = 3;
  size_t g = 0;
  while (g < axis.groups.size()) {
    size_t end = g + 1;
    if (sizes[g] < kBlock) {
      while (end < axis.groups.size() && sizes[end] < kBlock) ++end;
    }
    const double first = axis.group_centers[g] - 0.5 * (sizes[g] - 1);
    const double last = axis.group_centers[end - 1] + 0.5 * (sizes[end - 1] - 1);
    axis.label_centers.push_back(0.5 * (first + last));
    axis.label_texts.push_back(end == g + 1 ? (sizes[g] >= kBlock ? "group " : "") + axis.groups[g]
                                            : axis.groups[g] + "–" + axis.groups[end - 1]);
    if (end < axis.groups.size()) axis.separators.push_back(last + 0.5);
    g = end;
  }
  axis.min = -0.5;
  axis.max = std::max(0.5, n - 0.5);
  return axis;
}

double DefaultDeltaDThreshold(const CalibrationResult& result) {
  double sum = 0.0;
  int dof = 0;
  for (const GroupStats& g : result.groups) {
    if (g.used < 2) continue;
    sum += g.sigma * g.sigma * (g.used - 1);
    dof += g.used - 1;
  }
  if (dof > 0) return 2.0 * std::sqrt(sum / dof);
  double ss = 0.0;
  int count = 0;
  for (const SampleResult& s : result.samples) {
    if (s.status != SampleStatus::kUsed) continue;
    ss += s.delta_d * s.delta_d;
    ++count;
  }
  return count > 0 ? 2.0 * std::sqrt(ss / count) : 0.0;
}

vtkSmartPointer<vtkChartXY> BuildVerifyChart(const VerifyResult& result, const ChartStyle& style) {
  auto chart = NewChart(
      "Each pose's sphere centre under the reference: distance from the common "
      "centre, in its 1 σ",
      style);
  std::vector<double> x, near, far;
  vtkNew<vtkDoubleArray> positions;
  vtkNew<vtkStringArray> labels;
  double top = 3.5;
  for (const VerifySample& s : result.samples) {
    if (!s.used) continue;
    const double k = static_cast<double>(x.size());
    x.push_back(k);
    near.push_back(s.offset_sigma <= 3.0 ? s.offset_sigma : 0.0);
    far.push_back(s.offset_sigma > 3.0 ? s.offset_sigma : 0.0);
    positions->InsertNextValue(k);
    labels->InsertNextValue(s.id);
    top = std::max(top, s.offset_sigma * 1.12);
  }
  const double hi = std::max(1.0, static_cast<double>(x.size())) - 0.5;
  vtkAxis* bottom = chart->GetAxis(vtkAxis::BOTTOM);
  StyleAxis(bottom, "pose", style);
  SetRange(bottom, -0.5, hi);
  bottom->SetCustomTickPositions(positions, labels);
  bottom->SetGridVisible(false);
  vtkAxis* left = chart->GetAxis(vtkAxis::LEFT);
  StyleAxis(left, "distance (σ)", style);
  SetRange(left, 0.0, top);
  left->SetGridVisible(true);
  AddSeries(chart, vtkChart::BAR, x, near, okabe_ito::kBlue, 1.0f, "within 3 σ");
  AddSeries(chart, vtkChart::BAR, x, far, okabe_ito::kVermillion, 1.0f, "beyond 3 σ");
  AddLine(chart, {-0.5, hi}, {3.0, 3.0}, okabe_ito::kVermillion, style.line_width,
          vtkPen::DASH_LINE, "3 σ");
  return chart;
}

std::string OffScaleLabel(double value) { return Format("↑%.3g", value); }

DeltaDChart BuildDeltaDChart(const CalibrationResult& result, const ChartStyle& style,
                             std::optional<double> threshold_mm, std::optional<double> y_max,
                             const CalibrationResult* overlay) {
  DeltaDChart c;
  c.chart = NewChart("Centre deviation per sample, ΔD (paper eq. 13): consistency", style);
  c.axis = MakeSampleAxis(result);
  c.threshold_mm = threshold_mm ? *threshold_mm : DefaultDeltaDThreshold(result);
  std::vector<std::optional<double>> values(result.samples.size());
  double top = c.threshold_mm;
  for (size_t i = 0; i < result.samples.size(); ++i) {
    const SampleResult& s = result.samples[i];
    if (!s.arc.ok) continue;
    values[i] = s.delta_d;
    if (s.status == SampleStatus::kUsed) top = std::max(top, s.delta_d);
  }
  // Rejected samples can be far off: the scale follows the used ones and the threshold.
  if (!(top > 0)) {
    for (const auto& v : values) top = std::max(top, v.value_or(0.0));
  }
  if (!(top > 0)) top = 0.1;
  c.y_min = 0.0;
  c.y_max = y_max && *y_max > 0 ? *y_max : top * 1.12;
  vtkAxis* left = c.chart->GetAxis(vtkAxis::LEFT);
  StyleAxis(left, "ΔD (mm)", style);
  SetRange(left, c.y_min, c.y_max);
  left->SetGridVisible(true);
  SetUpSampleAxis(&c, result, style);
  if (c.threshold_mm > 0) {
    c.threshold = AddLine(c.chart, {c.axis.min, c.axis.max}, {c.threshold_mm, c.threshold_mm},
                          okabe_ito::kVermillion, style.line_width, vtkPen::DASH_LINE,
                          Format("flag %.3f mm (2× pooled σ)", c.threshold_mm));
    c.legend.push_back(
        {"╌╌", okabe_ito::kVermillion,
         Format(threshold_mm ? "flag %.3f mm" : "flag %.3f mm (2× pooled σ)", c.threshold_mm)});
  }
  const std::vector<std::optional<double>> a =
      OverlayValues(result, overlay, &SampleResult::delta_d);
  const std::vector<LegendEntry> a_legend =
      a.empty() ? std::vector<LegendEntry>() : AddOverlaySeries(&c, *overlay, a, style);
  AddSampleSeries(&c, result, values, style);
  c.legend.insert(c.legend.end(), a_legend.begin(), a_legend.end());
  c.chart->SetShowLegend(false);
  return c;
}

RatioChart BuildRatioChart(const CalibrationResult& result, const ChartStyle& style,
                           const CalibrationResult* overlay) {
  RatioChart c;
  // The R of every r/R: the estimated one (with its 1 sigma) when the radius was estimated.
  c.chart = NewChart(result.std_radius_mm > 0 ? Format("r/R, R estimated %.4f ± %.4f mm",
                                                       result.ratio_radius_mm, result.std_radius_mm)
                                              : std::string("Arc radius over sphere radius, r/R"),
                     style);
  c.axis = MakeSampleAxis(result);
  c.window_applied = result.window.has_value();
  c.window_bounds = result.window.value_or(std::array<double, 2>{0.6, 0.92});
  c.y_min = 0.0;
  c.y_max = 1.08;
  vtkAxis* left = c.chart->GetAxis(vtkAxis::LEFT);
  StyleAxis(left, "r/R", style);
  SetRange(left, c.y_min, c.y_max);
  left->SetGridVisible(true);
  {
    vtkNew<vtkDoubleArray> ticks;
    for (double t = 0.0; t <= 1.0001; t += 0.2) ticks->InsertNextValue(t);
    left->SetCustomTickPositions(ticks);
  }
  // The window, shaded.
  {
    auto table = vtkSmartPointer<vtkTable>::New();
    vtkNew<vtkDoubleArray> x, lo, hi;
    x->SetName("x");
    lo->SetName("lo");
    hi->SetName("hi");
    // Three points: vtkPlotArea (9.1) draws nothing for a strip of only two.
    for (double v : {c.axis.min, 0.5 * (c.axis.min + c.axis.max), c.axis.max}) {
      x->InsertNextValue(v);
      lo->InsertNextValue(c.window_bounds[0]);
      hi->InsertNextValue(c.window_bounds[1]);
    }
    table->AddColumn(x);
    table->AddColumn(lo);
    table->AddColumn(hi);
    c.window = vtkPlotArea::SafeDownCast(c.chart->AddPlot(vtkChart::AREA));
    c.window->SetInputData(table);
    c.window->SetInputArray(0, "x");
    c.window->SetInputArray(1, "lo");
    c.window->SetInputArray(2, "hi");
    const auto b = ToBytes(okabe_ito::kBluishGreen);
    c.window->SetColor(b[0], b[1], b[2], c.window_applied ? 70 : 40);
    const std::string label =
        Format(c.window_applied ? "window [%.2f, %.2f]" : "paper window [%.2f, %.2f], not applied",
               c.window_bounds[0], c.window_bounds[1]);
    c.window->SetLabel(DisplayText(label));
    const double a = c.window_applied ? 70 / 255.0 : 40 / 255.0;
    const Rgb shade = {1 - a + a * okabe_ito::kBluishGreen[0],
                       1 - a + a * okabe_ito::kBluishGreen[1],
                       1 - a + a * okabe_ito::kBluishGreen[2]};
    c.legend.push_back({"█", shade, label});
  }
  SetUpSampleAxis(&c, result, style);
  std::vector<std::optional<double>> values(result.samples.size());
  for (size_t i = 0; i < result.samples.size(); ++i) {
    if (result.samples[i].arc.ok) values[i] = result.samples[i].r_over_R;
  }
  const std::vector<std::optional<double>> a =
      OverlayValues(result, overlay, &SampleResult::r_over_R);
  const std::vector<LegendEntry> a_legend =
      a.empty() ? std::vector<LegendEntry>() : AddOverlaySeries(&c, *overlay, a, style);
  AddSampleSeries(&c, result, values, style);
  c.legend.insert(c.legend.end(), a_legend.begin(), a_legend.end());
  c.chart->SetShowLegend(false);
  return c;
}

ProfileChart BuildProfileChart(const Session& session, const CalibrationResult& result, int sample,
                               const ChartStyle& style, double inlier_threshold_mm) {
  ProfileChart c;
  const Sample& s = session.samples[sample];
  const SampleResult& r = result.samples[sample];
  const ArcFit& fit = r.arc;
  const std::string u_name = AxisName(session.profile_axes[0]);
  const std::string v_name = AxisName(session.profile_axes[1]);
  std::vector<bool> inlier(s.profile.size(), false);
  for (int idx : fit.inliers) {
    if (idx >= 0 && idx < static_cast<int>(inlier.size())) inlier[idx] = true;
  }
  const bool have_circle = fit.radius > 0 && std::isfinite(fit.radius);
  std::vector<double> iu, iv, ou, ov, ir, orr, iru, oru;
  for (size_t k = 0; k < s.profile.size(); ++k) {
    const Eigen::Vector2d& p = s.profile[k];
    if (!p.allFinite()) continue;
    c.data_bounds.extend(p);
    (inlier[k] ? iu : ou).push_back(p.x());
    (inlier[k] ? iv : ov).push_back(p.y());
  }
  // Residual scale: about five RMS of the fit, so systematic patterns show; outliers clamp.
  c.residual_limit_mm = std::max(0.01, 5.0 * fit.rms);
  {
    const double p = std::pow(10.0, std::floor(std::log10(c.residual_limit_mm)));
    for (double m : {1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0}) {
      if (m * p >= c.residual_limit_mm * (1 - 1e-9)) {
        c.residual_limit_mm = m * p;
        break;
      }
    }
  }
  if (have_circle) {
    for (size_t k = 0; k < s.profile.size(); ++k) {
      const Eigen::Vector2d& p = s.profile[k];
      if (!p.allFinite()) continue;
      double e = (p - fit.center).norm() - fit.radius;
      if (std::abs(e) > c.residual_limit_mm) {
        e = std::copysign(c.residual_limit_mm, e);
        ++c.clamped_residuals;
      }
      (inlier[k] ? iru : oru).push_back(p.x());
      (inlier[k] ? ir : orr).push_back(e);
    }
  }

  c.profile = NewChart("", style);
  c.profile->GetLegend()->SetHorizontalAlignment(vtkChartLegend::CENTER);
  StyleAxis(c.profile->GetAxis(vtkAxis::BOTTOM), "sensor " + u_name + " (mm)", style);
  StyleAxis(c.profile->GetAxis(vtkAxis::LEFT), "sensor " + v_name + " (mm)", style);
  c.profile->GetAxis(vtkAxis::LEFT)->SetGridVisible(true);
  c.profile->GetAxis(vtkAxis::BOTTOM)->SetGridVisible(true);
  if (have_circle) {
    const auto [a0, a1] = ArcAngleRange(s.profile, fit);
    auto arc = [&](double from, double to, int steps, std::vector<double>* u,
                   std::vector<double>* v) {
      for (int k = 0; k <= steps; ++k) {
        const double a = from + (to - from) * k / steps;
        u->push_back(fit.center.x() + fit.radius * std::cos(a));
        v->push_back(fit.center.y() + fit.radius * std::sin(a));
        c.data_bounds.extend(Eigen::Vector2d(u->back(), v->back()));
      }
    };
    // The circle continued a little beyond the arc, dashed, so its curvature shows.
    const double extra = std::min(20.0 * kPi / 180.0, 0.5 * (2 * kPi - (a1 - a0)));
    if (extra > 0) {
      std::vector<double> u1, v1, u2, v2;
      arc(a1, a1 + extra, 24, &u1, &v1);
      arc(a0 - extra, a0, 24, &u2, &v2);
      c.circle = AddLine(c.profile, u1, v1, kMutedTextColor, 1.2f, vtkPen::DASH_LINE,
                         Format("fitted circle, r = %.3f mm", fit.radius));
      AddLine(c.profile, u2, v2, kMutedTextColor, 1.2f, vtkPen::DASH_LINE, "");
    }
  }
  c.inliers =
      AddPoints(c.profile, iu, iv, okabe_ito::kSkyBlue, vtkPlotPoints::CIRCLE,
                style.marker_size * 0.55f, iu.empty() ? "" : Format("arc points (%zu)", iu.size()));
  if (!ou.empty()) {
    c.outliers = AddPoints(c.profile, ou, ov, okabe_ito::kVermillion, vtkPlotPoints::CROSS,
                           style.marker_size * 0.8f, Format("other points (%zu)", ou.size()));
  }
  if (have_circle) {
    // Over the points, thin, so the fit shows through the band of points.
    const auto [a0, a1] = ArcAngleRange(s.profile, fit);
    std::vector<double> au, av;
    for (int k = 0; k <= 180; ++k) {
      const double a = a0 + (a1 - a0) * k / 180;
      au.push_back(fit.center.x() + fit.radius * std::cos(a));
      av.push_back(fit.center.y() + fit.radius * std::sin(a));
      c.data_bounds.extend(Eigen::Vector2d(au.back(), av.back()));
    }
    c.arc = AddLine(c.profile, au, av, okabe_ito::kBlack, std::max(1.0f, style.line_width * 0.6f),
                    vtkPen::SOLID_LINE,
                    c.circle ? "fitted arc" : Format("fitted circle, r = %.3f mm", fit.radius));
  }
  if (!iu.empty())
    c.legend.push_back({"●", okabe_ito::kSkyBlue, Format("arc points (%zu)", iu.size())});
  if (c.arc != nullptr)
    c.legend.push_back({"━", okabe_ito::kBlack, c.circle ? "fitted arc" : "fitted circle"});
  if (c.circle != nullptr) {
    c.legend.push_back(
        {"╌╌", kMutedTextColor, Format("circle continued, r = %.3f mm", fit.radius)});
  }
  if (have_circle && fit.ok) {
    // Zoom on the arc: points far from it (the table, stray returns) would shrink it to a dot.
    Eigen::AlignedBox2d arc_box;
    for (vtkPlot* plot : {c.arc, c.circle}) {
      if (plot == nullptr) continue;
      for (vtkIdType k = 0; k < plot->GetInput()->GetNumberOfRows(); ++k) {
        arc_box.extend(Eigen::Vector2d(plot->GetInput()->GetValue(k, 0).ToDouble(),
                                       plot->GetInput()->GetValue(k, 1).ToDouble()));
      }
    }
    const Eigen::Vector2d grow = (arc_box.sizes() * 0.12).cwiseMax(Eigen::Vector2d::Constant(2.0));
    c.data_bounds = Eigen::AlignedBox2d(arc_box.min() - grow, arc_box.max() + grow);
    for (const Eigen::Vector2d& p : s.profile) {
      c.points_outside_view += p.allFinite() && !c.data_bounds.contains(p);
    }
    if (c.outliers != nullptr && c.points_outside_view > 0) {
      c.outliers->SetLabel(DisplayText(
          Format("other points (%zu, %d outside the view)", ou.size(), c.points_outside_view)));
    }
  }
  if (c.outliers != nullptr) {
    c.legend.push_back({"×", okabe_ito::kVermillion, c.outliers->GetLabel()});
  }
  if (c.data_bounds.isEmpty())
    c.data_bounds.extend(Eigen::Vector2d(-1, -1)).extend(Eigen::Vector2d(1, 1));

  c.residuals = NewChart("", style);
  StyleAxis(c.residuals->GetAxis(vtkAxis::BOTTOM), "sensor " + u_name + " (mm)", style);
  StyleAxis(c.residuals->GetAxis(vtkAxis::LEFT), "residual (mm)", style);
  c.residuals->GetAxis(vtkAxis::LEFT)->SetGridVisible(true);
  c.residuals->GetAxis(vtkAxis::BOTTOM)->SetGridVisible(true);
  SetRange(c.residuals->GetAxis(vtkAxis::LEFT), -c.residual_limit_mm * 1.12,
           c.residual_limit_mm * 1.12);
  {
    vtkNew<vtkDoubleArray> ticks;
    for (double t : {-c.residual_limit_mm, 0.0, c.residual_limit_mm}) ticks->InsertNextValue(t);
    c.residuals->GetAxis(vtkAxis::LEFT)->SetCustomTickPositions(ticks);
  }
  c.residuals->SetShowLegend(false);
  if (inlier_threshold_mm <= c.residual_limit_mm) {
    for (double sign : {-1.0, 1.0}) {
      AddLine(c.residuals, {c.data_bounds.min().x(), c.data_bounds.max().x()},
              {sign * inlier_threshold_mm, sign * inlier_threshold_mm}, kMutedTextColor, 1.0f,
              vtkPen::DASH_LINE, "");
    }
  }
  c.inlier_residuals = AddPoints(c.residuals, iru, ir, okabe_ito::kBlue, vtkPlotPoints::CIRCLE,
                                 style.marker_size * 0.45f, "");
  if (!oru.empty()) {
    c.outlier_residuals = AddPoints(c.residuals, oru, orr, okabe_ito::kVermillion,
                                    vtkPlotPoints::CROSS, style.marker_size * 0.7f, "");
  }
  return c;
}

void SetEqualAspect(vtkChartXY* chart, const Eigen::AlignedBox2d& bounds, int width, int height,
                    const ChartMargins& m) {
  const double w = std::max(10, width - m.left - m.right);
  const double h = std::max(10, height - m.bottom - m.top);
  const Eigen::Vector2d size = bounds.sizes().cwiseMax(1e-3) * 1.08;
  const double mm_per_px = std::max(size.x() / w, size.y() / h);
  const Eigen::Vector2d mid = bounds.center();
  SetRange(chart->GetAxis(vtkAxis::BOTTOM), mid.x() - 0.5 * w * mm_per_px,
           mid.x() + 0.5 * w * mm_per_px);
  SetRange(chart->GetAxis(vtkAxis::LEFT), mid.y() - 0.5 * h * mm_per_px,
           mid.y() + 0.5 * h * mm_per_px);
}

}  // namespace spherecal
