// GuiViews off-screen (EGL) on the bundled sample session: what each frame renders (at most one
// view: drafts during a camera drag, then the final image, the charts reused; a new selection
// or result reaching its views over the next frames), and the cached images against a forced
// full render, pixel for pixel.
#include "app/gui/gui_views.h"

#include <gtest/gtest.h>

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <vtkCamera.h>
#include <vtkProp.h>
#include <vtkPropCollection.h>
#include <vtkRenderer.h>

#include <Eigen/Eigenvalues>
#include <filesystem>
#include <functional>

#include <unistd.h>

#include "app/gui/app_state.h"
#include "app/gui/test_pixels.h"
#include "app/offscreen_window.h"
#include "core/session_io.h"
#include "views/scene.h"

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

class GuiViewsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string error;
    window_ = OffscreenWindow::Create(kWidth, kHeight, &error);
    if (!window_) GTEST_SKIP() << "no EGL: " << error;
    state_ = AppState::Open(std::string(SPHERECAL_SOURCE_DIR) + "/resources/sample-session", false);
    state_->WaitForSolve();
    views_ = std::make_unique<GuiViews>(window_->render_window());
    views_->SetLayout(Layout());
    views_->SetStillDelay(0.0);
    views_->Update(*state_);
  }
  void TearDown() override {
    views_.reset();
    state_.reset();
    window_.reset();
    for (const auto& d : dirs_) std::filesystem::remove_all(d);
  }

  // One frame's VTK step; returns what it did.
  std::string Frame(bool force = false) {
    EXPECT_TRUE(window_->MakeCurrentAndBind());
    views_->Render(force);
    return views_->last_work();
  }
  // Frames until one only blits with nothing left to render; what each rendered (each must be
  // one view: a frame renders at most one).
  std::vector<std::string> FramesUntilSettled() {
    std::vector<std::string> works;
    for (int i = 0; i < 30; ++i) {
      const std::string w = Frame();
      if (w == "blit" && views_->settled()) return works;
      EXPECT_EQ(w.find('+'), std::string::npos) << "one view a frame: " << w;
      works.push_back(w);
    }
    ADD_FAILURE() << "the views never settled";
    return works;
  }
  // The sample session with the paper's r/R window applied: another result, as a slider gives.
  static std::unique_ptr<AppState> PaperWindowState() {
    auto other =
        AppState::Open(std::string(SPHERECAL_SOURCE_DIR) + "/resources/sample-session", false);
    Decisions d = other->decisions();
    d.window = std::array<double, 2>{0.6, 0.92};
    other->Preview(d);
    other->WaitForSolve();
    return other;
  }
  // The sample session changed by `change`, written to a folder of its own and opened, solved.
  std::unique_ptr<AppState> ChangedState(const std::string& name,
                                         const std::function<void(Session*)>& change) {
    Session s = ReadSession(std::string(SPHERECAL_SOURCE_DIR) + "/resources/sample-session");
    change(&s);
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() /
        ("spherecal_gui_views_" + std::to_string(getpid()) + "_" + name);
    std::filesystem::remove_all(dir);
    WriteSession(s, dir, false);
    dirs_.push_back(dir);
    auto state = AppState::Open(dir, false);
    state->WaitForSolve();
    return state;
  }
  // The sample session with every flange pose moved by `d` (base frame, mm): the sphere the
  // solve finds moves by `d`.
  std::unique_ptr<AppState> MovedState(const Eigen::Vector3d& d) {
    return ChangedState("moved", [d](Session* s) {
      for (Sample& sample : s->samples) {
        sample.base_from_flange.pretranslate(d);
        sample.pose_values.clear();  // Written from base_from_flange.
      }
    });
  }
  // The sample session as a real sensor reports it: profile ranges from another origin (250 mm
  // nearer), which the views' sensor model (120-420 mm) does not hold.
  std::unique_ptr<AppState> OtherSensorState() {
    return ChangedState("other_sensor", [](Session* s) {
      for (Sample& sample : s->samples) {
        for (Eigen::Vector2d& p : sample.profile) p.y() -= 250.0;
      }
    });
  }
  // The projected sphere's diameter, window pixels (the 3D view's camera).
  float SphereDiameterPx(const AppState& state) {
    const CalibrationResult* r = state.last_good();
    vtkCamera* cam = views_->renderer3d()->GetActiveCamera();
    double up[3];
    cam->GetViewUp(up);
    const Eigen::Vector3d u(up[0], up[1], up[2]);
    float x0, y0, x1, y1;
    EXPECT_TRUE(
        views_->Project(r->solution.sphere_center + r->solution.sphere_radius * u, &x0, &y0));
    EXPECT_TRUE(
        views_->Project(r->solution.sphere_center - r->solution.sphere_radius * u, &x1, &y1));
    return std::hypot(x1 - x0, y1 - y0);
  }
  // Sorted, with each "final" repeated for the final image's strips (one a frame).
  std::vector<std::string> Sorted(std::vector<std::string> v) {
    std::sort(v.begin(), v.end());
    return v;
  }
  std::vector<std::string> WithStrips(std::vector<std::string> v) {
    std::vector<std::string> out;
    for (const std::string& w : v) {
      for (int k = 0; k < (w == "final" ? views_->final_strips() : 1); ++k) out.push_back(w);
    }
    return Sorted(out);
  }
  // The bound framebuffer's pixels inside `r` (RGB, rows bottom up).
  std::vector<unsigned char> Pixels(const PixelRect& r) {
    window_->MakeCurrentAndBind();
    const int x = static_cast<int>(r.x), w = static_cast<int>(r.w), h = static_cast<int>(r.h);
    const int y = kHeight - static_cast<int>(r.y) - h;
    return testing_util::ReadRgb(x, y, w, h);
  }
  static size_t Differ(const std::vector<unsigned char>& a, const std::vector<unsigned char>& b) {
    return testing_util::DifferentPixels(a, b);
  }
  // Pixels of the 3D view's images `a` and `b` (Pixels(view3d)) that differ more than 24 rows
  // from a seam of the final image's strips (see GuiViews::final_seams). A strip's projection
  // is the whole view's remapped, which moves depths in the last bits: where translucent
  // patches overlap a few pixels come out a level or two apart (16-32 of 410 000 here). The
  // bottom left corner the axes triad's box covered (white in both images) until the triad
  // became the window's overlay (issue 19 #4) is left out, as it was: the same pixels compared.
  size_t DifferAwayFromSeams(const std::vector<unsigned char>& a,
                             const std::vector<unsigned char>& b) {
    const PixelRect v = Layout().view3d;
    const int w = static_cast<int>(v.w), h = static_cast<int>(v.h);
    const int side = static_cast<int>(std::min({130.0f, v.w * 0.22f, v.h * 0.3f}));
    const std::vector<int> seams = views_->final_seams();
    size_t n = 0;
    for (int row = 0; row < h; ++row) {  // From the bottom.
      const int top = h - 1 - row;
      bool near = false;
      for (int s : seams) near = near || std::abs(top - s) <= 24;
      if (near) continue;
      for (int x = 0; x < w; ++x) {
        if (x >= 4 && x < 4 + side && row >= 4 && row < 4 + side) continue;  // The triad's box.
        const size_t i = 3 * (static_cast<size_t>(row) * static_cast<size_t>(w) + x);
        n += a[i] != b[i] || a[i + 1] != b[i + 1] || a[i + 2] != b[i + 2];
      }
    }
    return n;
  }

  std::unique_ptr<OffscreenWindow> window_;
  std::unique_ptr<AppState> state_;
  std::unique_ptr<GuiViews> views_;
  std::vector<std::filesystem::path> dirs_;
};

TEST_F(GuiViewsTest, DragRendersDraftsThenTheFinalImageAndReusesTheCharts) {
  // First frames: none in the frame of the first build (Update's rebuild is that frame's work),
  // then one view a frame, the 3D view first (as a draft); each chart twice (the second render
  // after its axes laid themselves out); the 3D final image; then blits.
  const std::vector<std::string> first = FramesUntilSettled();
  ASSERT_GE(first.size(), 2u);
  EXPECT_EQ(first[0], "blit");
  EXPECT_EQ(first[1], "draft");
  EXPECT_GT(views_->final_strips(), 1);
  EXPECT_EQ(Sorted(first), WithStrips({"blit", "delta_d", "delta_d", "draft", "final", "profile",
                                       "profile", "ratio", "ratio"}));
  EXPECT_TRUE(views_->final_image());
  const std::vector<unsigned char> before = Pixels(Layout().view3d);
  const std::vector<unsigned char> charts = Pixels(Layout().delta_d);
  double position[3];
  views_->renderer3d()->GetActiveCamera()->GetPosition(position);

  // A drag: every moved frame is a draft at reduced resolution; the charts are not rendered.
  const PixelRect v = Layout().view3d;
  views_->MouseDown(0, v.x + 150, v.y + 160, false, false);
  EXPECT_TRUE(views_->dragging());
  for (int i = 1; i <= 5; ++i) {
    views_->MouseMove(v.x + 150 + 12 * i, v.y + 160);
    EXPECT_EQ(Frame(), "draft") << i;
    EXPECT_EQ(views_->reduction(), GuiViews::kDraftReduction);
    EXPECT_FALSE(views_->final_image());
  }
  EXPECT_EQ(Frame(), "blit") << "the mouse held still: the draft stays, no final image yet";
  EXPECT_EQ(Differ(Pixels(Layout().delta_d), charts), 0u) << "the charts' image is reused";
  views_->MouseUp(0, v.x + 210, v.y + 160);

  // Let go: the final image, a strip a frame (the draft shown until the last), then blits.
  const std::vector<unsigned char> draft = Pixels(v);
  for (int k = 1; k < views_->final_strips(); ++k) {
    EXPECT_EQ(Frame(), "final") << k;
    EXPECT_FALSE(views_->final_image());
    EXPECT_EQ(Differ(Pixels(v), draft), 0u) << "the draft stays until the last strip";
  }
  EXPECT_EQ(Frame(), "final");
  EXPECT_TRUE(views_->final_image());
  EXPECT_EQ(views_->reduction(), 1);
  EXPECT_EQ(Frame(), "blit");
  EXPECT_TRUE(views_->settled());
  double moved[3];
  views_->renderer3d()->GetActiveCamera()->GetPosition(moved);
  EXPECT_GT(std::hypot(moved[0] - position[0], moved[1] - position[1], moved[2] - position[2]), 1.0)
      << "the drag turned the camera";
  const std::vector<unsigned char> after = Pixels(v);
  EXPECT_GT(Differ(after, before), after.size() / 3 / 20) << "the picture shows the new view";

  // The final image is what a forced full render of the same state draws (which renders it
  // whole: near the strips' seams FXAA may differ).
  EXPECT_EQ(Frame(true), "delta_d+ratio+profile+final");
  EXPECT_LT(DifferAwayFromSeams(Pixels(v), after), after.size() / 3 / 2000);
  EXPECT_LT(Differ(Pixels(v), after), after.size() / 3 / 100);
  EXPECT_EQ(Differ(Pixels(Layout().delta_d), charts), 0u);
}

// The mouse turns the camera even when every frame so far was forced (final images only, as a
// headless frame draws them): the drafts' window had never rendered.
TEST_F(GuiViewsTest, DragAfterForcedFramesTurnsTheCamera) {
  EXPECT_EQ(Frame(true), "delta_d+ratio+profile+final");
  vtkCamera* camera = views_->renderer3d()->GetActiveCamera();
  const unsigned long before = camera->GetMTime();
  const PixelRect v = Layout().view3d;
  views_->MouseDown(0, v.x + 150, v.y + 160, false, false);
  views_->MouseMove(v.x + 190, v.y + 160);
  views_->MouseUp(0, v.x + 190, v.y + 160);
  EXPECT_GT(camera->GetMTime(), before);
}

// A new selection re-renders only what shows it: the 3D overlay and the profile chart, one a
// frame, not the ΔD and r/R charts (ImGui marks the selection on them).
TEST_F(GuiViewsTest, NewSelectionRendersTheProfileAndThe3DViewOnly) {
  FramesUntilSettled();
  const std::vector<unsigned char> empty_profile = Pixels(Layout().profile);
  const std::vector<unsigned char> charts = Pixels(Layout().delta_d);
  state_->selected = state_->IndexOf("y03");
  views_->Update(*state_);
  const std::vector<std::string> frames = FramesUntilSettled();
  ASSERT_GE(frames.size(), 2u);
  EXPECT_EQ(frames[0], "blit") << "the frame of the rebuild";
  EXPECT_EQ(frames[1], "draft");
  EXPECT_EQ(Sorted(frames), WithStrips({"blit", "draft", "final", "profile", "profile"}));
  const std::vector<unsigned char> profile = Pixels(Layout().profile);
  EXPECT_GT(Differ(profile, empty_profile), profile.size() / 3 / 50) << "the profile is drawn";
  EXPECT_EQ(Differ(Pixels(Layout().delta_d), charts), 0u);
  EXPECT_EQ(Frame(true), "delta_d+ratio+profile+final");
  EXPECT_EQ(Differ(Pixels(Layout().profile), profile), 0u) << "the cached profile is final";
}

// A new result while the operator holds the r/R slider: every view shows it within five
// frames (the rebuild's, then one view a frame); the charts' second renders and the 3D final
// image wait for the slider's release. Then the window shows exactly what a forced full render
// draws.
TEST_F(GuiViewsTest, NewResultReachesEveryViewOneViewAFrame) {
  state_->selected = state_->IndexOf("x04");
  views_->Update(*state_);
  FramesUntilSettled();
  const std::unique_ptr<AppState> other = PaperWindowState();
  other->selected = state_->selected;
  const std::vector<unsigned char> ratio_before = Pixels(Layout().ratio);
  views_->SetInteractive(true);
  views_->Update(*other);
  std::vector<std::string> frames;
  for (int i = 0; i < 5; ++i) frames.push_back(Frame());
  EXPECT_EQ(frames[0], "blit");
  EXPECT_EQ(frames[1], "draft");
  EXPECT_EQ(Sorted(frames),
            (std::vector<std::string>{"blit", "delta_d", "draft", "profile", "ratio"}));
  EXPECT_EQ(Frame(), "blit") << "no settling render while the slider is held";
  EXPECT_GT(Differ(Pixels(Layout().ratio), ratio_before), 100u) << "the window band moved";
  views_->SetInteractive(false);
  EXPECT_EQ(Sorted(FramesUntilSettled()), WithStrips({"delta_d", "final", "profile", "ratio"}));
  const ViewLayout l = Layout();
  const std::vector<PixelRect> rects = {l.view3d, l.delta_d, l.ratio, l.profile};
  std::vector<std::vector<unsigned char>> cached;
  for (const PixelRect& r : rects) cached.push_back(Pixels(r));
  EXPECT_EQ(Frame(true), "delta_d+ratio+profile+final");
  EXPECT_LT(DifferAwayFromSeams(Pixels(rects[0]), cached[0]), cached[0].size() / 3 / 2000)
      << "3D, strips or whole";
  EXPECT_LT(Differ(Pixels(rects[0]), cached[0]), cached[0].size() / 3 / 100);
  for (size_t k = 1; k < rects.size(); ++k) {
    EXPECT_EQ(Differ(Pixels(rects[k]), cached[k]), 0u) << "view " << k;
  }
}

// Zoomed in on a selection (as N frames it), the scene is behind the axes triad, which is drawn
// with the last strip over strips done before it: the striped final image is still the whole
// one.
TEST_F(GuiViewsTest, StripsEqualTheWholeImageZoomedIn) {
  state_->selected = state_->IndexOf("x10");
  views_->Update(*state_);
  views_->FrameSample(*state_, state_->selected);
  FramesUntilSettled();
  ASSERT_TRUE(views_->final_image());
  const std::vector<unsigned char> striped = Pixels(Layout().view3d);
  EXPECT_EQ(Frame(true), "delta_d+ratio+profile+final");
  const std::vector<unsigned char> whole = Pixels(Layout().view3d);
  EXPECT_LT(DifferAwayFromSeams(striped, whole), whole.size() / 3 / 2000);
  EXPECT_LT(Differ(striped, whole), whole.size() / 3 / 100);
}

// A frame that rebuilds renders no view, but not two in a row: with a new result every frame
// (a slider moved every frame) every other frame renders one, and each view is reached.
TEST_F(GuiViewsTest, AResultEveryFrameStillReachesTheViews) {
  FramesUntilSettled();
  const std::unique_ptr<AppState> other = PaperWindowState();
  views_->SetInteractive(true);
  std::vector<std::string> frames;
  for (int i = 0; i < 8; ++i) {
    views_->Update(i % 2 == 0 ? *other : *state_);
    frames.push_back(Frame());
  }
  views_->SetInteractive(false);
  EXPECT_EQ(frames, (std::vector<std::string>{"blit", "draft", "blit", "delta_d", "blit", "ratio",
                                              "blit", "profile"}));
}

// A new result with a sample selected replaces the selection's props: the 3D view holds as many
// props after ten results as after one (the old selection's were left in it, each new result
// adding eleven more to every render), and the same ones (updated in place).
TEST_F(GuiViewsTest, NewResultsKeepOneSelectionsProps) {
  state_->selected = state_->IndexOf("x04");
  views_->Update(*state_);
  FramesUntilSettled();
  const std::unique_ptr<AppState> other = PaperWindowState();
  other->selected = state_->selected;
  vtkRenderer* r = views_->renderer3d();
  const int props = r->GetViewProps()->GetNumberOfItems();
  std::vector<vtkProp*> before;
  for (int i = 0; i < props; ++i) {
    before.push_back(vtkProp::SafeDownCast(r->GetViewProps()->GetItemAsObject(i)));
  }
  for (int i = 0; i < 10; ++i) {
    views_->Update(i % 2 == 0 ? *other : *state_);
    Frame();
  }
  ASSERT_EQ(r->GetViewProps()->GetNumberOfItems(), props);
  for (int i = 0; i < props; ++i) {
    EXPECT_EQ(r->GetViewProps()->GetItemAsObject(i), before[i]) << "prop " << i;
  }
  // Another selection: the same props again, now showing that sample.
  state_->selected = state_->IndexOf("y05");
  views_->Update(*state_);
  Frame();
  EXPECT_EQ(r->GetViewProps()->GetNumberOfItems(), props);
  state_->selected = -1;
  views_->Update(*state_);
  Frame();
  EXPECT_LT(r->GetViewProps()->GetNumberOfItems(), props) << "none selected: none shown";
}

// While the camera moves every frame, a new result still reaches the charts: the view out of
// date for the longest renders first, so the camera waits for them (three frames), then moves.
TEST_F(GuiViewsTest, ChartsAreNotStarvedByACameraDrag) {
  FramesUntilSettled();
  const std::unique_ptr<AppState> other = PaperWindowState();
  const PixelRect v = Layout().view3d;
  views_->MouseDown(0, v.x + 150, v.y + 160, false, false);
  views_->Update(*other);
  std::vector<std::string> frames;
  for (int i = 1; i <= 6; ++i) {
    views_->MouseMove(v.x + 150 + 10 * i, v.y + 160);
    frames.push_back(Frame());
  }
  views_->MouseUp(0, v.x + 210, v.y + 160);
  // The rebuild's frame, the first draft, then the views out of date since that frame, then
  // the camera again.
  EXPECT_EQ(frames,
            (std::vector<std::string>{"blit", "draft", "delta_d", "ratio", "profile", "draft"}));
}

// Interaction held (a slider): changes draw drafts with every prop; the final image waits for
// the end of the interaction and for the still delay.
TEST_F(GuiViewsTest, FinalImageWaitsForTheInteractionAndTheStillDelay) {
  FramesUntilSettled();
  views_->SetInteractive(true);
  views_->renderer3d()->GetActiveCamera()->Azimuth(10);
  EXPECT_EQ(Frame(), "draft");
  EXPECT_EQ(Frame(), "blit");
  EXPECT_FALSE(views_->final_image());
  views_->SetInteractive(false);
  views_->SetStillDelay(3600.0);
  EXPECT_EQ(Frame(), "blit") << "still delay not over";
  views_->SetStillDelay(0.0);
  EXPECT_EQ(Frame(), "final");
}

// Project() (hover, glyph picking) gives the same window pixel whether the 3D window is at
// full or at draft resolution.
TEST_F(GuiViewsTest, ProjectionAgreesWithTheDraftAndTheFinalImage) {
  FramesUntilSettled();
  const CalibrationResult* r = state_->last_good();
  ASSERT_NE(r, nullptr);
  float fx = 0, fy = 0;
  ASSERT_TRUE(views_->Project(r->solution.sphere_center, &fx, &fy));
  const PixelRect v = Layout().view3d;
  views_->MouseDown(2, v.x + 10, v.y + 10, false, false);  // A middle press: no motion yet.
  views_->renderer3d()->GetActiveCamera()->Modified();     // The same view, drawn again.
  EXPECT_EQ(Frame(), "draft");
  EXPECT_EQ(views_->reduction(), GuiViews::kDraftReduction);
  float dx = 0, dy = 0;
  ASSERT_TRUE(views_->Project(r->solution.sphere_center, &dx, &dy));
  EXPECT_NEAR(dx, fx, 1.5);
  EXPECT_NEAR(dy, fy, 1.5);
  views_->MouseUp(2, v.x + 10, v.y + 10);
  EXPECT_TRUE(v.Contains(fx, fy));
}

// Issue 19 #4: a result that moves the sphere (here by 3.5 R) is framed again, below the
// header: by default as R frames it; a camera the operator turned keeps its direction, follows
// the sphere and is framed again along it when the sphere left the view.
TEST_F(GuiViewsTest, TheViewFramesTheSphereAgainWhenTheResultMoves) {
  views_->SetHeaderHeight(60);
  FramesUntilSettled();
  ASSERT_TRUE(views_->SphereInView());
  const float diameter = SphereDiameterPx(*state_);
  const double R = state_->last_good()->solution.sphere_radius;
  const std::unique_ptr<AppState> moved = MovedState(Eigen::Vector3d(3.0 * R, -1.5 * R, R));
  ASSERT_NE(moved->last_good(), nullptr) << moved->solve_error();
  ASSERT_GT(
      (moved->last_good()->solution.sphere_center - state_->last_good()->solution.sphere_center)
          .norm(),
      3.0 * R);
  views_->Update(*moved);
  FramesUntilSettled();
  EXPECT_EQ(views_->framing(), GuiViews::Framing::kWhole);
  EXPECT_TRUE(views_->SphereInView()) << "framed again";
  EXPECT_NEAR(SphereDiameterPx(*moved), diameter, 0.05 * diameter) << "at the same size";
  // Nothing the view frames is under the header.
  const PixelRect v = Layout().view3d;
  for (const Eigen::Vector3d& p : views_->scene()->focus_points) {
    float x, y;
    ASSERT_TRUE(views_->Project(p, &x, &y));
    EXPECT_GE(y, v.y + 60) << "under the header";
    EXPECT_TRUE(v.Contains(x, y));
  }
  // The operator turns the camera; the result moves back: the camera follows the sphere.
  views_->MouseDown(0, v.x + 150, v.y + 160, false, false);
  views_->MouseMove(v.x + 190, v.y + 170);
  views_->MouseUp(0, v.x + 190, v.y + 170);
  EXPECT_EQ(views_->framing(), GuiViews::Framing::kOperator);
  double dop[3];
  views_->renderer3d()->GetActiveCamera()->GetDirectionOfProjection(dop);
  views_->Update(*state_);
  FramesUntilSettled();
  EXPECT_TRUE(views_->SphereInView());
  double after[3];
  views_->renderer3d()->GetActiveCamera()->GetDirectionOfProjection(after);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(after[k], dop[k], 1e-9) << "its direction kept";
  // Turned away from the sphere, then a move: framed again along the operator's direction.
  views_->MouseWheel(12, v.x + 20, v.y + 300);
  views_->renderer3d()->GetActiveCamera()->SetFocalPoint(0, 0, 0);
  views_->renderer3d()->GetActiveCamera()->GetDirectionOfProjection(dop);
  views_->Update(*moved);
  FramesUntilSettled();
  EXPECT_TRUE(views_->SphereInView());
  views_->renderer3d()->GetActiveCamera()->GetDirectionOfProjection(after);
  EXPECT_GT(
      Eigen::Vector3d(after[0], after[1], after[2]).dot(Eigen::Vector3d(dop[0], dop[1], dop[2])),
      0.9);
}

// Issue 19 #5: with a sensor whose ranges the views' model does not hold, the default camera
// frames the sphere and the arcs (not fan fragments far away): the sphere is as large in the
// view as with the model's own sensor, and every patch is near the sphere.
TEST_F(GuiViewsTest, TheDefaultCameraFramesTheSphereAndTheArcsOfAnySensor) {
  FramesUntilSettled();
  const float diameter = SphereDiameterPx(*state_);
  EXPECT_GT(diameter, 0.4f * Layout().view3d.h);
  const std::unique_ptr<AppState> other = OtherSensorState();
  ASSERT_NE(other->last_good(), nullptr) << other->solve_error();
  GuiViews fresh(window_->render_window());
  fresh.SetLayout(Layout());
  fresh.Update(*other);
  views_.reset();
  ASSERT_NE(fresh.scene(), nullptr);
  const Scene& scene = *fresh.scene();
  const double R = scene.sphere_radius_mm;
  for (const SampleProps& s : scene.samples) {
    EXPECT_FALSE(s.fan_fits) << s.id;
    for (const Eigen::Vector3d& p : s.outline) {
      EXPECT_LT((p - scene.sphere_center).norm(), 1.6 * R) << s.id << ": a patch far away";
    }
  }
  EXPECT_TRUE(fresh.SphereInView());
  double up[3];
  fresh.renderer3d()->GetActiveCamera()->GetViewUp(up);
  const Eigen::Vector3d u(up[0], up[1], up[2]);
  float x0, y0, x1, y1;
  ASSERT_TRUE(fresh.Project(scene.sphere_center + R * u, &x0, &y0));
  ASSERT_TRUE(fresh.Project(scene.sphere_center - R * u, &x1, &y1));
  EXPECT_GT(std::hypot(x1 - x0, y1 - y0), 0.9f * diameter) << "not zoomed out";
}

// Issue 19 #4: the selected arc stands out: along it the image changes strongly when it is
// selected (its white halo), along the other arcs apart from it it does not.
TEST_F(GuiViewsTest, TheSelectedArcIsHighlighted) {
  // A short arc (r/R 0.31), framed as N frames it: the arcs near it drawn apart.
  state_->selected = state_->IndexOf("y01");
  views_->Update(*state_);
  views_->FrameSample(*state_, state_->selected);
  FramesUntilSettled();
  ASSERT_NE(views_->selection(), nullptr);
  ASSERT_EQ(Frame(true), "delta_d+ratio+profile+final");
  const PixelRect v = Layout().view3d;
  const std::vector<unsigned char> selected = Pixels(v);
  const int chosen = state_->selected;
  state_->selected = -1;  // The same camera, nothing selected.
  views_->Update(*state_);
  ASSERT_EQ(Frame(true), "delta_d+ratio+profile+final");
  const std::vector<unsigned char> unselected = Pixels(v);
  const int w = static_cast<int>(v.w), h = static_cast<int>(v.h);
  // The share of an arc's points with a pixel within 3 pixels that changed by more than 60
  // levels in a channel.
  auto changed = [&](const std::vector<Eigen::Vector3d>& arc) {
    int points = 0, hits = 0;
    for (const Eigen::Vector3d& p : arc) {
      float x, y;
      if (!views_->Project(p, &x, &y) || !v.Contains(x, y)) continue;
      ++points;
      bool found = false;
      for (int dy = -3; dy <= 3 && !found; ++dy) {
        for (int dx = -3; dx <= 3 && !found; ++dx) {
          const int px = static_cast<int>(x - v.x) + dx,
                    row = h - 1 - (static_cast<int>(y - v.y) + dy);
          if (px < 0 || px >= w || row < 0 || row >= h) continue;
          const size_t i = 3 * (static_cast<size_t>(row) * w + px);
          for (int k = 0; k < 3; ++k)
            found = found || std::abs(selected[i + k] - unselected[i + k]) > 60;
        }
      }
      hits += found;
    }
    return points > 0 ? static_cast<double>(hits) / points : 0.0;
  };
  const Scene& scene = *views_->scene();
  EXPECT_GT(changed(scene.samples[chosen].arc_polyline), 0.8) << "the selected arc";
  // Other arcs that pass within 8 pixels of it may touch its halo.
  std::vector<Eigen::Vector2f> selected_px;
  for (const Eigen::Vector3d& p : scene.samples[chosen].arc_polyline) {
    float x, y;
    if (views_->Project(p, &x, &y)) selected_px.emplace_back(x, y);
  }
  auto near_selected = [&](const std::vector<Eigen::Vector3d>& arc) {
    for (const Eigen::Vector3d& p : arc) {
      float x, y;
      if (!views_->Project(p, &x, &y)) continue;
      for (const Eigen::Vector2f& q : selected_px) {
        if ((q - Eigen::Vector2f(x, y)).norm() < 8.0f) return true;
      }
    }
    return false;
  };
  int others = 0, apart = 0;
  for (const SampleProps& s : scene.samples) {
    if (s.index == chosen || !s.has_arc || near_selected(s.arc_polyline)) continue;
    ++apart;
    others += changed(s.arc_polyline) > 0.5;
  }
  EXPECT_GT(apart, 8) << "arcs apart from the selected one";
  EXPECT_EQ(others, 0) << "other arcs are drawn as they were";
}

// Issue 19 #4: L looks along the selected laser plane with the camera in it: the plane is a
// line on screen, not a quad.
TEST_F(GuiViewsTest, AlongThePlaneThePlaneIsALine) {
  state_->selected = state_->IndexOf("z03");
  views_->Update(*state_);
  views_->LookAlongLaserPlane(*state_);
  FramesUntilSettled();
  ASSERT_NE(views_->selection(), nullptr);
  const std::vector<Eigen::Vector3d>& outline = views_->selection()->samples[0].outline;
  std::vector<Eigen::Vector2d> px;
  for (const Eigen::Vector3d& p : outline) {
    float x, y;
    if (views_->Project(p, &x, &y)) px.emplace_back(x, y);
  }
  ASSERT_GT(px.size(), 10u);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : px) mean += p;
  mean /= static_cast<double>(px.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : px) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov / static_cast<double>(px.size()));
  EXPECT_LT(std::sqrt(std::max(0.0, eig.eigenvalues()[0])), 0.5) << "pixels across the plane";
  EXPECT_GT(std::sqrt(eig.eigenvalues()[1]), 20.0) << "along it";
}

}  // namespace
}  // namespace spherecal
