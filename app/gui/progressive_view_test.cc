// The 3D view's prop registration and the plain frame path, off-screen (EGL) on the bundled
// sample session, by their pixels: a prop registered with one call shows in final images and,
// as it says, in drafts or not; the plain path renders the final images the progressive path
// ends with, whole, at every change.
#include "app/gui/progressive_view.h"

#include <gtest/gtest.h>

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkNew.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSphereSource.h>

#include "app/gui/app_state.h"
#include "app/gui/gui_views.h"
#include "app/gui/test_pixels.h"
#include "app/offscreen_window.h"

namespace spherecal {
namespace {

constexpr int kWidth = 960, kHeight = 600;

ViewLayout Layout() {
  ViewLayout v;
  v.view3d = {230, 0, 450, 330};
  v.profile = {230, 330, 180, 260};
  v.delta_d = {410, 330, 270, 130};
  v.ratio = {410, 460, 270, 130};
  v.width = kWidth;
  v.height = kHeight;
  return v;
}

class ProgressiveViewTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string error;
    window_ = OffscreenWindow::Create(kWidth, kHeight, &error);
    if (!window_) GTEST_SKIP() << "no EGL: " << error;
    state_ = AppState::Open(std::string(SPHERECAL_SOURCE_DIR) + "/resources/sample-session", false);
    state_->WaitForSolve();
    views_ = std::make_unique<GuiViews>(window_->render_window());
    ASSERT_EQ(views_->frame_path(), FramePath::kProgressive)
        << "EGL here is llvmpipe (or SPHERECAL_FRAME_PATH is set)";
    views_->SetLayout(Layout());
    views_->SetStillDelay(0.0);
    views_->Update(*state_);
  }
  void TearDown() override {
    views_.reset();
    state_.reset();
    window_.reset();
  }
  std::string Frame(bool force = false) {
    EXPECT_TRUE(window_->MakeCurrentAndBind());
    views_->Render(force);
    return views_->last_work();
  }
  std::vector<std::string> FramesUntilSettled() {
    std::vector<std::string> works;
    for (int i = 0; i < 30; ++i) {
      const std::string w = Frame();
      if (w == "blit" && views_->settled()) return works;
      works.push_back(w);
    }
    ADD_FAILURE() << "the views never settled";
    return works;
  }
  std::vector<unsigned char> Pixels(const PixelRect& r) {
    window_->MakeCurrentAndBind();
    const int x = static_cast<int>(r.x), w = static_cast<int>(r.w), h = static_cast<int>(r.h);
    return testing_util::ReadRgb(x, kHeight - static_cast<int>(r.y) - h, w, h);
  }
  // Pixels of exactly `rgb`.
  static size_t Count(const std::vector<unsigned char>& p, const unsigned char rgb[3]) {
    size_t n = 0;
    for (size_t i = 0; i + 2 < p.size(); i += 3) {
      n += p[i] == rgb[0] && p[i + 1] == rgb[1] && p[i + 2] == rgb[2];
    }
    return n;
  }
  // Pixels of the 3D view's images that differ more than 24 rows from a seam of the final
  // image's strips (FXAA does not look across a seam; see GuiViews::final_seams).
  size_t DifferAwayFromSeams(const std::vector<unsigned char>& a,
                             const std::vector<unsigned char>& b, const std::vector<int>& seams) {
    const int w = static_cast<int>(Layout().view3d.w), h = static_cast<int>(Layout().view3d.h);
    size_t n = 0;
    for (int row = 0; row < h; ++row) {
      bool near = false;
      for (int s : seams) near = near || std::abs(h - 1 - row - s) <= 24;
      if (near) continue;
      for (int x = 0; x < w; ++x) {
        const size_t i = 3 * (static_cast<size_t>(row) * static_cast<size_t>(w) + x);
        n += a[i] != b[i] || a[i + 1] != b[i + 1] || a[i + 2] != b[i + 2];
      }
    }
    return n;
  }
  // A ball of flat magenta (no shading: every pixel it covers is exactly 255, 0, 255) around
  // the sphere's centre, larger than the sphere.
  vtkSmartPointer<vtkActor> MagentaBall() {
    const CalibrationResult* r = state_->last_good();
    vtkNew<vtkSphereSource> source;
    const Eigen::Vector3d& c = r->solution.sphere_center;
    source->SetCenter(c.x(), c.y(), c.z());
    source->SetRadius(1.3 * r->solution.sphere_radius);
    source->SetThetaResolution(48);
    source->SetPhiResolution(24);
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputConnection(source->GetOutputPort());
    auto actor = vtkSmartPointer<vtkActor>::New();
    actor->SetMapper(mapper);
    actor->GetProperty()->SetColor(1.0, 0.0, 1.0);
    actor->GetProperty()->SetAmbient(1.0);
    actor->GetProperty()->SetDiffuse(0.0);
    actor->GetProperty()->SetSpecular(0.0);
    return actor;
  }
  // The 3D view drawn again as it is (the camera touched): its next frames are a draft, then
  // the final image.
  void Touch() { views_->renderer3d()->GetActiveCamera()->Modified(); }

  std::unique_ptr<OffscreenWindow> window_;
  std::unique_ptr<AppState> state_;
  std::unique_ptr<GuiViews> views_;
  static constexpr unsigned char kMagenta[3] = {255, 0, 255};
};

TEST_F(ProgressiveViewTest, ARegisteredPropShowsInFinalImagesAndInDraftsAsItSays) {
  const PixelRect v = Layout().view3d;
  FramesUntilSettled();
  const std::vector<unsigned char> without = Pixels(v);
  ASSERT_EQ(Count(without, kMagenta), 0u) << "nothing else is this colour";
  const size_t view_px = without.size() / 3;

  // Left out of drafts: the draft does not show it, the final image does.
  vtkSmartPointer<vtkActor> ball = MagentaBall();
  views_->view3d().AddProp(ball, {/*in_drafts=*/false, false, false});
  EXPECT_EQ(Frame(), "draft") << "a new prop makes the image out of date";
  EXPECT_EQ(Count(Pixels(v), kMagenta), 0u) << "the draft leaves it out";
  EXPECT_EQ(ball->GetVisibility(), 1) << "and shows it again after the draft";
  FramesUntilSettled();
  ASSERT_TRUE(views_->final_image());
  const size_t in_final = Count(Pixels(v), kMagenta);
  EXPECT_GT(in_final, view_px / 50) << "the final image shows it";

  // In drafts (the default): the draft shows it too.
  views_->view3d().RemoveProp(ball);
  views_->view3d().AddProp(ball);
  EXPECT_EQ(Frame(), "draft");
  EXPECT_GT(Count(Pixels(v), kMagenta), view_px / 50) << "the draft shows it";

  // Removed: the final image is the one without it again.
  views_->view3d().RemoveProp(ball);
  FramesUntilSettled();
  const std::vector<unsigned char> again = Pixels(v);
  EXPECT_EQ(Count(again, kMagenta), 0u);
  EXPECT_EQ(testing_util::DifferentPixels(again, without), 0u);
}

// Switched to the plain path, the 3D view renders its final image whole at the next change: the
// progressive path's final image (but near its strips' seams), exactly a forced frame's.
TEST_F(ProgressiveViewTest, ThePlainPathRendersTheSameFinalImageWhole) {
  const PixelRect v = Layout().view3d;
  state_->selected = state_->IndexOf("x04");
  views_->Update(*state_);
  FramesUntilSettled();
  ASSERT_TRUE(views_->final_image());
  const std::vector<int> seams = views_->final_seams();
  ASSERT_FALSE(seams.empty());
  const std::vector<unsigned char> striped = Pixels(v);

  views_->SetFramePath(FramePath::kPlain);
  EXPECT_EQ(views_->final_strips(), 1);
  Touch();
  EXPECT_EQ(Frame(), "final") << "no draft";
  EXPECT_TRUE(views_->final_image());
  EXPECT_EQ(views_->reduction(), 1);
  EXPECT_EQ(Frame(), "blit");
  EXPECT_TRUE(views_->settled());
  const std::vector<unsigned char> plain = Pixels(v);
  EXPECT_LT(DifferAwayFromSeams(plain, striped, seams), plain.size() / 3 / 2000);
  EXPECT_LT(testing_util::DifferentPixels(plain, striped), plain.size() / 3 / 100);
  EXPECT_EQ(Frame(true), "delta_d+ratio+profile+final");
  EXPECT_EQ(testing_util::DifferentPixels(Pixels(v), plain), 0u) << "a forced frame's image";

  // A drag: every moved frame renders the final image whole, no draft.
  views_->MouseDown(0, v.x + 150, v.y + 160, false, false);
  for (int i = 1; i <= 3; ++i) {
    views_->MouseMove(v.x + 150 + 12 * i, v.y + 160);
    EXPECT_EQ(Frame(), "final") << i;
    EXPECT_TRUE(views_->final_image());
    EXPECT_EQ(views_->reduction(), 1);
  }
  views_->MouseUp(0, v.x + 186, v.y + 160);
  for (const std::string& w : FramesUntilSettled()) EXPECT_EQ(w, "final");
  const std::vector<unsigned char> turned = Pixels(v);
  EXPECT_GT(testing_util::DifferentPixels(turned, plain), plain.size() / 3 / 20)
      << "the drag turned the view";
  EXPECT_EQ(Frame(true), "delta_d+ratio+profile+final");
  EXPECT_EQ(testing_util::DifferentPixels(Pixels(v), turned), 0u) << "a forced frame's image";
}

// From the start on the plain path: no frame deferred for the rebuild, every view in the first
// frame (final, whole), the charts' second render in the next, then blits; the same images as
// the progressive path's from the same history (a GuiViews whose first result has the
// selection), and a forced frame's.
TEST_F(ProgressiveViewTest, ThePlainPathRendersEveryViewInTheFirstFrame) {
  const ViewLayout l = Layout();
  const std::vector<PixelRect> rects = {l.view3d, l.delta_d, l.ratio, l.profile};
  state_->selected = state_->IndexOf("x04");
  // Both paths from the same history: a fresh GuiViews whose first result has the selection.
  auto fresh = [&](FramePath path) {
    views_.reset();
    views_ = std::make_unique<GuiViews>(window_->render_window());
    views_->SetFramePath(path);
    views_->SetLayout(l);
    views_->SetStillDelay(0.0);
    views_->Update(*state_);
  };
  fresh(FramePath::kProgressive);
  FramesUntilSettled();
  const std::vector<int> seams = views_->final_seams();
  const std::vector<unsigned char> striped = Pixels(l.view3d);
  std::vector<std::vector<unsigned char>> progressive;
  for (const PixelRect& r : rects) progressive.push_back(Pixels(r));
  EXPECT_EQ(Frame(true), "delta_d+ratio+profile+final");
  const std::vector<unsigned char> whole = Pixels(l.view3d);

  fresh(FramePath::kPlain);
  EXPECT_EQ(Frame(), "delta_d+ratio+profile+final");
  EXPECT_TRUE(views_->final_image());
  EXPECT_EQ(Frame(), "delta_d+ratio+profile") << "the charts' second render";
  EXPECT_EQ(Frame(), "blit");
  EXPECT_TRUE(views_->settled());
  std::vector<std::vector<unsigned char>> plain;
  for (const PixelRect& r : rects) plain.push_back(Pixels(r));
  for (size_t k = 1; k < rects.size(); ++k) {
    EXPECT_EQ(testing_util::DifferentPixels(plain[k], progressive[k]), 0u) << "view " << k;
  }
  EXPECT_EQ(testing_util::DifferentPixels(plain[0], whole), 0u)
      << "the 3D view: the progressive path's final image rendered whole";
  EXPECT_LT(DifferAwayFromSeams(plain[0], striped, seams), plain[0].size() / 3 / 2000)
      << "and its final image in strips but near their seams";
  EXPECT_EQ(Frame(true), "delta_d+ratio+profile+final");
  for (size_t k = 0; k < rects.size(); ++k) {
    EXPECT_EQ(testing_util::DifferentPixels(Pixels(rects[k]), plain[k]), 0u) << "view " << k;
  }
}

}  // namespace
}  // namespace spherecal
