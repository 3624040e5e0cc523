// ClearWindowBackgrounds (app/gui/imgui_draw.h) against ImGui's own drawing: whole GuiApp frames
// off-screen (EGL), the panels' backgrounds cleared or drawn by ImGui, compared pixel for pixel.
#include "app/gui/imgui_draw.h"

#include <gtest/gtest.h>

#include <GL/gl.h>

#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <memory>
#include <string>
#include <vector>

#include "app/gui/app_state.h"
#include "app/gui/gui_frame.h"
#include "app/gui/test_pixels.h"
#include "app/offscreen_window.h"

namespace spherecal {
namespace {

class ImGuiDrawTest : public ::testing::Test {
 protected:
  // An odd size: the status bar and the open panel then sit at half pixels.
  static constexpr int kWidth = 1201, kHeight = 751;

  void SetUp() override {
    std::string error;
    window_ = OffscreenWindow::Create(kWidth, kHeight, &error);
    if (!window_) GTEST_SKIP() << "no EGL: " << error;
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    SetUpImGuiStyle();
    ImGui_ImplOpenGL3_Init("#version 150");
    GuiAppOptions o;
    o.persist = false;
    o.measured_frames = false;
    o.still_delay_s = 0.0;
    app_ = std::make_unique<GuiApp>(window_->render_window(), o);
  }
  void TearDown() override {
    if (!window_) return;
    app_.reset();
    ImGui_ImplOpenGL3_Shutdown();
    ImGui::DestroyContext();
    window_.reset();
  }

  // `n` frames as the headless screenshot draws them; the last one's RGB pixels.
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
  // Pixels (x, y from the top left) of `p` with exactly `c`.
  static bool Is(const std::vector<unsigned char>& p, int x, int y, const Rgb& c) {
    const size_t i = 3 * (static_cast<size_t>(kHeight - 1 - y) * kWidth + x);
    for (int k = 0; k < 3; ++k) {
      if (p[i + k] != static_cast<unsigned char>(std::lround(c[k] * 255.0))) return false;
    }
    return true;
  }
  static size_t Differ(const std::vector<unsigned char>& a, const std::vector<unsigned char>& b) {
    return testing_util::DifferentPixels(a, b);
  }

  std::unique_ptr<OffscreenWindow> window_;
  std::unique_ptr<GuiApp> app_;
};

TEST_F(ImGuiDrawTest, ClearedPanelsEqualImGuisBackgrounds) {
  ASSERT_TRUE(app_->Open(std::string(SPHERECAL_SOURCE_DIR) + "/resources/sample-session"));
  app_->state()->WaitForSolve();
  const std::vector<unsigned char> cleared = Frames(8);  // Tables and views settled.
  app_->set_clear_panels(false);
  const std::vector<unsigned char> drawn = Frames(2);
  EXPECT_EQ(Differ(cleared, drawn), 0u);
  // The panels are there: the left column's background below the Session panel's title bar,
  // a pixel left of the 3D view, and the page background does not show through.
  EXPECT_TRUE(Is(cleared, 5, 60, kPanelBackground));
  EXPECT_FALSE(Is(cleared, 5, 60, kPageBackground));
  app_->set_clear_panels(true);
  EXPECT_EQ(Differ(Frames(2), drawn), 0u) << "and back";
  // The help overlay, a window with its own background, over the panels and the views.
  app_->set_help_visible(true);
  const std::vector<unsigned char> help_cleared = Frames(3);
  app_->set_clear_panels(false);
  const std::vector<unsigned char> help_drawn = Frames(2);
  EXPECT_EQ(Differ(help_cleared, help_drawn), 0u);
  EXPECT_GT(Differ(help_drawn, drawn), 10000u) << "the overlay is drawn";
}

TEST_F(ImGuiDrawTest, ClearedOpenPanelEqualsImGuisBackground) {
  const std::vector<unsigned char> cleared = Frames(4);  // No session: the open panel.
  app_->set_clear_panels(false);
  const std::vector<unsigned char> drawn = Frames(2);
  EXPECT_EQ(Differ(cleared, drawn), 0u);
  EXPECT_TRUE(Is(cleared, kWidth / 2, kHeight / 4 + 200, kPanelBackground));
  EXPECT_TRUE(Is(cleared, 5, kHeight / 2, kPageBackground));
}

}  // namespace
}  // namespace spherecal
