// The A/B comparison in the window (issue 19), off-screen (EGL) as an operator drives it:
// "pin as A" clicked, a later decision solved as B, the Solve panel's numbers, A's points in
// grey under B's in the ΔD and r/R charts (pixels), kept across undo and redo, "clear A".
#include <gtest/gtest.h>
#include <unistd.h>

#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <vtkTable.h>

#include "app/gui/ab_compare.h"
#include "app/gui/app_state.h"
#include "app/gui/gui_frame.h"
#include "app/gui/test_pixels.h"
#include "app/offscreen_window.h"
#include "core/session_io.h"
#include "core/simulator.h"
#include "views/charts.h"

namespace spherecal {
namespace {
namespace fs = std::filesystem;

class GuiCompareTest : public ::testing::Test {
 protected:
  static constexpr int kWidth = 1600, kHeight = 1000;

  void SetUp() override {
    std::string error;
    window_ = OffscreenWindow::Create(kWidth, kHeight, &error);
    if (!window_) GTEST_SKIP() << "no EGL: " << error;
    dir_ = fs::temp_directory_path() /
           ("spherecal_gui_compare_" + std::to_string(getpid()) + "_" +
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
    SimulatorOptions sim;
    sim.seed = 3;
    WriteSession(Simulate(sim).session, dir_ / "session", false);
    ASSERT_TRUE(app_->Open((dir_ / "session").string()));
    state().WaitForSolve();
  }
  void TearDown() override {
    if (!window_) return;
    app_.reset();
    ImGui_ImplOpenGL3_Shutdown();
    ImGui::DestroyContext();
    window_.reset();
    fs::remove_all(dir_);
  }
  AppState& state() { return *app_->state(); }
  // `n` frames as the headless screenshot draws them; the last one's RGB pixels (GL's order).
  std::vector<unsigned char> Frames(int n, float mouse_x = -1e30f, float mouse_y = -1e30f,
                                    bool press = false) {
    for (int i = 0; i < n; ++i) {
      NewHeadlessImGuiFrame(kWidth, kHeight, mouse_x, mouse_y);
      ImGui::GetIO().MouseDown[0] = press;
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
    Frames(1, b.x + 0.5f * b.w, b.y + 0.5f * b.h, true);
    Frames(1, b.x + 0.5f * b.w, b.y + 0.5f * b.h, false);
  }
  void CommitAndShow(const Decisions& d) {
    state().Commit(d);
    state().WaitForSolve();
    Frames(8);
  }
  std::string Value(const std::string& name) {
    const auto& v = app_->layout().values();
    const auto it = v.find(name);
    return it == v.end() ? "<none>" : it->second;
  }
  // Pixels of `p` close to `c` in the square of half-width `r` around (x, y) (window pixels,
  // top-left origin).
  static int Near(const std::vector<unsigned char>& p, float x, float y, int r, const Rgb& c) {
    int n = 0;
    for (int yy = static_cast<int>(y) - r; yy <= static_cast<int>(y) + r; ++yy) {
      for (int xx = static_cast<int>(x) - r; xx <= static_cast<int>(x) + r; ++xx) {
        if (xx < 0 || yy < 0 || xx >= kWidth || yy >= kHeight) continue;
        const size_t i = 3 * (static_cast<size_t>(kHeight - 1 - yy) * kWidth + xx);
        bool near = true;
        for (int k = 0; k < 3; ++k) near &= std::abs(p[i + k] - c[k] * 255.0) < 24;
        n += near;
      }
    }
    return n;
  }
  // Of A's used samples, how many show A's grey at their value in the ΔD (chart 0) or r/R
  // chart (1), and how many were looked at.
  std::pair<int, int> GreyAtValues(const std::vector<unsigned char>& pixels,
                                   const CalibrationResult& a, int chart) {
    const ChartFrame& f = chart == 0 ? app_->views().delta_d_frame() : app_->views().ratio_frame();
    const SampleChart* c = chart == 0 ? static_cast<const SampleChart*>(app_->views().delta_d())
                                      : app_->views().ratio();
    int grey = 0, looked = 0;
    if (c == nullptr || !f.valid) return {0, 0};
    for (size_t i = 0; i < a.samples.size(); ++i) {
      const SampleResult& s = a.samples[i];
      const double v = chart == 0 ? s.delta_d : s.r_over_R;
      if (s.status != SampleStatus::kUsed || !s.arc.ok || v >= 0.98 * c->y_max) continue;
      ++looked;
      grey += Near(pixels, f.XToPixel(c->axis.x[i]), f.YToPixel(v), 7, kOverlayColor) >= 4;
    }
    return {grey, looked};
  }

  std::unique_ptr<OffscreenWindow> window_;
  std::unique_ptr<GuiApp> app_;
  fs::path dir_;
};

TEST_F(GuiCompareTest, PinAsACompareBThenClear) {
  Frames(8);
  EXPECT_EQ(Value("solve.ab"), "") << "nothing pinned";
  const std::vector<unsigned char> unpinned = Frames(1);
  ASSERT_NE(state().result(), nullptr);
  const CalibrationResult a = *state().result();
  const std::pair<int, int> before = GreyAtValues(unpinned, a, 0);
  ASSERT_GT(before.second, 20);
  EXPECT_EQ(before.first, 0) << "no grey markers before A is pinned";

  Click("solve.pin_a");
  ASSERT_NE(state().pinned_a(), nullptr);
  EXPECT_EQ(Value("status.text"),
            "this result pinned as A: every later result is compared with it");
  // B: one sample rejected (the same model: the sample sets' sigma).
  Decisions d = state().decisions();
  const std::string rejected = state().session().samples[4].id;
  d.operator_rejected.insert(rejected);
  CommitAndShow(d);
  const std::vector<unsigned char> pixels = Frames(1);
  ASSERT_NE(state().result(), nullptr) << state().solve_error();
  const std::optional<AbComparison> c = state().Comparison();
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->basis, DifferenceSigma::kShared);
  EXPECT_EQ(Value("solve.ab.change"), rejected + " rejected");
  EXPECT_EQ(Value("solve.ab.summary"), c->Summary());
  EXPECT_EQ(Value("solve.ab"), c->significant() ? "significant" : "not significant");
  const Eigen::Isometry3d& fs_b = state().result()->solution.flange_from_sensor;
  const Eigen::Vector3d dt = fs_b.translation() - a.solution.flange_from_sensor.translation();
  // The turn from A to B about the flange axes, deg.
  const Eigen::AngleAxisd turn(fs_b.linear() * a.solution.flange_from_sensor.linear().transpose());
  const Eigen::Vector3d dr = turn.angle() * turn.axis() * 180.0 / M_PI;
  EXPECT_EQ(Value("solve.ab.delta"), Format("%.6f %.6f %.6f %.6f %.6f %.6f", dr.x(), dr.y(), dr.z(),
                                            dt.x(), dt.y(), dt.z()));
  EXPECT_NE(Value("solve.ab.basis").find("WindowDifferenceSigma"), std::string::npos);
  // A's points in grey, under B's, where A's values are; A's legend entry.
  for (int chart = 0; chart < 2; ++chart) {
    const std::pair<int, int> g = GreyAtValues(pixels, a, chart);
    EXPECT_GE(g.first, g.second - 1) << "chart " << chart << ": " << g.first << " of " << g.second;
  }
  const DeltaDChart* dd = app_->views().delta_d();
  ASSERT_NE(dd, nullptr);
  ASSERT_NE(dd->overlay_used, nullptr);
  EXPECT_EQ(dd->overlay_used->GetInput()->GetNumberOfRows(), a.used);
  EXPECT_EQ(dd->legend.back().label, "A (pinned)");

  // Undo and redo keep A.
  ASSERT_TRUE(state().Undo());
  state().WaitForSolve();
  Frames(6);
  EXPECT_NE(state().pinned_a(), nullptr);
  EXPECT_EQ(Value("solve.ab.change"), "");
  EXPECT_EQ(Value("solve.ab"), "not significant") << "B has A's decisions again";
  ASSERT_TRUE(state().Redo());
  state().WaitForSolve();
  Frames(6);
  EXPECT_EQ(Value("solve.ab.change"), rejected + " rejected");

  // "pin B as A": the section drawn in the same frame compares the new A (B itself: no
  // difference), not the A the click replaced (freed by it).
  Click("solve.pin_a");
  Frames(2);
  ASSERT_EQ(state().pinned_a(), state().result());
  EXPECT_EQ(Value("status.text"), "B pinned as A");
  EXPECT_EQ(Value("solve.ab.change"), "");
  EXPECT_EQ(Value("solve.ab.delta"),
            Format("%.6f %.6f %.6f %.6f %.6f %.6f", 0.0, 0.0, 0.0, 0.0, 0.0, 0.0));

  // Another method: the two taken as independent.
  d = state().decisions();
  d.method = Method::kJoint;
  CommitAndShow(d);
  ASSERT_NE(state().result(), nullptr) << state().solve_error();
  EXPECT_NE(Value("solve.ab.basis").find("independent"), std::string::npos)
      << Value("solve.ab.basis");

  // No result for the decisions (an invalid window): no B, A kept and still clearable.
  d = state().decisions();
  d.window = std::array<double, 2>{0.95, 0.6};
  CommitAndShow(d);
  ASSERT_EQ(state().result(), nullptr);
  EXPECT_NE(state().pinned_a(), nullptr);
  EXPECT_EQ(Value("solve.ab"), "no B");
  EXPECT_EQ(app_->layout().rects().count("solve.clear_a"), 1u);
  ASSERT_TRUE(state().Undo());
  state().WaitForSolve();
  Frames(6);
  ASSERT_NE(state().result(), nullptr);

  Click("solve.clear_a");
  Frames(6);
  EXPECT_EQ(state().pinned_a(), nullptr);
  EXPECT_EQ(Value("solve.ab"), "");
  EXPECT_EQ(app_->views().delta_d()->overlay_used, nullptr);
  const std::vector<unsigned char> cleared = Frames(1);
  EXPECT_EQ(GreyAtValues(cleared, a, 0).first, 0) << "the grey markers are gone";
  EXPECT_EQ(app_->layout().rects().count("solve.pin_a"), 1u) << "it can be pinned again";
}

}  // namespace
}  // namespace spherecal
