// The per-sample diagnosis in the window (issue 19): the selected sample's line in the Review
// panel and in the Samples table's tooltip, in the warnings' vermillion, and the samples.csv
// export, byte-identical to `spherecal calibrate SESSION --review ... --samples-csv F`.
#include <gtest/gtest.h>
#include <unistd.h>

#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "app/commands.h"
#include "app/gui/app_state.h"
#include "app/gui/gui_frame.h"
#include "app/gui/test_pixels.h"
#include "app/offscreen_window.h"
#include "core/diagnosis.h"
#include "core/file_output.h"
#include "core/review_io.h"
#include "core/session_io.h"
#include "core/simulator.h"
#include "views/style.h"

namespace spherecal {
namespace {
namespace fs = std::filesystem;

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class GuiDiagnosisTest : public ::testing::Test {
 protected:
  static constexpr int kWidth = 1600, kHeight = 1000;
  static constexpr size_t kFaulty = 1;  // x02: its pose 5 mm off.

  void SetUp() override {
    std::string error;
    window_ = OffscreenWindow::Create(kWidth, kHeight, &error);
    if (!window_) GTEST_SKIP() << "no EGL: " << error;
    dir_ = fs::temp_directory_path() /
           ("spherecal_gui_diagnosis_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "out");
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    SetUpImGuiStyle();
    ImGui_ImplOpenGL3_Init("#version 150");
    GuiAppOptions o;
    o.persist = false;
    o.measured_frames = false;
    o.still_delay_s = 0.0;
    o.final_in_strips = false;
    o.export_folder = (dir_ / "out").string();
    app_ = std::make_unique<GuiApp>(window_->render_window(), o);
    // The paper's cell with one pose 5 mm off: the solve sets it aside, the diagnosis names it.
    SimulatorOptions sim;
    sim.seed = 3;
    SimulatedSession s = Simulate(sim);
    s.session.samples[kFaulty].base_from_flange.translation() += Eigen::Vector3d(3.0, -4.0, 0.0);
    s.session.samples[kFaulty].pose_values =
        ValuesFromPose(s.session.convention, s.session.samples[kFaulty].base_from_flange, 1.0);
    WriteSession(s.session, dir_ / "session", false);
    ASSERT_TRUE(app_->Open((dir_ / "session").string()));
    state().WaitForSolve();
    ASSERT_NE(state().result(), nullptr);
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
  // `n` frames with the mouse at (x, y); the last one's RGB pixels (rows bottom up).
  std::vector<unsigned char> Frames(int n, float x = -1e30f, float y = -1e30f) {
    for (int i = 0; i < n; ++i) {
      NewHeadlessImGuiFrame(kWidth, kHeight, x, y);
      app_->Frame(kWidth, kHeight);
      ImGui::Render();
      EXPECT_TRUE(window_->MakeCurrentAndBind());
      app_->RenderVtk();
      app_->DrawImGui();
    }
    return testing_util::ReadRgb(0, 0, kWidth, kHeight);
  }
  void Click(const std::string& name) {
    ASSERT_EQ(app_->layout().rects().count(name), 1u) << name;
    const PixelRect b = app_->layout().rects().at(name);
    for (int press = 0; press < 2; ++press) {
      NewHeadlessImGuiFrame(kWidth, kHeight, b.x + 0.5f * b.w, b.y + 0.5f * b.h);
      ImGui::GetIO().MouseDown[0] = press == 0;
      app_->Frame(kWidth, kHeight);
      ImGui::Render();
      ASSERT_TRUE(window_->MakeCurrentAndBind());
      app_->RenderVtk();
      app_->DrawImGui();
    }
  }
  std::string Value(const std::string& name) {
    const auto& v = app_->layout().values();
    const auto it = v.find(name);
    return it == v.end() ? "<none>" : it->second;
  }
  bool Has(const std::string& name) { return app_->layout().rects().count(name) == 1; }
  // Pixels within the rect `name` close to `c`.
  int CountColor(const std::vector<unsigned char>& p, const std::string& name, const Rgb& c) {
    if (!Has(name)) return 0;
    const PixelRect r = app_->layout().rects().at(name);
    int n = 0;
    for (int y = std::max(0, static_cast<int>(r.y)); y < std::min<int>(kHeight, r.y + r.h); ++y) {
      for (int x = std::max(0, static_cast<int>(r.x)); x < std::min<int>(kWidth, r.x + r.w); ++x) {
        const size_t i = 3 * (static_cast<size_t>(kHeight - 1 - y) * kWidth + x);
        bool near = true;
        for (int k = 0; k < 3; ++k) near &= std::abs(p[i + k] - c[k] * 255.0) < 40;
        n += near;
      }
    }
    return n;
  }

  std::unique_ptr<OffscreenWindow> window_;
  std::unique_ptr<GuiApp> app_;
  fs::path dir_;
};

// The selected sample's line in the Review panel, in vermillion; a fine sample has none.
TEST_F(GuiDiagnosisTest, TheSelectedSamplesDiagnosisIsInTheReviewPanel) {
  const std::vector<SampleDiagnosis> d = DiagnoseSamples(state().session(), *state().result());
  ASSERT_EQ(d[kFaulty].kind, DiagnosisKind::kPose) << d[kFaulty].text;
  state().selected = static_cast<int>(kFaulty);
  std::vector<unsigned char> pixels = Frames(4);
  EXPECT_EQ(Value("review.diagnosis"), d[kFaulty].text);
  EXPECT_NE(d[kFaulty].text.find("→ pose problem"), std::string::npos) << d[kFaulty].text;
  EXPECT_GT(CountColor(pixels, "review.diagnosis", okabe_ito::kVermillion), 30)
      << "drawn in the warnings' colour";
  // A sample the diagnosis finds fine: no line.
  int fine = -1;
  for (size_t i = 0; i < d.size() && fine < 0; ++i) {
    if (d[i].kind == DiagnosisKind::kNone) fine = static_cast<int>(i);
  }
  ASSERT_GE(fine, 0);
  state().selected = fine;
  Frames(3);
  EXPECT_EQ(Value("review.diagnosis"), "");
  EXPECT_FALSE(Has("review.diagnosis"));
  // The operator rejects the faulty sample: the line says so, and still why.
  Decisions rejected = state().decisions();
  rejected.operator_rejected.insert(state().session().samples[kFaulty].id);
  state().Commit(rejected);
  state().WaitForSolve();
  state().selected = static_cast<int>(kFaulty);
  Frames(4);
  EXPECT_EQ(Value("review.diagnosis").rfind("operator-rejected; arc fits to ", 0), 0u)
      << Value("review.diagnosis");
}

// Hovering a row of the Samples table shows the sample's diagnosis in the tooltip, coloured.
TEST_F(GuiDiagnosisTest, TheSamplesTooltipShowsTheDiagnosis) {
  const std::vector<SampleDiagnosis> d = DiagnoseSamples(state().session(), *state().result());
  Frames(3);
  const std::string row = "samples.row." + state().session().samples[kFaulty].id;
  ASSERT_TRUE(Has(row));
  const PixelRect b = app_->layout().rects().at(row);
  // ImGui shows a tooltip once the mouse has rested on the item.
  std::vector<unsigned char> pixels = Frames(8, b.x + 10.0f, b.y + 0.5f * b.h);
  EXPECT_EQ(Value("samples.tooltip_diagnosis"), d[kFaulty].text);
  ASSERT_TRUE(Has("samples.tooltip_diagnosis"));
  EXPECT_GT(CountColor(pixels, "samples.tooltip_diagnosis", okabe_ito::kVermillion), 30);
}

// The window's samples.csv is the CLI's for the same decisions, byte for byte, with the
// diagnosis as its last column.
TEST_F(GuiDiagnosisTest, TheSamplesCsvExportIsCalibrateReviews) {
  Decisions decisions = state().decisions();
  decisions.operator_rejected.insert(state().session().samples[5].id);
  decisions.window = std::array<double, 2>{0.3, 0.97};
  state().Commit(decisions);
  state().WaitForSolve();
  Frames(3);
  Click("solve.export_csv");
  Frames(1);
  if (!Value("solve.pending_export").empty()) {  // A "fail" verdict asks first.
    Frames(1);
    Click("solve.confirm_export");
    Frames(1);
  }
  const fs::path exported = dir_ / "out" / "samples.csv";
  EXPECT_EQ(Value("status.text"), "wrote " + exported.string());
  ASSERT_TRUE(fs::exists(exported));
  const fs::path review = dir_ / "review.json";
  WriteFileAtomically(review, DecisionsToJson(state().decisions()).dump(2) + "\n");
  fs::create_directories(dir_ / "cli");
  std::vector<std::string> args = {"spherecal",
                                   "calibrate",
                                   (dir_ / "session").string(),
                                   "-o",
                                   (dir_ / "cli" / "result.json").string(),
                                   "--review",
                                   review.string(),
                                   "--samples-csv",
                                   (dir_ / "cli" / "samples.csv").string()};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  std::ostringstream out, err;
  const int code = RunCli(static_cast<int>(argv.size()), argv.data(), out, err);
  ASSERT_TRUE(code == kExitOk || code == kExitVerdictFail) << err.str();
  const std::string csv = ReadAll(exported);
  EXPECT_EQ(csv, ReadAll(dir_ / "cli" / "samples.csv"));
  EXPECT_NE(csv.find(",influence_sigma,diagnosis\n"), std::string::npos);
  const std::vector<SampleDiagnosis> d = DiagnoseSamples(state().session(), *state().result());
  EXPECT_NE(csv.find(",\"" + d[kFaulty].text + "\"\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",\"operator-rejected\"\n"), std::string::npos) << csv;
}

}  // namespace
}  // namespace spherecal
