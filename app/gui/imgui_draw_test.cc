// ClearWindowBackgrounds (app/gui/imgui_draw.h) against ImGui's own drawing, and retained frames
// (only what changed redrawn) against whole ones: GuiApp frames off-screen (EGL), compared pixel
// for pixel.
#include "app/gui/imgui_draw.h"

#include <gtest/gtest.h>

#include <GL/gl.h>

#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <array>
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
    o.final_in_strips = false;  // As the headless screenshot.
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
  std::vector<unsigned char> Frames(int n, float mouse_x = -1e30f, float mouse_y = -1e30f) {
    for (int i = 0; i < n; ++i) {
      NewHeadlessImGuiFrame(kWidth, kHeight, mouse_x, mouse_y);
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

// Retained frames redraw only the boxes ImGuiDamage and the views report; after each change a
// technician makes (a tooltip comes and goes, a selection, a new result, the help overlay),
// the retained image must equal the same frame drawn whole: a box missed leaves stale pixels.
TEST_F(ImGuiDrawTest, RetainedFramesEqualWholeFrames) {
  ASSERT_TRUE(app_->Open(std::string(SPHERECAL_SOURCE_DIR) + "/resources/sample-session"));
  app_->state()->WaitForSolve();
  app_->set_retained_frame(true);
  float mx = -1e30f, my = -1e30f;
  auto check = [&](const char* step, int frames) {
    const std::vector<unsigned char> retained = Frames(frames, mx, my);
    app_->set_retained_frame(false);
    const std::vector<unsigned char> whole = Frames(1, mx, my);
    EXPECT_EQ(Differ(retained, whole), 0u) << step;
    app_->set_retained_frame(true);
    Frames(2, mx, my);  // Whole once more (invalidated), then retained, before the next step.
  };
  check("opened", 8);
  // Nothing changed: nothing redrawn.
  Frames(1, mx, my);
  EXPECT_TRUE(app_->damage().empty());

  // Hover a sample's column in the ΔD chart: its tooltip and mark.
  const ChartFrame& f = app_->views().delta_d_frame();
  ASSERT_TRUE(f.valid && app_->views().delta_d() != nullptr);
  mx = f.XToPixel(app_->views().delta_d()->axis.x[5]);
  my = f.axes.y + 0.5f * f.axes.h;
  Frames(1, mx, my);
  Frames(1, mx, my);
  ASSERT_EQ(app_->layout().values().at("hovered"), app_->state()->session().samples[5].id);
  long area = 0;
  for (const IntBox& b : app_->damage()) area += long{b.x1 - b.x0} * (b.y1 - b.y0);
  EXPECT_LT(area, long{kWidth} * kHeight / 4) << "a tooltip redraws a small part";
  check("tooltip shown", 3);
  mx = my = -1e30f;
  check("tooltip gone", 3);
  app_->state()->selected = 3;
  check("selected", 8);
  Decisions d = app_->state()->decisions();
  d.window = std::array<double, 2>{0.3, 0.9};
  app_->state()->Preview(d);
  app_->state()->WaitForSolve();
  check("new result", 10);
  app_->set_help_visible(true);
  check("help shown", 3);
  app_->set_help_visible(false);
  check("help gone", 3);
  app_->state()->selected = -1;
  check("deselected", 8);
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
