// FrameCompositor on the views' plain path (a GPU's): a retained frame that changes anything is
// drawn whole, one that changes nothing not at all, and the image is the whole frame's. GuiApp
// frames off-screen (EGL), compared pixel for pixel.
#include "app/gui/compositor.h"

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

class FrameCompositorTest : public ::testing::Test {
 protected:
  static constexpr int kWidth = 1200, kHeight = 750;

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
  // `n` headless frames; the last one's RGB pixels.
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
  bool DamageIsTheWholeWindow() const {
    const IntBox window = {0, 0, kWidth, kHeight};
    return app_->damage().size() == 1 && app_->damage()[0] == window;
  }

  std::unique_ptr<OffscreenWindow> window_;
  std::unique_ptr<GuiApp> app_;
};

TEST_F(FrameCompositorTest, ThePlainPathDrawsAWholeFrameOrNone) {
  ASSERT_TRUE(app_->Open(std::string(SPHERECAL_SOURCE_DIR) + "/resources/sample-session"));
  app_->state()->WaitForSolve();
  app_->views().SetFramePath(FramePath::kPlain);
  app_->set_retained_frame(true);
  Frames(6);
  EXPECT_TRUE(app_->views().settled());
  Frames(1);
  EXPECT_TRUE(app_->damage().empty()) << "nothing changed: nothing drawn";

  // Hover a sample's column in the ΔD chart (its tooltip and mark): a small change, the whole
  // frame drawn, the same pixels as a frame drawn whole.
  const ChartFrame& f = app_->views().delta_d_frame();
  ASSERT_TRUE(f.valid && app_->views().delta_d() != nullptr);
  const float mx = f.XToPixel(app_->views().delta_d()->axis.x[5]);
  const float my = f.axes.y + 0.5f * f.axes.h;
  Frames(1, mx, my);
  EXPECT_TRUE(DamageIsTheWholeWindow());
  const std::vector<unsigned char> retained = Frames(1, mx, my);
  ASSERT_EQ(app_->layout().values().at("hovered"), app_->state()->session().samples[5].id);
  app_->set_retained_frame(false);
  const std::vector<unsigned char> whole = Frames(1, mx, my);
  EXPECT_EQ(testing_util::DifferentPixels(retained, whole), 0u);

  // A new selection: every view that shows it renders in the frame after the rebuild's.
  app_->set_retained_frame(true);
  Frames(2, mx, my);
  app_->state()->selected = 3;
  Frames(1, mx, my);
  EXPECT_TRUE(DamageIsTheWholeWindow());
  EXPECT_EQ(app_->views().last_work(), "profile+final") << "no frame deferred, no draft";
  EXPECT_TRUE(app_->views().final_image());
}

}  // namespace
}  // namespace spherecal
