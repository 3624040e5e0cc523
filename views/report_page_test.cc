// Page layout and text of the report, checked without rendering.
#include "views/report_page.h"

#include <gtest/gtest.h>

#include <algorithm>

#include <vtkActor2DCollection.h>
#include <vtkRenderWindow.h>
#include <vtkRendererCollection.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

#include "views/page_parts.h"
#include "views/test_util.h"

namespace spherecal {
namespace {

using testing_util::DefaultSimulation;
using testing_util::TruthResult;

bool HasLine(const std::vector<TextLine>& lines, const std::string& part) {
  return std::any_of(lines.begin(), lines.end(),
                     [&](const TextLine& l) { return l.text.find(part) != std::string::npos; });
}

TEST(ReportPageTest, TextCallsSpreadConsistencyAndStdUncertainty) {
  const SimulatedSession& sim = DefaultSimulation();
  CalibrationResult result = TruthResult(sim, std::array<double, 2>{0.6, 0.92}, {"x05"});
  result.has_std = true;
  result.std_translation_mm = Eigen::Vector3d(0.1, 0.2, 0.3);
  result.std_rotation_deg = Eigen::Vector3d(0.01, 0.02, 0.03);
  result.warnings.push_back("a warning for the technician");
  // A sigma of the sensor noise only (joint, closed_form) is labelled so (issue 15 item 5).
  result.sigma_includes_robot = false;
  EXPECT_TRUE(HasLine(ReportTextLines(sim.session, result), "1σ of the sensor noise only"));
  result.sigma_includes_robot = true;  // eiv's includes the robot's error.
  const std::vector<TextLine> lines = ReportTextLines(sim.session, result);
  EXPECT_TRUE(HasLine(lines, "Verdict: PASS"));
  EXPECT_FALSE(HasLine(lines, "sensor noise only"));
  EXPECT_TRUE(HasLine(lines, "Consistency (paper eq. 12–13), not accuracy"));
  EXPECT_FALSE(HasLine(lines, "ccuracy:")) << "never labelled as accuracy";
  EXPECT_TRUE(HasLine(lines, "± 1σ uncertainty"));
  EXPECT_TRUE(HasLine(lines, "± 0.2000"));
  EXPECT_TRUE(HasLine(lines, "kuka_xyzabc"));
  EXPECT_TRUE(HasLine(lines, "quaternion (w, x, y, z)"));
  EXPECT_TRUE(HasLine(lines, "a warning for the technician"));
  EXPECT_TRUE(HasLine(lines, "ΔD between group means (mm)"));
  int matrix_rows = 0;
  for (const TextLine& l : lines) {
    if (l.style == TextLine::kMono &&
        (l.text.rfind("⎡", 0) == 0 || l.text.rfind("⎢", 0) == 0 || l.text.rfind("⎣", 0) == 0)) {
      ++matrix_rows;
    }
  }
  EXPECT_EQ(matrix_rows, 4);
  int rejected = 0;
  for (const SampleResult& s : result.samples) rejected += s.status != SampleStatus::kUsed;
  EXPECT_TRUE(HasLine(lines, "Samples: 30, " + std::to_string(30 - rejected) + " used, " +
                                 std::to_string(rejected) + " rejected"));
  EXPECT_TRUE(HasLine(lines, "x05: operator"));
  for (const GroupStats& g : result.groups) {
    EXPECT_TRUE(HasLine(lines, g.name + "  ")) << g.name;
  }
}

TEST(ReportPageTest, TranslationInMetresForAMetreSession) {
  SimulatorOptions o;
  o.units = "m";
  const SimulatedSession sim = Simulate(o);
  const CalibrationResult result = TruthResult(sim);
  const std::vector<TextLine> lines = ReportTextLines(sim.session, result);
  EXPECT_TRUE(HasLine(lines, "translation (m)"));
  const double tz = result.solution.flange_from_sensor.translation().z() / 1000.0;
  char z[64];
  std::snprintf(z, sizeof(z), "%.7f", tz);
  EXPECT_TRUE(HasLine(lines, z)) << z;
}

TEST(ReportPageTest, GalleryShowsTheWorstUsedThenTheRejected) {
  const SimulatedSession& sim = DefaultSimulation();
  CalibrationResult result = TruthResult(sim, std::array<double, 2>{0.6, 0.92});
  result.samples[3].status = SampleStatus::kFitFailed;
  const std::vector<int> g = GallerySamples(result, 3);
  int rejected = 0;
  for (const SampleResult& s : result.samples) rejected += s.status != SampleStatus::kUsed;
  ASSERT_EQ(g.size(), 3u + std::min(3, rejected));
  for (int k = 0; k < 3; ++k) EXPECT_EQ(result.samples[g[k]].status, SampleStatus::kUsed);
  EXPECT_GE(result.samples[g[0]].delta_d, result.samples[g[1]].delta_d);
  EXPECT_GE(result.samples[g[1]].delta_d, result.samples[g[2]].delta_d);
  double worst_used = 0;
  for (const SampleResult& s : result.samples) {
    if (s.status == SampleStatus::kUsed) worst_used = std::max(worst_used, s.delta_d);
  }
  EXPECT_DOUBLE_EQ(result.samples[g[0]].delta_d, worst_used);
  EXPECT_EQ(g[3], 3) << "fit failures first among the rejected";
  EXPECT_TRUE(GallerySamples(result, 0).empty());
}

// Viewport of a renderer in pixels: x0, y0, x1, y1.
std::array<double, 4> Pixels(vtkRenderer* r, int w, int h) {
  double v[4];
  r->GetViewport(v);
  return {v[0] * w, v[1] * h, v[2] * w, v[3] * h};
}

TEST(ReportPageTest, MainPageTilesTheWindow) {
  const SimulatedSession& sim = DefaultSimulation();
  const CalibrationResult result = TruthResult(sim);
  vtkNew<vtkRenderWindow> window;
  window->SetSize(1920, 1080);
  ReportInput input;
  input.session = &sim.session;
  input.result = &result;
  input.date = "2026-12-01 14:03";
  const ReportPage page = BuildReportPage(input, window);
  // Title bar on top, full width; the text panel at the right; charts at the bottom.
  const auto title = Pixels(page.title_bar, 1920, 1080);
  const std::array<double, 4> expected_title = {0, 1080 - 84, 1920, 1080};
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(title[k], expected_title[k], 1e-6);
  const auto view = Pixels(page.view3d, 1920, 1080);
  const auto panel = Pixels(page.text_panel, 1920, 1080);
  const auto dd = Pixels(page.delta_d_view, 1920, 1080);
  const auto rr = Pixels(page.ratio_view, 1920, 1080);
  EXPECT_NEAR(view[3], title[1], 1e-6);
  EXPECT_NEAR(panel[3], title[1], 1e-6);
  EXPECT_NEAR(view[2], panel[0], 1e-6);
  EXPECT_NEAR(dd[3], view[1], 1e-6);
  EXPECT_NEAR(dd[2], rr[0], 1e-6);
  EXPECT_NEAR(rr[2], panel[0], 1e-6);
  EXPECT_NEAR(dd[1], 0, 1e-6);
  EXPECT_GT(view[3] - view[1], 500) << "the 3D view gets the most room";
  // The inset and the triad are inside the 3D view.
  for (vtkRenderer* r : {page.overview.Get(), page.triad.Get()}) {
    ASSERT_NE(r, nullptr);
    const auto p = Pixels(r, 1920, 1080);
    EXPECT_GE(p[0], view[0]);
    EXPECT_GE(p[1], view[1]);
    EXPECT_LE(p[2], view[2]);
    EXPECT_LE(p[3], view[3]);
  }
  EXPECT_EQ(window->GetRenderers()->GetNumberOfItems(), 7);
  EXPECT_EQ(page.scene.samples.size(), 30u);
  EXPECT_EQ(page.overview_scene.samples.size(), 1u);
  EXPECT_GE(page.font_px, 14) << "readable at 1080 lines";
  EXPECT_FALSE(page.text.empty());
}

// Issue 19 #6: a value above the ΔD axis is marked at the top edge with an arrow and its value,
// inside the chart, not pinned there silently.
TEST(ReportPageTest, OffScaleValuesAreLabelledWithTheirValue) {
  const SimulatedSession& sim = DefaultSimulation();
  CalibrationResult result = TruthResult(sim, std::array<double, 2>{0.6, 0.92});
  int far = -1;
  for (size_t i = 0; i < result.samples.size(); ++i) {
    if (result.samples[i].status == SampleStatus::kOutsideWindow) far = static_cast<int>(i);
  }
  ASSERT_GE(far, 0);
  result.samples[far].delta_d = 0.665 * 100;
  vtkNew<vtkRenderWindow> window;
  window->SetSize(1920, 1080);
  ReportInput input;
  input.session = &sim.session;
  input.result = &result;
  input.date = "2026-12-01 14:03";
  const ReportPage page = BuildReportPage(input, window);
  ASSERT_TRUE(std::any_of(page.delta_d.off_scale_points.begin(),
                          page.delta_d.off_scale_points.end(),
                          [&](const SampleChart::OffScale& p) { return p.sample == far; }));
  const auto dd = Pixels(page.delta_d_view, 1920, 1080);
  vtkActor2DCollection* actors = page.delta_d_view->GetActors2D();
  actors->InitTraversal();
  int found = 0;
  while (vtkActor2D* a = actors->GetNextActor2D()) {
    auto* t = vtkTextActor::SafeDownCast(a);
    if (t == nullptr || std::string(t->GetInput()) != "↑66.5") continue;
    ++found;
    const double* pos = t->GetPosition();
    EXPECT_GT(pos[0], 0);
    EXPECT_LT(pos[0], dd[2] - dd[0]) << "inside the chart";
    EXPECT_GT(pos[1], 0.5 * (dd[3] - dd[1])) << "at the top";
  }
  EXPECT_EQ(found, 1);
}

// Issue 19: a long list of samples left out (the paper's window, outliers with long reasons,
// warnings) no longer shrinks the text panel below 14 px at 1080 lines: the list is summarised
// instead, and every line still fits the panel above its footer.
TEST(ReportPageTest, ALongSampleListIsSummarisedNotShrunk) {
  const SimulatedSession& sim = DefaultSimulation();
  CalibrationResult result = TruthResult(sim, std::array<double, 2>{0.6, 0.92}, {"x05"});
  int outliers = 0;
  for (SampleResult& s : result.samples) {
    if (s.status != SampleStatus::kUsed || ++outliers > 2) continue;
    s.status = SampleStatus::kSolveRejected;
    s.reason =
        "outlier: its sphere centre is 269 sigma from the solution (the robust solve set "
        "it aside); re-measure it or check its pose and profile";
  }
  for (int k = 0; k < 1; ++k) {
    result.warnings.push_back(
        "a warning for the technician that takes a whole line or two of "
        "the panel to say what to check");
  }
  vtkNew<vtkRenderWindow> window;
  window->SetSize(1920, 1080);
  ReportInput input;
  input.session = &sim.session;
  input.result = &result;
  input.date = "2026-12-01 14:03";
  const ReportPage page = BuildReportPage(input, window);
  std::string text;
  for (const TextLine& l : page.text) text += l.text + "\n";
  EXPECT_GE(page.font_px, 14) << "readable at 1080 lines:\n" << text;
  EXPECT_GT(page.text_summary, 0) << "the list had to be summarised (the test's premise)";
  EXPECT_TRUE(HasLine(page.text, "outside r/R window: x01")) << "left-out samples by status";
  EXPECT_TRUE(HasLine(page.text, "left out by the solve: x02")) << "the outliers named";
  // The lines as drawn: body text (top-justified, at least font_px - 2) between the panel's top
  // and the footer's top (bottom-justified, the smallest text).
  const auto panel = Pixels(page.text_panel, 1920, 1080);
  vtkActor2DCollection* actors = page.text_panel->GetActors2D();
  double footer_top = 0, lowest_body = 1e9, highest_body = -1e9;
  int body = 0;
  actors->InitTraversal();
  while (vtkActor2D* a = actors->GetNextActor2D()) {
    auto* t = vtkTextActor::SafeDownCast(a);
    if (t == nullptr) continue;
    const int size = t->GetTextProperty()->GetFontSize();
    const double y = t->GetPosition()[1];
    if (size < page.font_px - 2) {
      footer_top = std::max(footer_top, y + 1.3 * size);
    } else {
      ++body;
      lowest_body = std::min(lowest_body, y - 1.38 * size);
      highest_body = std::max(highest_body, y);
    }
  }
  EXPECT_GT(body, 30);
  EXPECT_GE(lowest_body, footer_top) << "the last lines run into the footer";
  EXPECT_LE(highest_body, panel[3] - panel[1]);
}

// Issue 19 #6: after a big jump many neighbours are above the axis; their labels share one
// ("↑N up to MAX") where they would overlap, and no two labels drawn overlap.
TEST(ReportPageTest, CrowdedOffScaleLabelsDoNotOverlap) {
  const SimulatedSession& sim = DefaultSimulation();
  // The samples outside the paper's window (x04..x07 among them) far above the used ones.
  CalibrationResult result = TruthResult(sim, std::array<double, 2>{0.6, 0.92});
  int far = 0;
  for (SampleResult& s : result.samples) {
    if (s.status == SampleStatus::kOutsideWindow) s.delta_d = 5.0 + 7.0 * far++;
  }
  vtkNew<vtkRenderWindow> window;
  window->SetSize(1920, 1080);
  ReportInput input;
  input.session = &sim.session;
  input.result = &result;
  input.date = "2026-12-01 14:03";
  const ReportPage page = BuildReportPage(input, window);
  ASSERT_GE(page.delta_d.off_scale_points.size(), 8u);
  struct Label {
    std::string text;
    double x0, x1, y;
  };
  std::vector<Label> labels;
  vtkActor2DCollection* actors = page.delta_d_view->GetActors2D();
  actors->InitTraversal();
  while (vtkActor2D* a = actors->GetNextActor2D()) {
    auto* t = vtkTextActor::SafeDownCast(a);
    if (t == nullptr || std::string(t->GetInput()).rfind("↑", 0) != 0) continue;
    const double x = t->GetPosition()[0];
    const int size = t->GetTextProperty()->GetFontSize();
    labels.push_back({t->GetInput(), x, x + TextWidth(t->GetInput(), FontFace::kSans, size),
                      t->GetPosition()[1]});
  }
  ASSERT_FALSE(labels.empty());
  bool merged = false;
  for (size_t i = 0; i < labels.size(); ++i) {
    merged |= labels[i].text.find(" up to ") != std::string::npos;
    for (size_t j = i + 1; j < labels.size(); ++j) {
      const bool apart = labels[i].x1 <= labels[j].x0 || labels[j].x1 <= labels[i].x0 ||
                         std::abs(labels[i].y - labels[j].y) >= 14;
      EXPECT_TRUE(apart) << "\"" << labels[i].text << "\" and \"" << labels[j].text << "\" overlap";
    }
  }
  EXPECT_TRUE(merged) << "neighbours share a label";
  EXPECT_LT(labels.size(), page.delta_d.off_scale_points.size());
}

TEST(ReportPageTest, FontsScaleWithThePage) {
  const SimulatedSession& sim = DefaultSimulation();
  const CalibrationResult result = TruthResult(sim);
  ReportInput input;
  input.session = &sim.session;
  input.result = &result;
  vtkNew<vtkRenderWindow> small, large;
  small->SetSize(960, 540);
  large->SetSize(3840, 2160);
  const ReportPage a = BuildReportPage(input, small);
  const ReportPage b = BuildReportPage(input, large);
  EXPECT_NEAR(b.font_px, 4 * a.font_px, 4);
}

TEST(ReportPageTest, GalleryPageHasACellPerSample) {
  const SimulatedSession& sim = DefaultSimulation();
  const CalibrationResult result = TruthResult(sim, std::array<double, 2>{0.6, 0.92});
  vtkNew<vtkRenderWindow> window;
  window->SetSize(1920, 1080);
  ReportInput input;
  input.session = &sim.session;
  input.result = &result;
  const GalleryPage page = BuildGalleryPage(input, 4, window);
  const std::vector<int> expected = GallerySamples(result, 4);
  ASSERT_EQ(page.cells.size(), expected.size());
  EXPECT_GE(page.columns * page.rows, static_cast<int>(expected.size()));
  EXPECT_LT((page.columns - 1) * page.rows, static_cast<int>(expected.size()));
  for (size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(page.cells[k].sample, expected[k]);
    EXPECT_EQ(page.cells[k].caption.front().rfind(result.samples[expected[k]].id, 0), 0u);
    ASSERT_NE(page.cells[k].chart.profile, nullptr);
  }
}

}  // namespace
}  // namespace spherecal
