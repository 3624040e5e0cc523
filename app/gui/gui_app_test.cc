// The operator's window (GuiApp) off-screen (EGL), driven as an operator drives it: decisions,
// keys and selections, then the frames, checked on the window's state, the layout it records
// and its pixels (issue 19: a jump of the result and a changed side announced, scales kept for a
// session, off-scale values marked, the estimated radius carried through, a selection framed).
#include "app/gui/gui_frame.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <GL/gl.h>

#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <atomic>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <vtkCamera.h>
#include <vtkTable.h>

#include <chrono>
#include <fstream>

#include "app/gui/app_state.h"
#include "app/gui/recent.h"
#include "app/gui/result_change.h"
#include "app/gui/test_pixels.h"
#include "app/offscreen_window.h"
#include "core/base_cloud.h"
#include "core/session_io.h"
#include "core/simulator.h"
#include "views/scene.h"
#include "views/style.h"

namespace spherecal {
namespace {
namespace fs = std::filesystem;

constexpr int kKeyS = 83;  // GLFW's key code.

class GuiAppTest : public ::testing::Test {
 protected:
  static constexpr int kWidth = 1600, kHeight = 1000;

  // The window made anew with `o` (the fixture's options changed).
  void Recreate(GuiAppOptions o) {
    app_.reset();
    o.persist = false;
    o.measured_frames = false;
    o.still_delay_s = 0.0;
    o.final_in_strips = false;
    app_ = std::make_unique<GuiApp>(window_->render_window(), o);
  }
  void SetUp() override {
    std::string error;
    window_ = OffscreenWindow::Create(kWidth, kHeight, &error);
    if (!window_) GTEST_SKIP() << "no EGL: " << error;
    dir_ = fs::temp_directory_path() /
           ("spherecal_gui_app_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    SetUpImGuiStyle();
    ImGui_ImplOpenGL3_Init("#version 150");
    GuiAppOptions o;
    o.persist = false;
    o.measured_frames = false;
    o.still_delay_s = 0.0;
    o.final_in_strips = false;
    app_ = std::make_unique<GuiApp>(window_->render_window(), o);
  }
  void TearDown() override {
    if (!window_) return;
    app_.reset();
    ImGui_ImplOpenGL3_Shutdown();
    ImGui::DestroyContext();
    window_.reset();
    fs::remove_all(dir_);
  }

  // A simulated session (the paper's cell, seed 3) changed by `change`, opened in the window.
  void OpenSimulated(void (*change)(SimulatorOptions*)) {
    SimulatorOptions sim;
    sim.seed = 3;
    if (change != nullptr) change(&sim);
    WriteSession(Simulate(sim).session, dir_ / "session", false);
    ASSERT_NO_THROW(ReadSession(dir_ / "session"));
    ASSERT_TRUE(app_->Open((dir_ / "session").string()));
    state().WaitForSolve();
  }
  AppState& state() { return *app_->state(); }
  // `n` frames as the headless screenshot draws them; the last one's RGB pixels (rows bottom
  // up, GL's order).
  std::vector<unsigned char> Frames(int n) {
    for (int i = 0; i < n; ++i) {
      NewHeadlessImGuiFrame(kWidth, kHeight);
      app_->Frame(kWidth, kHeight);
      ImGui::Render();
      EXPECT_TRUE(window_->MakeCurrentAndBind());
      app_->RenderVtk();
      app_->DrawImGui();
    }
    return testing_util::ReadRgb(0, 0, kWidth, kHeight);
  }
  // A click on the widget the layout names `name`: a press frame and a release frame.
  void Click(const std::string& name) {
    ASSERT_EQ(app_->layout().rects().count(name), 1u) << name;
    const PixelRect b = app_->layout().rects().at(name);
    for (int press = 0; press < 2; ++press) {
      ImGuiIO& io = ImGui::GetIO();
      NewHeadlessImGuiFrame(kWidth, kHeight, b.x + 0.5f * b.w, b.y + 0.5f * b.h);
      io.MouseDown[0] = press == 0;
      app_->Frame(kWidth, kHeight);
      ImGui::Render();
      ASSERT_TRUE(window_->MakeCurrentAndBind());
      app_->RenderVtk();
      app_->DrawImGui();
    }
  }
  // A decision, its solve and the frames that show it.
  void CommitAndShow(const Decisions& d) {
    state().Commit(d);
    state().WaitForSolve();
    Frames(6);
  }
  std::string Value(const std::string& name) {
    const auto& v = app_->layout().values();
    const auto it = v.find(name);
    return it == v.end() ? "<none>" : it->second;
  }
  // Pixels within `r` (window pixels, top left origin) of `p` close to `c`.
  static int CountColor(const std::vector<unsigned char>& p, const PixelRect& r, const Rgb& c) {
    int n = 0;
    for (int y = static_cast<int>(r.y); y < static_cast<int>(r.y + r.h); ++y) {
      for (int x = static_cast<int>(r.x); x < static_cast<int>(r.x + r.w); ++x) {
        const size_t i = 3 * (static_cast<size_t>(kHeight - 1 - y) * kWidth + x);
        bool near = true;
        for (int k = 0; k < 3; ++k) near &= std::abs(p[i + k] - c[k] * 255.0) < 40;
        n += near;
      }
    }
    return n;
  }
  // The operator sets every sample of the first sample's group to the side opposite the one
  // the search found: that group's centres mirror, and the hand-eye moves by tens of sigma.
  Decisions FlipFirstGroup() {
    const CalibrationResult& r = *state().result();
    Decisions d = state().decisions();
    for (const SampleResult& s : r.samples) {
      if (s.group == r.samples[0].group && s.side != 0) d.side_overrides[s.id] = -s.side;
    }
    return d;
  }

  std::unique_ptr<OffscreenWindow> window_;
  std::unique_ptr<GuiApp> app_;
  fs::path dir_;
};

// Issue 19 #2: a decision that moves the hand-eye beyond 3 sigma of the result before is said
// in the status bar and the Review panel (in vermillion); a small one is not.
TEST_F(GuiAppTest, AJumpOfTheResultIsAnnounced) {
  OpenSimulated(nullptr);
  Frames(6);
  EXPECT_EQ(Value("review.change"), "") << "the first result is compared with nothing";
  const CalibrationResult before = *state().result();
  CommitAndShow(FlipFirstGroup());
  ASSERT_NE(state().result(), nullptr) << state().solve_error();
  const ResultChange& change = state().last_change();
  EXPECT_TRUE(change.jumped()) << change.shift_sigma;
  EXPECT_TRUE(change.sides.empty()) << "the sides changed are the operator's";
  const ResultChange direct = CompareResults(before, *state().result());
  EXPECT_DOUBLE_EQ(change.shift_sigma, direct.shift_sigma);
  const std::string text = Value("review.change");
  EXPECT_NE(text.find("the hand-eye moved"), std::string::npos) << text;
  EXPECT_NE(text.find(" side "), std::string::npos) << "says which decision: " << text;
  EXPECT_EQ(Value("status.text"), "⚠ " + text);
  const std::vector<unsigned char> pixels = Frames(1);
  ASSERT_EQ(app_->layout().rects().count("review.change"), 1u);
  EXPECT_GT(CountColor(pixels, app_->layout().rects().at("review.change"), okabe_ito::kVermillion),
            30)
      << "the Review panel says it in vermillion";
  // Undone: the sides go back to the search's (within the forced result's large sigma, so no
  // jump), which is announced, with what was undone.
  app_->QueueKey(90, true, false);  // Ctrl+Z.
  Frames(1);
  state().WaitForSolve();
  Frames(3);
  EXPECT_TRUE(state().decisions().side_overrides.empty());
  EXPECT_FALSE(state().last_change().sides.empty());
  EXPECT_NE(Value("review.change").find("found by the search"), std::string::npos)
      << Value("review.change");
  EXPECT_EQ(Value("status.text"), "⚠ undone: " + Value("review.change"));
  // One sample rejected: nothing announced.
  const std::string said = Value("status.text");
  Decisions d = state().decisions();
  d.operator_rejected.insert(state().session().samples[4].id);
  CommitAndShow(d);
  EXPECT_FALSE(state().last_change().jumped()) << state().last_change().shift_sigma;
  EXPECT_GE(state().last_change().shift_sigma, 0.0) << "judged";
  EXPECT_FALSE(state().last_change().announce());
  EXPECT_EQ(Value("review.change"), "");
  EXPECT_EQ(Value("status.text"), said) << "no new announcement";
  // The frame first, then its layout (a frame clears the layout it records).
  const std::vector<unsigned char> after = Frames(1);
  const PixelRect review = app_->layout().rects().at("panel.review");
  EXPECT_EQ(CountColor(after, review, okabe_ito::kVermillion), 0) << "nothing said in vermillion";
}

// Issue 19 #2: CompareResults names every used sample whose side the search changed (not one
// the operator set) and measures the move in the previous result's 1 sigma.
TEST_F(GuiAppTest, CompareResultsNamesChangedSidesAndMeasuresInSigma) {
  OpenSimulated(nullptr);
  const CalibrationResult& a = *state().result();
  ASSERT_TRUE(a.has_std);
  CalibrationResult b = a;
  int flipped = -1;
  for (size_t i = 0; i < b.samples.size() && flipped < 0; ++i) {
    if (b.samples[i].status == SampleStatus::kUsed && b.samples[i].side != 0) {
      flipped = static_cast<int>(i);
    }
  }
  ASSERT_GE(flipped, 0);
  b.samples[flipped].side = -b.samples[flipped].side;
  Eigen::Matrix<double, 6, 1> sigma = a.judged_sigma;
  if (a.sigma_includes_robot || !(sigma.minCoeff() > 0)) {
    sigma << a.std_rotation_deg, a.std_translation_mm;
  }
  b.solution.flange_from_sensor.translation().x() += 2.0 * sigma[3];
  ResultChange c = CompareResults(a, b);
  ASSERT_EQ(c.sides.size(), 1u);
  EXPECT_EQ(c.sides[0].id, a.samples[flipped].id);
  EXPECT_EQ(c.sides[0].before, a.samples[flipped].side);
  EXPECT_NEAR(c.shift_sigma, 2.0, 1e-6);
  EXPECT_FALSE(c.jumped());
  EXPECT_TRUE(c.announce()) << "a changed side alone is announced";
  EXPECT_NE(c.Text().find("inferred side changed: " + a.samples[flipped].id), std::string::npos)
      << c.Text();
  b.solution.flange_from_sensor.translation().x() += 2.0 * sigma[3];
  c = CompareResults(a, b);
  EXPECT_NEAR(c.shift_sigma, 4.0, 1e-6);
  EXPECT_TRUE(c.jumped());
  // The operator's own side is no surprise.
  b.samples[flipped].side_from_operator = true;
  EXPECT_TRUE(CompareResults(a, b).sides.empty());
}

// Issue 19 #2, in the window: an inferred side that changes is announced with a button that
// selects the sample.
TEST_F(GuiAppTest, AChangedSideIsAnnouncedAndSelectable) {
  // A sensor bumped by 1 mm half-way: forcing one group's sides makes the search flip others.
  OpenSimulated([](SimulatorOptions* s) { s->bump_mm = 1.0; });
  Frames(6);
  const CalibrationResult before = *state().result();
  CommitAndShow(FlipFirstGroup());
  ASSERT_NE(state().result(), nullptr) << state().solve_error();
  const ResultChange& change = state().last_change();
  ASSERT_FALSE(change.sides.empty());
  const ResultChange direct = CompareResults(before, *state().result());
  ASSERT_EQ(change.sides.size(), direct.sides.size());
  const std::string text = Value("review.change");
  EXPECT_NE(text.find("inferred sides changed: " + change.sides[0].id), std::string::npos) << text;
  EXPECT_NE(Value("status.text").find(change.sides[0].id), std::string::npos);
  for (size_t k = 0; k < change.sides.size() && k < 8; ++k) {
    const std::string& id = change.sides[k].id;
    EXPECT_EQ(before.samples[change.sides[k].index].id, id);
    EXPECT_NE(before.samples[change.sides[k].index].side,
              state().result()->samples[change.sides[k].index].side);
    EXPECT_EQ(app_->layout().rects().count("review.change_side." + id), 1u) << id;
  }
  // Its button selects the sample (and frames it).
  const std::string first = change.sides[0].id;
  const PixelRect b = app_->layout().rects().at("review.change_side." + first);
  for (int press = 0; press < 2; ++press) {
    ImGuiIO& io = ImGui::GetIO();
    NewHeadlessImGuiFrame(kWidth, kHeight, b.x + 0.5f * b.w, b.y + 0.5f * b.h);
    io.MouseDown[0] = press == 0;
    app_->Frame(kWidth, kHeight);
    ImGui::Render();
    ASSERT_TRUE(window_->MakeCurrentAndBind());
    app_->RenderVtk();
    app_->DrawImGui();
  }
  Frames(2);
  EXPECT_EQ(Value("selected"), first);
  EXPECT_EQ(Value("view3d.framed"), first);
}

// Issue 19 #6: the ΔD axis, the glyphs' exaggeration and the residual colour bar keep the
// session's first scales across solves, so that before and after compare; S rescales. Values
// above the kept ΔD axis are marked with an arrow and their value, not pinned silently.
TEST_F(GuiAppTest, ScalesAreKeptForTheSessionAndOffScaleValuesAreMarked) {
  OpenSimulated(nullptr);
  Frames(8);
  const ViewScales first = app_->views().scales();
  ASSERT_GT(first.delta_d_top_mm, 0.0);
  ASSERT_GT(first.residual_max_mm, 0.0);
  ASSERT_GT(first.center_exaggeration, 0.0);
  // One group's sides forced wrong: its centres are millimetres off.
  CommitAndShow(FlipFirstGroup());
  ASSERT_NE(state().result(), nullptr) << state().solve_error();
  const std::vector<unsigned char> pixels = Frames(2);
  EXPECT_EQ(app_->views().scales(), first) << "kept";
  ASSERT_NE(app_->views().delta_d(), nullptr);
  const DeltaDChart& chart = *app_->views().delta_d();
  EXPECT_DOUBLE_EQ(chart.y_max, first.delta_d_top_mm);
  EXPECT_DOUBLE_EQ(app_->views().scene()->center_exaggeration, first.center_exaggeration);
  EXPECT_DOUBLE_EQ(app_->views().scene()->residual_max_mm, first.residual_max_mm);
  // Every value above the axis is listed with its value, and its label is drawn.
  const CalibrationResult& r = *state().result();
  int above = 0;
  for (const SampleResult& s : r.samples) above += s.arc.ok && s.delta_d > chart.y_max;
  ASSERT_GT(above, 0) << "the test needs values above the kept axis";
  EXPECT_EQ(static_cast<int>(chart.off_scale_points.size()), above);
  const std::string listed = Value("delta_d.off_scale");
  int labels = 0;
  for (const SampleChart::OffScale& p : chart.off_scale_points) {
    const std::string& id = r.samples[p.sample].id;
    EXPECT_NE(listed.find(id + "=" + Format("%.3g", r.samples[p.sample].delta_d)),
              std::string::npos)
        << id << " in " << listed;
    const auto it = app_->layout().rects().find("delta_d.off_scale." + id);
    if (it == app_->layout().rects().end()) continue;  // Crowded out (three rows full).
    ++labels;
    EXPECT_GT(CountColor(pixels, it->second, StatusColor(p.status)), 3) << id << " label drawn";
  }
  EXPECT_GE(labels, std::min(above, 3));
  // Drawn inside the axes: no marker beyond the top edge.
  for (vtkPlot* plot : chart.used) {
    vtkTable* t = plot->GetInput();
    for (vtkIdType k = 0; k < t->GetNumberOfRows(); ++k) {
      EXPECT_LE(t->GetValue(k, 1).ToDouble(), chart.y_max);
    }
  }
  // S: the scales of this result.
  app_->QueueKey(kKeyS, false, false);
  Frames(8);
  EXPECT_NE(app_->views().scales(), first);
  EXPECT_DOUBLE_EQ(app_->views().scales().delta_d_top_mm,
                   BuildDeltaDChart(*state().result(), ChartStyle()).y_max)
      << "this result's own ΔD axis";
  EXPECT_DOUBLE_EQ(app_->views().delta_d()->y_max, app_->views().scales().delta_d_top_mm);
  EXPECT_EQ(Value("status.text"), "views rescaled to this result");
}

// Issue 19 #7: with the radius estimated, every r/R (the table, the chart's title) is taken
// against the estimated R, which the Session and Solve panels show with its 1 sigma.
TEST_F(GuiAppTest, TheEstimatedRadiusIsCarriedThrough) {
  // A certified radius 1% off: the estimate differs from it.
  OpenSimulated([](SimulatorOptions* s) { s->radius_error = 0.01; });
  Frames(6);
  Decisions d = state().decisions();
  d.estimate_radius = true;
  CommitAndShow(d);
  const CalibrationResult& r = *state().result();
  ASSERT_GT(r.std_radius_mm, 0.0);
  const double certified = state().session().sphere_radius_mm;
  ASSERT_GT(std::abs(r.ratio_radius_mm - certified), 0.002 * certified);
  int differs = 0;
  for (size_t i = 0; i < r.samples.size(); ++i) {
    const SampleResult& s = r.samples[i];
    if (!s.arc.ok) continue;
    const std::string shown = Value("samples.ratio." + s.id);
    EXPECT_EQ(shown, Format("%.3f", s.arc.radius / r.ratio_radius_mm)) << s.id;
    differs += shown != Format("%.3f", s.arc.radius / certified);
  }
  EXPECT_GT(differs, 0) << "the table's r/R is not the certified radius's";
  EXPECT_NE(Value("session.estimated_radius").find(Format("± %.5f", r.std_radius_mm)),
            std::string::npos)
      << Value("session.estimated_radius");
  EXPECT_NE(Value("solve.radius").find("estimated"), std::string::npos) << Value("solve.radius");
  EXPECT_NE(
      Value("solve.radius").find(Format("%.4f ± %.4f", r.solution.sphere_radius, r.std_radius_mm)),
      std::string::npos)
      << Value("solve.radius");
  EXPECT_NE(app_->views().ratio_title().find("R estimated"), std::string::npos)
      << app_->views().ratio_title();
}

// Issue 19, what operators asked for: the hand-eye's effect on the data. The Session panel
// shows the radius, sigma and RMS of the base-frame cloud of the result shown; C (or the
// checkbox over the 3D view) draws the cloud in place of the arc points, coloured by its
// signed distance on the diverging map, with its colour bar; again hides it.
TEST_F(GuiAppTest, TheBaseFrameCloudIsShownWithItsRadius) {
  OpenSimulated(nullptr);
  Frames(6);
  const BaseCloud* cloud = state().cloud();
  ASSERT_NE(cloud, nullptr);
  ASSERT_TRUE(cloud->fit.ok) << cloud->fit.reason;
  // The cloud of the result shown, at its hand-eye and the decisions' robot accuracy.
  BaseCloudOptions co;
  co.robot_position_sigma_mm = state().decisions().robot_accuracy_mm;
  const BaseCloud expected = ComputeBaseCloud(state().session(), *state().result(), co);
  EXPECT_DOUBLE_EQ(cloud->fit.radius_mm, expected.fit.radius_mm);
  EXPECT_EQ(Value("session.cloud_radius"),
            Format("cloud R %.4f ± %.4f mm, RMS %.4f mm", expected.fit.radius_mm,
                   expected.fit.radius_sigma_mm, expected.fit.rms_mm));
  // The simulated sphere, within the cloud's 4 sigma (core/base_cloud_test.cc: over seeds).
  EXPECT_NEAR(cloud->fit.radius_mm, SimulatedSphereRadius(), 4 * cloud->fit.radius_sigma_mm);
  EXPECT_FALSE(app_->views().cloud().shown());

  // Pixels of the map's outer quarter (orange to vermillion: points well outside the sphere)
  // in the 3D view below its header and above the triad and the colour bars.
  const PixelRect v = app_->views().layout().view3d;
  const PixelRect scene = {v.x + 150, v.y + 90, v.w - 300, 0.55f * v.h};
  const double s = app_->views().cloud().scene().scale_mm();
  ASSERT_GT(s, 0.0);
  auto outside = [&](const std::vector<unsigned char>& p) {
    return CountColor(p, scene, SignedDistanceColor(0.75 * s, s)) +
           CountColor(p, scene, SignedDistanceColor(s, s));
  };
  const int before = outside(Frames(2));
  app_->QueueKey(67, false, false);  // C.
  const std::vector<unsigned char> on = Frames(6);
  EXPECT_TRUE(app_->views().cloud().shown());
  EXPECT_EQ(app_->views().cloud().scene().point_count(), static_cast<long>(cloud->points.size()));
  EXPECT_GT(outside(on), before + 40) << "the cloud's points outside the sphere, drawn";
  EXPECT_TRUE(app_->views().cloud().scene().bar()->GetVisibility());
  ASSERT_NE(app_->views().renderer3d(), nullptr);
  // The bar's blue end, drawn in the bottom band of the view (where the residual bar was).
  const PixelRect band = {v.x + 0.5f * v.w, v.y + 0.8f * v.h, 0.5f * v.w, 0.2f * v.h};
  EXPECT_GT(CountColor(on, band, okabe_ito::kBlue), 50);
  EXPECT_GT(CountColor(on, band, okabe_ito::kVermillion), 50);
  // The checkbox says so and hides it again.
  ASSERT_EQ(app_->layout().rects().count("view3d.cloud"), 1u);
  Click("view3d.cloud");
  const std::vector<unsigned char> off = Frames(6);
  EXPECT_FALSE(app_->views().cloud().shown());
  EXPECT_FALSE(app_->views().cloud().scene().bar()->GetVisibility());
  EXPECT_LT(outside(off), before + 10);
  EXPECT_LT(CountColor(off, band, okabe_ito::kVermillion), 20) << "no cloud bar";
}

// Issue 15 #5: the joint method's 1 sigma is the sensor noise only, and the Solve panel says so
// where it shows it; eiv's includes the robot's error and is not so labelled.
TEST_F(GuiAppTest, ASigmaWithoutTheRobotsErrorIsLabelledSo) {
  OpenSimulated(nullptr);
  Frames(6);
  ASSERT_TRUE(state().result()->sigma_includes_robot);
  EXPECT_EQ(Value("solve.rotation_sigma").find("sensor noise only"), std::string::npos)
      << Value("solve.rotation_sigma");
  Decisions d = state().decisions();
  d.method = Method::kJoint;
  CommitAndShow(d);
  ASSERT_TRUE(state().result()->has_std);
  ASSERT_FALSE(state().result()->sigma_includes_robot);
  EXPECT_NE(Value("solve.rotation_sigma").find("sensor noise only"), std::string::npos)
      << Value("solve.rotation_sigma");
  EXPECT_NE(Value("solve.sigma_note").find("sensor noise only"), std::string::npos)
      << "the translation's ± in the table above";
}

// Issue 19 #9: selecting a sample as --select does frames it in 3D with its sensor frame, as N
// does in the window.
TEST_F(GuiAppTest, SelectFramesTheSampleWithItsSensorFrame) {
  OpenSimulated(nullptr);
  Frames(6);
  const int i = 4;
  app_->Select(i);
  Frames(6);
  EXPECT_EQ(Value("view3d.framed"), state().session().samples[i].id);
  ASSERT_NE(app_->views().selection(), nullptr);
  EXPECT_FALSE(app_->views().selection()->sensor_frame.empty());
  // The camera looks at the sample's arc.
  const CalibrationResult& r = *state().result();
  const Eigen::Vector3d arc = BaseFromSensor(state().session(), r, i) *
                              state().session().SensorPoint(r.samples[i].arc.center);
  double focal[3];
  app_->views().renderer3d()->GetActiveCamera()->GetFocalPoint(focal);
  EXPECT_LT((Eigen::Vector3d(focal[0], focal[1], focal[2]) - arc).norm(), 1e-6);
}

// Issue 19 #4: framed on a sample (N), its sensor is out of view: an arrow at the view's edge
// names it (not a line through the header), below the header and inside the view.
TEST_F(GuiAppTest, TheSensorOutOfViewIsPointedToAndNamed) {
  OpenSimulated(nullptr);
  Frames(6);
  EXPECT_EQ(Value("view3d.sensor"), "") << "nothing selected";
  app_->Select(4);
  const std::vector<unsigned char> pixels = Frames(6);
  EXPECT_EQ(Value("view3d.sensor"), "pointed to");
  const auto& rects = app_->layout().rects();
  ASSERT_EQ(rects.count("view3d.sensor_label"), 1u);
  const PixelRect label = rects.at("view3d.sensor_label");
  const PixelRect view = rects.at("view.3d");
  const PixelRect header = rects.at("view3d.header");
  EXPECT_TRUE(view.Contains(label.x, label.y) &&
              view.Contains(label.x + label.w, label.y + label.h));
  EXPECT_GE(label.y, header.y + header.h) << "below the header";
  EXPECT_GT(CountColor(pixels, label, kTextColor), 20) << "drawn";
}

// Issue 19 #4: the base axes triad has no box of its own over the scene: zoomed in until the
// sphere fills the 3D view, the triad's corners show the sphere, not white; its axes are drawn
// in their colours.
TEST_F(GuiAppTest, TheTriadHasNoBackgroundBox) {
  OpenSimulated(nullptr);
  Frames(6);
  const CalibrationResult* r = state().last_good();
  vtkRenderer* renderer = app_->views().renderer3d();
  vtkCamera* cam = renderer->GetActiveCamera();
  double dop[3];
  cam->GetDirectionOfProjection(dop);
  const Eigen::Vector3d c = r->solution.sphere_center;
  const Eigen::Vector3d pos =
      c - 1.5 * r->solution.sphere_radius * Eigen::Vector3d(dop[0], dop[1], dop[2]);
  cam->SetFocalPoint(c.data());
  cam->SetPosition(pos.data());
  renderer->ResetCameraClippingRange();
  const std::vector<unsigned char> pixels = Frames(4);
  const auto& rects = app_->layout().rects();
  ASSERT_EQ(rects.count("view3d.triad"), 1u);
  const PixelRect t = rects.at("view3d.triad");
  int white = 0;
  for (const auto& [x, y] : {std::pair<float, float>{t.x + 2, t.y + 2},
                             {t.x + t.w - 3, t.y + 2},
                             {t.x + 2, t.y + t.h - 3},
                             {t.x + t.w - 3, t.y + t.h - 3}}) {
    const size_t i =
        3 * (static_cast<size_t>(kHeight - 1 - static_cast<int>(y)) * kWidth + static_cast<int>(x));
    white += pixels[i] == 255 && pixels[i + 1] == 255 && pixels[i + 2] == 255;
  }
  EXPECT_EQ(white, 0) << "a white box behind the triad";
  EXPECT_GT(CountColor(pixels, t, okabe_ito::kVermillion), 10) << "X drawn";
  EXPECT_GT(CountColor(pixels, t, okabe_ito::kBlue), 10) << "Z drawn";
}

// Issue 15 leftover: the iterations shown are the solve's, not those of the r/R window's
// stability probes.
TEST_F(GuiAppTest, TheIterationCountIsTheSolvesOnly) {
  OpenSimulated(nullptr);
  Decisions d = state().decisions();
  d.window = std::array<double, 2>{0.3, 0.95};
  CommitAndShow(d);
  ASSERT_NE(state().result(), nullptr);
  ASSERT_GE(state().result()->window_shift_sigma, 0.0) << "the probes ran";
  CalibrationOptions bare(d);
  bare.window_probe = 0.0;
  std::atomic<int> counted{0};
  bare.iterations = &counted;
  CalibrateFromArcs(state().session(), state().arcs(), bare);
  ASSERT_GT(counted.load(), 0);
  EXPECT_EQ(state().last_solve_iterations(), counted.load());
  EXPECT_NE(Value("status.solve").find(Format(", %d iterations", counted.load())),
            std::string::npos)
      << Value("status.solve");
}

// Issue 19 #9: a sample the r/R window leaves out keeps the operator's tick (it is not
// rejected by the operator) but the tick is greyed, unlike a used sample's.
TEST_F(GuiAppTest, TicksOfSamplesOutsideTheWindowAreGreyed) {
  OpenSimulated(nullptr);
  Decisions d = state().decisions();
  d.window = std::array<double, 2>{0.6, 0.92};
  CommitAndShow(d);
  int outside = -1, used = -1;
  for (int i = 0; i < 10; ++i) {  // Rows in view.
    const SampleStatus st = state().DecidedStatus(i);
    if (st == SampleStatus::kOutsideWindow && outside < 0) outside = i;
    if (st == SampleStatus::kUsed && used < 0) used = i;
  }
  ASSERT_GE(outside, 0);
  ASSERT_GE(used, 0);
  const std::vector<unsigned char> pixels = Frames(1);
  const ImVec4 mark = ImGui::GetStyle().Colors[ImGuiCol_CheckMark];
  const Rgb tick = {mark.x, mark.y, mark.z};
  auto ticked = [&](int i) {
    const std::string name = "samples.use." + state().session().samples[i].id;
    EXPECT_EQ(app_->layout().rects().count(name), 1u) << name;
    return CountColor(pixels, app_->layout().rects().at(name), tick);
  };
  EXPECT_GT(ticked(used), 10) << "a used sample's tick in the check mark's colour";
  EXPECT_LT(ticked(outside), ticked(used) / 3) << "the tick of a sample outside the window greys";
  EXPECT_EQ(state().decisions().operator_rejected.count(state().session().samples[outside].id), 0u);
}

// Issue 19 #8: a folder that does not exist is said beside the field before any export, an
// export into it says so once (not "export failed: export: ..."), "create" makes it, and then
// the export writes into it.
TEST_F(GuiAppTest, AMissingExportFolderIsSaidOnceAndCreated) {
  GuiAppOptions o;
  const fs::path folder = dir_ / "out" / "cell 3";
  o.export_folder = folder.string();
  Recreate(o);
  OpenSimulated(nullptr);
  Frames(3);
  const std::string problem = "folder '" + folder.string() + "' does not exist";
  EXPECT_EQ(Value("solve.export_folder_problem"), problem);
  Click("solve.export_json");
  Frames(1);
  EXPECT_EQ(Value("status.text"), "not exported: " + problem + " (\"create\" makes it)");
  const std::string text = Value("status.text");
  EXPECT_EQ(text.find("export"), text.rfind("export")) << "said once: " << text;
  EXPECT_FALSE(fs::exists(folder / "result.json"));
  Click("solve.export_create");
  Frames(1);
  EXPECT_TRUE(fs::is_directory(folder));
  EXPECT_EQ(Value("status.text"), "created folder '" + folder.string() + "'");
  EXPECT_EQ(Value("solve.export_folder_problem"), "");
  EXPECT_EQ(app_->layout().rects().count("solve.export_create"), 0u) << "gone once it exists";
  Click("solve.export_json");
  Frames(1);
  EXPECT_EQ(Value("status.text"), "wrote " + (folder / "result.json").string());
  EXPECT_TRUE(fs::exists(folder / "result.json"));
}

// Issue 19 #8: the sub-folders that match a folder being typed are offered, and choosing one
// sets the field.
TEST_F(GuiAppTest, TheExportFolderFieldOffersMatchingFolders) {
  fs::create_directories(dir_ / "exports" / "cell-a");
  fs::create_directories(dir_ / "exports" / "cell-b");
  fs::create_directories(dir_ / "exports" / "other");
  GuiAppOptions o;
  o.export_folder = (dir_ / "exports" / "cell").string();
  Recreate(o);
  OpenSimulated(nullptr);
  Frames(2);
  ASSERT_EQ(app_->layout().rects().count("solve.export_completion.0"), 1u);
  ASSERT_EQ(app_->layout().rects().count("solve.export_completion.1"), 1u);
  EXPECT_EQ(app_->layout().rects().count("solve.export_completion.2"), 0u)
      << "'other' does not match";
  Click("solve.export_completion.1");
  Frames(1);
  EXPECT_EQ(Value("solve.export_folder"), (dir_ / "exports" / "cell-b").string());
  EXPECT_EQ(Value("solve.export_folder_problem"), "");
}

// Issue 19 #8: the folder a session's results were exported to is kept with the recent
// sessions: opening the session again (a new window) starts with it.
TEST_F(GuiAppTest, TheExportFolderIsRestoredFromTheRecentList) {
  const fs::path recent = dir_ / "config" / "recent.json";
  const fs::path folder = dir_ / "exports";
  fs::create_directories(folder);
  GuiAppOptions o;
  o.recent_file = recent.string();
  o.export_folder = folder.string();
  Recreate(o);
  OpenSimulated(nullptr);
  Frames(2);
  Click("solve.export_yaml");
  Frames(1);
  ASSERT_EQ(Value("status.text"), "wrote " + (folder / "hand_eye.yaml").string());
  EXPECT_EQ(RecentExportFolder(recent, (dir_ / "session").string()), folder.string());
  // A new window, no folder given: the session's own.
  o.export_folder.clear();
  Recreate(o);
  ASSERT_TRUE(app_->Open((dir_ / "session").string()));
  state().WaitForSolve();
  Frames(2);
  EXPECT_EQ(Value("solve.export_folder"), folder.string());
  EXPECT_FALSE(LoadRecent(recent).empty()) << "the recent list kept";
  // A session without one starts beside itself.
  fs::create_directories(dir_ / "second");
  fs::copy(dir_ / "session", dir_ / "second" / "session", fs::copy_options::recursive);
  ASSERT_TRUE(app_->Open((dir_ / "second" / "session").string()));
  state().WaitForSolve();
  Frames(2);
  EXPECT_EQ(Value("solve.export_folder"), (dir_ / "second").string());
}

// Issue 19 #8: the report PNG renders off the UI thread: the frames go on while it renders,
// with its progress shown, then the status says it was written.
TEST_F(GuiAppTest, TheReportPngDoesNotBlockTheFrames) {
  OpenSimulated(nullptr);
  Frames(4);
  const fs::path png = dir_ / "report.png";
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  Click("solve.export_png");
  const double click_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  int during = 0, progress = 0;
  double slowest_ms = 0.0;
  while (app_->report_export().running()) {
    const auto t = Clock::now();
    Frames(1);
    slowest_ms =
        std::max(slowest_ms, std::chrono::duration<double, std::milli>(Clock::now() - t).count());
    ++during;
    progress += Value("solve.report_progress") == "rendering";
    ASSERT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 60.0) << "never finished";
  }
  Frames(1);
  EXPECT_EQ(Value("status.text"), "wrote " + png.string());
  EXPECT_GE(during, 3) << "frames drawn while the report rendered";
  EXPECT_GE(progress, during - 1) << "the progress shown";
  EXPECT_LT(click_ms, 400.0) << "the click's frames wait for no render";
  EXPECT_LT(slowest_ms, 400.0);
  EXPECT_EQ(Value("solve.report_progress"), "");
  std::ifstream in(png, std::ios::binary);
  char head[24] = {};
  in.read(head, 24);
  ASSERT_TRUE(in.good());
  auto be32 = [&](int at) -> unsigned {
    return (static_cast<unsigned char>(head[at]) << 24) |
           (static_cast<unsigned char>(head[at + 1]) << 16) |
           (static_cast<unsigned char>(head[at + 2]) << 8) |
           static_cast<unsigned char>(head[at + 3]);
  };
  EXPECT_EQ(be32(16), 1920u);
  EXPECT_EQ(be32(20), 1080u);
}

}  // namespace
}  // namespace spherecal
