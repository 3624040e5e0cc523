// The charts' builders, checked on their data (no rendering).
#include "views/charts.h"

#include <gtest/gtest.h>

#include <cmath>

#include <vtkAxis.h>
#include <vtkDataArray.h>
#include <vtkTable.h>

#include "views/test_util.h"

namespace spherecal {
namespace {

using testing_util::DefaultSimulation;
using testing_util::TruthResult;

vtkIdType Rows(vtkPlot* plot) { return plot->GetInput()->GetNumberOfRows(); }

double Value(vtkPlot* plot, vtkIdType row, int column) {
  return plot->GetInput()->GetValue(row, column).ToDouble();
}

TEST(ChartsTest, SampleAxisGroupsSamplesWithSeparators) {
  CalibrationResult r;
  for (const char* g : {"a", "b", "a", "c", "b", "a"}) {
    SampleResult s;
    s.id = std::string(g) + std::to_string(r.samples.size());
    s.group = g;
    r.samples.push_back(s);
  }
  const SampleAxis axis = MakeSampleAxis(r);
  EXPECT_EQ(axis.groups, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(axis.order, (std::vector<int>{0, 2, 5, 1, 4, 3}));
  EXPECT_EQ(axis.x, (std::vector<double>{0, 3, 1, 5, 4, 2}));
  EXPECT_EQ(axis.group_centers, (std::vector<double>{1.0, 3.5, 5.0}));
  // Blocks: group a (3 samples), then b and c (2 and 1) as one run.
  EXPECT_EQ(axis.separators, (std::vector<double>{2.5}));
  EXPECT_EQ(axis.label_texts, (std::vector<std::string>{"group a", "b–c"}));
  EXPECT_EQ(axis.label_centers, (std::vector<double>{1.0, 4.0}));
  EXPECT_DOUBLE_EQ(axis.min, -0.5);
  EXPECT_DOUBLE_EQ(axis.max, 5.5);
}

TEST(ChartsTest, DeltaDChartHasOnePointPerSampleAndTheThreshold) {
  const SimulatedSession& sim = DefaultSimulation();
  const CalibrationResult result = TruthResult(sim, std::array<double, 2>{0.6, 0.92}, {"y05"});
  const DeltaDChart c = BuildDeltaDChart(result, ChartStyle());
  int used = 0, outside = 0, op = 0;
  for (const SampleResult& s : result.samples) {
    used += s.status == SampleStatus::kUsed;
    outside += s.status == SampleStatus::kOutsideWindow;
    op += s.status == SampleStatus::kOperator;
  }
  ASSERT_GT(outside, 0);
  vtkIdType plotted = 0;
  ASSERT_EQ(c.used.size(), 3u) << "one line a group";
  for (vtkPlot* p : c.used) plotted += Rows(p);
  EXPECT_EQ(plotted, used);
  ASSERT_EQ(c.rejected.count(SampleStatus::kOutsideWindow), 1u);
  ASSERT_EQ(c.rejected.count(SampleStatus::kOperator), 1u);
  EXPECT_EQ(Rows(c.rejected.at(SampleStatus::kOutsideWindow)), outside);
  EXPECT_EQ(Rows(c.rejected.at(SampleStatus::kOperator)), op);
  // The used values are eq. 13's, at their sample's x.
  for (vtkIdType k = 0; k < Rows(c.used[0]); ++k) {
    const int x = static_cast<int>(Value(c.used[0], k, 0));
    const int i = c.axis.order[x];
    EXPECT_EQ(result.samples[i].status, SampleStatus::kUsed);
    EXPECT_DOUBLE_EQ(Value(c.used[0], k, 1), std::min(result.samples[i].delta_d, c.y_max));
  }
  // Threshold: twice the pooled sigma, as a horizontal line across the chart.
  double ss = 0;
  int dof = 0;
  for (const GroupStats& g : result.groups) {
    ss += g.sigma * g.sigma * (g.used - 1);
    dof += g.used - 1;
  }
  EXPECT_NEAR(c.threshold_mm, 2.0 * std::sqrt(ss / dof), 1e-12);
  ASSERT_NE(c.threshold, nullptr);
  ASSERT_EQ(Rows(c.threshold), 2);
  EXPECT_DOUBLE_EQ(Value(c.threshold, 0, 1), c.threshold_mm);
  EXPECT_DOUBLE_EQ(Value(c.threshold, 1, 1), c.threshold_mm);
  EXPECT_DOUBLE_EQ(Value(c.threshold, 0, 0), c.axis.min);
  EXPECT_DOUBLE_EQ(Value(c.threshold, 1, 0), c.axis.max);
  EXPECT_GT(c.y_max, c.threshold_mm);
  EXPECT_EQ(c.separators.size(), 2u);
  EXPECT_DOUBLE_EQ(c.chart->GetAxis(vtkAxis::LEFT)->GetMaximum(), c.y_max);
  EXPECT_EQ(c.chart->GetAxis(vtkAxis::LEFT)->GetTitle(), "ΔD (mm)");
  EXPECT_FALSE(c.legend.empty());
}

TEST(ChartsTest, DeltaDThresholdCanBeGivenAndOffScaleValuesClamp) {
  const SimulatedSession& sim = DefaultSimulation();
  CalibrationResult result = TruthResult(sim, std::array<double, 2>{0.6, 0.92});
  int rejected = -1;
  for (size_t i = 0; i < result.samples.size(); ++i) {
    if (result.samples[i].status == SampleStatus::kOutsideWindow) rejected = static_cast<int>(i);
  }
  ASSERT_GE(rejected, 0);
  result.samples[rejected].delta_d = 50.0;
  const DeltaDChart c = BuildDeltaDChart(result, ChartStyle(), 0.2);
  EXPECT_DOUBLE_EQ(c.threshold_mm, 0.2);
  EXPECT_LT(c.y_max, 1.0) << "the scale follows the used samples, not the far-off one";
  EXPECT_GE(c.off_scale, 1);
  vtkPlot* p = c.rejected.at(SampleStatus::kOutsideWindow);
  double top = 0;
  for (vtkIdType k = 0; k < Rows(p); ++k) top = std::max(top, Value(p, k, 1));
  EXPECT_LE(top, c.y_max);
  EXPECT_GE(top, 0.98 * c.y_max) << "drawn at the top edge";
}

// Issue 19 #6: with the axis top given (the window keeps one per session), used values above it
// are listed with their values and drawn inside the axes, never pinned silently.
TEST(ChartsTest, DeltaDAxisTopCanBeKeptAndValuesAboveItAreListed) {
  const SimulatedSession& sim = DefaultSimulation();
  const CalibrationResult result = TruthResult(sim, std::nullopt);
  const DeltaDChart automatic = BuildDeltaDChart(result, ChartStyle());
  EXPECT_TRUE(automatic.off_scale_points.empty()) << "the automatic axis shows every used value";
  const double top = 0.5 * automatic.y_max;
  const DeltaDChart kept = BuildDeltaDChart(result, ChartStyle(), std::nullopt, top);
  EXPECT_DOUBLE_EQ(kept.y_max, top);
  EXPECT_DOUBLE_EQ(kept.chart->GetAxis(vtkAxis::LEFT)->GetMaximum(), top);
  size_t above = 0;
  for (const SampleResult& s : result.samples) above += s.arc.ok && s.delta_d > 0.985 * top;
  ASSERT_GT(above, 0u);
  EXPECT_EQ(kept.off_scale_points.size(), above);
  EXPECT_EQ(kept.off_scale, static_cast<int>(above));
  for (const SampleChart::OffScale& p : kept.off_scale_points) {
    EXPECT_DOUBLE_EQ(p.value, result.samples[p.sample].delta_d);
    EXPECT_EQ(p.status, result.samples[p.sample].status);
  }
  for (vtkPlot* p : kept.used) {
    for (vtkIdType k = 0; k < Rows(p); ++k) EXPECT_LT(Value(p, k, 1), top) << "inside the axes";
  }
  EXPECT_EQ(kept.legend.back().symbol, "↑");
  EXPECT_EQ(OffScaleLabel(0.66512), "↑0.665");
}

// Index of `plot` in `chart`'s drawing order (-1: not in it).
int PlotIndex(vtkChartXY* chart, vtkPlot* plot) {
  for (vtkIdType k = 0; k < chart->GetNumberOfPlots(); ++k) {
    if (chart->GetPlot(k) == plot) return static_cast<int>(k);
  }
  return -1;
}

// Issue 19, A/B: an earlier result (A) overlaid in grey, at its own values, under this one's.
TEST(ChartsTest, AnOverlaidResultIsDrawnGreyUnderThisOne) {
  const SimulatedSession& sim = DefaultSimulation();
  CalibrationResult a = TruthResult(sim, std::nullopt);
  const CalibrationResult b = TruthResult(sim, std::array<double, 2>{0.6, 0.92});
  for (size_t i = 0; i < a.samples.size(); ++i) a.samples[i].delta_d += 0.001 * i;
  ASSERT_EQ(a.samples[2].status, SampleStatus::kUsed);
  a.samples[2].status = SampleStatus::kOperator;
  --a.used;
  const DeltaDChart plain = BuildDeltaDChart(b, ChartStyle(), std::nullopt, 10.0);
  EXPECT_EQ(plain.overlay_used, nullptr);
  EXPECT_EQ(plain.overlay_rejected, nullptr);
  const DeltaDChart c = BuildDeltaDChart(b, ChartStyle(), std::nullopt, 10.0, &a);
  ASSERT_NE(c.overlay_used, nullptr);
  ASSERT_NE(c.overlay_rejected, nullptr);
  EXPECT_EQ(Rows(c.overlay_used), a.used);
  EXPECT_EQ(Rows(c.overlay_rejected), 1);
  for (vtkIdType k = 0; k < Rows(c.overlay_used); ++k) {
    const int i = c.axis.order[static_cast<int>(Value(c.overlay_used, k, 0))];
    EXPECT_EQ(a.samples[i].status, SampleStatus::kUsed);
    EXPECT_DOUBLE_EQ(Value(c.overlay_used, k, 1), a.samples[i].delta_d) << "A's value, not B's";
  }
  EXPECT_DOUBLE_EQ(Value(c.overlay_rejected, 0, 0), c.axis.x[2]);
  unsigned char rgb[3];
  c.overlay_used->GetColor(rgb);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(rgb[k], kOverlayColor[k] * 255, 1.0);
  for (vtkPlot* used : c.used)
    EXPECT_LT(PlotIndex(c.chart, c.overlay_used), PlotIndex(c.chart, used));
  for (const auto& [status, plot] : c.rejected) {
    EXPECT_LT(PlotIndex(c.chart, c.overlay_rejected), PlotIndex(c.chart, plot));
  }
  EXPECT_EQ(c.legend.size(), plain.legend.size() + 2);
  EXPECT_EQ(c.legend[c.legend.size() - 2].label, "A (pinned)");
  // Off the kept axis: drawn inside it and counted.
  const DeltaDChart low = BuildDeltaDChart(b, ChartStyle(), std::nullopt, 0.01, &a);
  EXPECT_GT(low.overlay_off_scale, 0);
  for (vtkIdType k = 0; k < Rows(low.overlay_used); ++k) {
    EXPECT_LT(Value(low.overlay_used, k, 1), 0.01);
  }
  EXPECT_NE(low.legend[low.legend.size() - 2].label.find("above the axis"), std::string::npos);
  // The r/R chart too; a result of another session (other ids) is not overlaid.
  const RatioChart ratio = BuildRatioChart(b, ChartStyle(), &a);
  ASSERT_NE(ratio.overlay_used, nullptr);
  EXPECT_EQ(Rows(ratio.overlay_used), a.used);
  CalibrationResult other = a;
  other.samples[0].id = "foreign";
  EXPECT_EQ(BuildRatioChart(b, ChartStyle(), &other).overlay_used, nullptr);
}

TEST(ChartsTest, RatioChartShadesTheWindow) {
  const SimulatedSession& sim = DefaultSimulation();
  const RatioChart applied =
      BuildRatioChart(TruthResult(sim, std::array<double, 2>{0.55, 0.9}), ChartStyle());
  ASSERT_NE(applied.window, nullptr);
  EXPECT_TRUE(applied.window_applied);
  vtkTable* t = applied.window->GetInput();
  ASSERT_GE(t->GetNumberOfRows(), 3) << "vtkPlotArea draws nothing for fewer";
  for (vtkIdType k = 0; k < t->GetNumberOfRows(); ++k) {
    EXPECT_DOUBLE_EQ(t->GetValueByName(k, "lo").ToDouble(), 0.55);
    EXPECT_DOUBLE_EQ(t->GetValueByName(k, "hi").ToDouble(), 0.9);
  }
  EXPECT_DOUBLE_EQ(t->GetValueByName(0, "x").ToDouble(), applied.axis.min);
  EXPECT_DOUBLE_EQ(t->GetValueByName(t->GetNumberOfRows() - 1, "x").ToDouble(), applied.axis.max);

  const RatioChart none = BuildRatioChart(TruthResult(sim), ChartStyle());
  EXPECT_FALSE(none.window_applied);
  EXPECT_EQ(none.window_bounds, (std::array<double, 2>{0.6, 0.92})) << "the paper's, for reference";
  vtkIdType points = 0;
  for (vtkPlot* p : none.used) points += Rows(p);
  EXPECT_EQ(points, 30);
  EXPECT_TRUE(none.rejected.empty());
  EXPECT_GE(none.y_max, 1.02);
}

TEST(ChartsTest, ProfileChartSplitsInliersAndOutliersAndShowsResiduals) {
  SimulatorOptions o;
  o.background = true;  // Table points: outliers of the arc fit.
  const SimulatedSession sim = Simulate(o);
  const CalibrationResult result = TruthResult(sim);
  int sample = -1;
  for (size_t i = 0; i < result.samples.size() && sample < 0; ++i) {
    const SampleResult& r = result.samples[i];
    if (r.arc.ok && r.arc.inliers.size() < sim.session.samples[i].profile.size()) {
      sample = static_cast<int>(i);
    }
  }
  ASSERT_GE(sample, 0) << "no profile with points off the sphere";
  const ProfileChart c = BuildProfileChart(sim.session, result, sample, ChartStyle());
  ASSERT_NE(c.inliers, nullptr);
  ASSERT_NE(c.outliers, nullptr);
  ASSERT_NE(c.arc, nullptr);
  const ArcFit& fit = result.samples[sample].arc;
  EXPECT_EQ(Rows(c.inliers), static_cast<vtkIdType>(fit.inliers.size()));
  EXPECT_EQ(Rows(c.inliers) + Rows(c.outliers),
            static_cast<vtkIdType>(sim.session.samples[sample].profile.size()));
  EXPECT_EQ(Rows(c.inlier_residuals), Rows(c.inliers));
  // The arc lies on the fitted circle.
  for (vtkIdType k = 0; k < Rows(c.arc); ++k) {
    const Eigen::Vector2d p(Value(c.arc, k, 0), Value(c.arc, k, 1));
    EXPECT_NEAR((p - fit.center).norm(), fit.radius, 1e-9);
  }
  // Residuals are clamped to the axis.
  EXPECT_GT(c.residual_limit_mm, 0.0);
  for (vtkIdType k = 0; k < Rows(c.outlier_residuals); ++k) {
    EXPECT_LE(std::abs(Value(c.outlier_residuals, k, 1)), c.residual_limit_mm + 1e-12);
  }
  EXPECT_GT(c.clamped_residuals, 0);
  EXPECT_EQ(c.profile->GetAxis(vtkAxis::LEFT)->GetTitle(), "sensor z (mm)");
  EXPECT_EQ(c.residuals->GetAxis(vtkAxis::LEFT)->GetTitle(), "residual (mm)");
}

TEST(ChartsTest, EqualAspectAndPlacement) {
  const SimulatedSession& sim = DefaultSimulation();
  const CalibrationResult result = TruthResult(sim);
  ProfileChart c = BuildProfileChart(sim.session, result, 3, ChartStyle());
  const ChartMargins m = DefaultMargins(ChartStyle());
  PlaceChart(c.profile, 640, 400, m);
  const vtkRectf rect = c.profile->GetSize();
  EXPECT_FLOAT_EQ(rect.GetX(), m.left);
  EXPECT_FLOAT_EQ(rect.GetY(), m.bottom);
  EXPECT_FLOAT_EQ(rect.GetWidth(), 640 - m.left - m.right);
  EXPECT_FLOAT_EQ(rect.GetHeight(), 400 - m.top - m.bottom);
  SetEqualAspect(c.profile, c.data_bounds, 640, 400, m);
  vtkAxis* x = c.profile->GetAxis(vtkAxis::BOTTOM);
  vtkAxis* y = c.profile->GetAxis(vtkAxis::LEFT);
  const double mm_per_px_x = (x->GetMaximum() - x->GetMinimum()) / rect.GetWidth();
  const double mm_per_px_y = (y->GetMaximum() - y->GetMinimum()) / rect.GetHeight();
  EXPECT_NEAR(mm_per_px_x, mm_per_px_y, 1e-6 * mm_per_px_x);
  EXPECT_LE(x->GetMinimum(), c.data_bounds.min().x());
  EXPECT_GE(x->GetMaximum(), c.data_bounds.max().x());
  EXPECT_LE(y->GetMinimum(), c.data_bounds.min().y());
  EXPECT_GE(y->GetMaximum(), c.data_bounds.max().y());
}

}  // namespace
}  // namespace spherecal
