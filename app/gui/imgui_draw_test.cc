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
  for (const IntBox& b : app_->damage()) area += b.area();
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

// Without a session (the open panel), retained frames too redraw only what changed: nothing
// when nothing did, so the window waits for input instead of drawing.
TEST_F(ImGuiDrawTest, RetainedOpenPanelRedrawsOnlyWhatChanged) {
  app_->set_retained_frame(true);
  Frames(3);
  Frames(1);
  EXPECT_TRUE(app_->damage().empty()) << "nothing changed";
  // Hover the open panel's Open button: it lights up; the retained image equals a whole one.
  ASSERT_EQ(app_->layout().rects().count("session.open"), 1u);
  const PixelRect open = app_->layout().rects().at("session.open");
  const float mx = open.x + 0.5f * open.w, my = open.y + 0.5f * open.h;
  const std::vector<unsigned char> before = Frames(1);
  const std::vector<unsigned char> retained = Frames(2, mx, my);
  EXPECT_GT(Differ(retained, before), 100u) << "the button lights up";
  app_->set_retained_frame(false);
  const std::vector<unsigned char> whole = Frames(1, mx, my);
  EXPECT_EQ(Differ(retained, whole), 0u);
  app_->set_retained_frame(true);
  Frames(2);  // Whole (invalidated), then retained.
  Frames(1, mx, my);
  long area = 0;
  for (const IntBox& b : app_->damage()) area += b.area();
  EXPECT_LT(area, long{kWidth} * kHeight / 4) << "a hover redraws a small part";
  EXPECT_EQ(Differ(Frames(1, mx, my), whole), 0u);
  // A session opened in the retained window: all of it is drawn anew.
  ASSERT_TRUE(app_->Open(std::string(SPHERECAL_SOURCE_DIR) + "/resources/sample-session"));
  app_->state()->WaitForSolve();
  const std::vector<unsigned char> opened = Frames(8);
  app_->set_retained_frame(false);
  EXPECT_EQ(Differ(opened, Frames(1)), 0u);
}

// The status bar's frame time leaves out a session's first frames (shader compiles, first
// renders: hundreds of ms each), which would otherwise show until the next interaction.
TEST_F(ImGuiDrawTest, FrameTimeLeavesOutTheSessionsStart) {
  ASSERT_TRUE(app_->Open(std::string(SPHERECAL_SOURCE_DIR) + "/resources/sample-session"));
  app_->state()->WaitForSolve();
  Frames(1);
  app_->ReportFrameTime(400.0);  // A start-up frame.
  Frames(10);                    // The views settle.
  ASSERT_TRUE(app_->views().settled());
  app_->ReportFrameTime(400.0);  // The frame that finds them settled, still start-up.
  Frames(1);
  EXPECT_EQ(app_->layout().values().at("perf.frame_ms"), "0.00");
  app_->ReportFrameTime(20.0);
  app_->ReportFrameTime(30.0);
  Frames(1);
  EXPECT_EQ(app_->layout().values().at("perf.frame_ms"), "21.00");  // 0.9 * 20 + 0.1 * 30.
}

TEST_F(ImGuiDrawTest, ClearedOpenPanelEqualsImGuisBackground) {
  const std::vector<unsigned char> cleared = Frames(4);  // No session: the open panel.
  app_->set_clear_panels(false);
  const std::vector<unsigned char> drawn = Frames(2);
  EXPECT_EQ(Differ(cleared, drawn), 0u);
  EXPECT_TRUE(Is(cleared, kWidth / 2, kHeight / 4 + 200, kPanelBackground));
  EXPECT_TRUE(Is(cleared, 5, kHeight / 2, kPageBackground));
}

// Hand-made draw lists for ImGuiDamage: axis-aligned quads (two triangles each) on a 200x100
// display, one command per clip rectangle. Damage boxes are computed by hand: a quad at
// [x0, x1) x [y0, y1) can draw the pixels [x0 - 1, x1 + 1) x [y0 - 1, y1 + 1).
struct Quad {
  float x0, y0, x1, y1;
  ImU32 color = 0xffffffffu;
};
void Fill(ImDrawList* l, const std::vector<std::vector<Quad>>& commands,
          const std::vector<ImVec4>& clips) {
  l->CmdBuffer.clear();
  l->VtxBuffer.clear();
  l->IdxBuffer.clear();
  for (size_t c = 0; c < commands.size(); ++c) {
    ImDrawCmd cmd;
    cmd.ClipRect = clips[c];
    cmd.IdxOffset = static_cast<unsigned>(l->IdxBuffer.Size);
    for (const Quad& q : commands[c]) {
      const auto base = static_cast<ImDrawIdx>(l->VtxBuffer.Size);
      for (const ImVec2 p :
           {ImVec2(q.x0, q.y0), ImVec2(q.x1, q.y0), ImVec2(q.x1, q.y1), ImVec2(q.x0, q.y1)}) {
        ImDrawVert v;
        v.pos = p;
        v.uv = ImVec2(0, 0);
        v.col = q.color;
        l->VtxBuffer.push_back(v);
      }
      for (const int k : {0, 1, 2, 0, 2, 3})
        l->IdxBuffer.push_back(static_cast<ImDrawIdx>(base + k));
    }
    cmd.ElemCount = static_cast<unsigned>(l->IdxBuffer.Size) - cmd.IdxOffset;
    l->CmdBuffer.push_back(cmd);
  }
}
ImDrawData Data(ImDrawList** lists, int n) {
  ImDrawData d;
  d.Valid = true;
  d.CmdLists = lists;
  d.CmdListsCount = n;
  d.DisplayPos = ImVec2(0, 0);
  d.DisplaySize = ImVec2(200, 100);
  d.FramebufferScale = ImVec2(1, 1);
  return d;
}
bool Covers(const std::vector<IntBox>& boxes, const IntBox& b) {
  for (const IntBox& x : boxes) {
    if (x.Intersect(b) == b) return true;
  }
  return false;
}
long Area(const std::vector<IntBox>& boxes) {
  long a = 0;
  for (const IntBox& b : boxes) a += b.area();
  return a;
}

TEST(ImGuiDamageTest, OnlyTheTrianglesThatChanged) {
  ImDrawList list(nullptr), other(nullptr);
  ImDrawList* lists[] = {&list, &other};
  const ImVec4 all(0, 0, 200, 100);
  // A "table column" of three cells, and a second list elsewhere.
  std::vector<Quad> cells = {{10, 10, 30, 20}, {10, 30, 30, 40}, {10, 50, 30, 60}};
  Fill(&list, {cells}, {all});
  Fill(&other, {{{150, 10, 190, 90}}}, {all});
  ImGuiDamage damage;
  std::vector<IntBox> boxes = damage.Update(Data(lists, 2));
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0], (IntBox{0, 0, 200, 100})) << "the first frame is drawn whole";
  EXPECT_TRUE(damage.Update(Data(lists, 2)).empty()) << "nothing changed";
  EXPECT_EQ(damage.box(0), (IntBox{9, 9, 31, 61}));

  // One cell's colour: that cell only.
  cells[1].color = 0xff0000ffu;
  Fill(&list, {cells}, {all});
  boxes = damage.Update(Data(lists, 2));
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0], (IntBox{9, 29, 31, 41}));

  // A cell moved: where it was and where it is.
  cells[2] = {40, 50, 60, 60};
  Fill(&list, {cells}, {all});
  boxes = damage.Update(Data(lists, 2));
  EXPECT_TRUE(Covers(boxes, {9, 49, 31, 61}) && Covers(boxes, {39, 49, 61, 61}));
  EXPECT_LE(Area(boxes), long{2 * 22 * 12} + kDamageBoxSlack);

  // A cell added at the start: the others are drawn as before, after it.
  std::vector<Quad> more = cells;
  more.insert(more.begin(), Quad{10, 80, 20, 90});
  Fill(&list, {more}, {all});
  boxes = damage.Update(Data(lists, 2));
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0], (IntBox{9, 79, 21, 91}));

  // The same triangles under another scissor: what either scissor let them draw.
  Fill(&list, {more}, {ImVec4(0, 0, 200, 35)});
  boxes = damage.Update(Data(lists, 2));
  EXPECT_TRUE(Covers(boxes, {9, 29, 31, 41}) && Covers(boxes, {9, 79, 21, 91}));
  EXPECT_FALSE(Covers(boxes, {150, 10, 190, 90})) << "the other list is unchanged";

  // A list gone: all it drew.
  boxes = damage.Update(Data(lists, 1));
  EXPECT_TRUE(Covers(boxes, {149, 9, 191, 91}));
}

TEST(ImGuiDamageTest, MergeNearbyBoxesKeepsFarBoxesApart) {
  // Two cells a row apart (the gap costs less than a box) and one far away.
  std::vector<IntBox> boxes = {{10, 10, 80, 25}, {10, 27, 80, 42}, {500, 400, 520, 410}};
  MergeNearbyBoxes(&boxes, 4000);
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_EQ(boxes[0], (IntBox{10, 10, 80, 42}));
  EXPECT_EQ(boxes[1], (IntBox{500, 400, 520, 410}));
  // Without slack: boxes whose union covers nothing more merge, others do not; empty ones go.
  boxes = {{0, 0, 10, 10}, {0, 5, 10, 15}, {3, 3, 3, 9}, {20, 20, 30, 30}, {25, 25, 35, 35}};
  MergeNearbyBoxes(&boxes, 0);
  ASSERT_EQ(boxes.size(), 3u);
  EXPECT_EQ(boxes[0], (IntBox{0, 0, 10, 15}));
  EXPECT_EQ(boxes[1], (IntBox{20, 20, 30, 30}));
  // With it, the union of the last two (225 pixels) is 50 more than they cover.
  MergeNearbyBoxes(&boxes, 50);
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_EQ(boxes[1], (IntBox{20, 20, 35, 35}));
  // Too many scattered boxes: one, their union.
  boxes.clear();
  for (int i = 0; i <= static_cast<int>(kMaxDamageBoxes); ++i) {
    boxes.push_back({100 * i, 7 * i, 100 * i + 2, 7 * i + 2});
  }
  MergeNearbyBoxes(&boxes, 0);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0], (IntBox{0, 0, 100 * static_cast<int>(kMaxDamageBoxes) + 2,
                              7 * static_cast<int>(kMaxDamageBoxes) + 2}));
}

}  // namespace
}  // namespace spherecal
