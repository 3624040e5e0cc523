// Issue 19 #10: no text the window draws with ImGui is cut off, at 1600x1000 and 1920x1080, on
// the sample session and on hard states (a failed solve, a long announcement of a result jump,
// the r/R window applied with operator rejections, a selected sample, the help overlay, the
// samples table scrolled to its reason column).
//
// How: every text ImGui draws reaches ImDrawList::AddText (the panels' widgets through
// ImGui::RenderText*, the overlays directly) or, cut with "...", ImGui::RenderTextEllipsis (table
// headers). Debian's libimgui.a is linked statically, and imgui.o, imgui_widgets.o and
// imgui_tables.o call those functions across object files, so the linker's --wrap (set for
// this test binary in app/CMakeLists.txt) routes each call through the probes below, which
// record the text, the box its lines fill (the font's advances and line height) and the
// rectangle it is clipped to (the draw list's, with the widget's own fine clip). A text is cut
// when its box leaves that rectangle by more than a pixel, unless the rectangle's edge there is
// a scrolling window's view and the window scrolls that way (a table the operator scrolls
// sideways, a panel's rows below its bottom). The overlays over the views (ImGui's background
// list, clipped only to the display) are checked against the view they are drawn in, and must
// not overlap one another.
#include <gtest/gtest.h>
#include <unistd.h>

#include <GL/gl.h>

#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <imgui_internal.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "app/gui/app_state.h"
#include "app/gui/gui_frame.h"
#include "app/offscreen_window.h"
#include "core/session_io.h"
#include "core/simulator.h"

namespace spherecal {
namespace {

// One text drawn by ImGui.
struct DrawnText {
  std::string text;
  ImRect box;              // Where its lines fall, display pixels (origin top left).
  ImRect clip;             // What ImGui clips it to.
  std::string where;       // "window 'Samples', column 'reason'", "overlay (background)".
  bool overlay = false;    // On the background draw list (the views' captions and labels).
  bool ellipsis = false;   // Cut by ImGui with "..." (RenderTextEllipsis): box is its full text.
  ImRect view;             // The scrolling window's view (its inner clip rectangle).
  bool in_column = false;  // In a table's cell: its column spans [column_min_x, column_max_x].
  float column_min_x = 0, column_max_x = 0;
  bool scroll_x_left = false, scroll_x_right = false;  // The window scrolls that way.
  bool scroll_y_up = false, scroll_y_down = false;
};

// The texts of the frames drawn while a TextProbe exists (one at a time; the linker's wraps
// have no other way to reach the test).
std::vector<DrawnText>* g_drawn = nullptr;
int g_in_ellipsis = 0;  // Inside RenderTextEllipsis: its own AddText is its cut text.

class TextProbe {
 public:
  TextProbe() { g_drawn = &texts_; }
  ~TextProbe() { g_drawn = nullptr; }
  void Clear() { texts_.clear(); }
  const std::vector<DrawnText>& texts() const { return texts_; }

 private:
  std::vector<DrawnText> texts_;
};

std::string Describe(const ImRect& r) {
  char b[96];
  std::snprintf(b, sizeof b, "[%.0f, %.0f]-[%.0f, %.0f]", r.Min.x, r.Min.y, r.Max.x, r.Max.y);
  return b;
}

// Where a text drawn into `dl` now is, and how its window scrolls.
void Locate(ImDrawList* dl, DrawnText* t) {
  ImGuiContext& g = *GImGui;
  if (dl == ImGui::GetBackgroundDrawList()) {
    t->where = "overlay (background draw list)";
    t->overlay = true;
    return;
  }
  if (dl == ImGui::GetForegroundDrawList()) {
    t->where = "overlay (foreground draw list)";
    t->overlay = true;
    return;
  }
  ImGuiWindow* w = g.CurrentWindow;
  while (w != nullptr && w->DrawList != dl) w = w->ParentWindow;
  if (w == nullptr) {
    t->where = "a draw list of no current window";
    return;
  }
  t->where = std::string("window '") + w->Name + "'";
  if (ImGuiTable* table = g.CurrentTable;
      table != nullptr && table->InnerWindow == w && table->CurrentColumn >= 0) {
    const char* name = ImGui::TableGetColumnName(table, table->CurrentColumn);
    t->where += std::string(", table column ") + std::to_string(table->CurrentColumn) + " '" +
                (name != nullptr ? name : "") + "'";
    t->in_column = true;
    t->column_min_x = table->Columns[table->CurrentColumn].MinX;
    t->column_max_x = table->Columns[table->CurrentColumn].MaxX;
  }
  t->view = w->InnerClipRect;
  t->scroll_x_left = w->ScrollbarX && w->Scroll.x > 0.5f;
  t->scroll_x_right = w->ScrollbarX && w->Scroll.x < w->ScrollMax.x - 0.5f;
  t->scroll_y_up = w->ScrollbarY && w->Scroll.y > 0.5f;
  t->scroll_y_down = w->ScrollbarY && w->Scroll.y < w->ScrollMax.y - 0.5f;
}

void Record(ImDrawList* dl, const ImFont* font, float size, const ImVec2& pos, ImU32 col,
            const char* begin, const char* end, float wrap_width, const ImVec4* fine_clip) {
  if (g_drawn == nullptr || g_in_ellipsis > 0 || begin == nullptr) return;
  if (end == nullptr) end = begin + std::strlen(begin);
  if (begin == end || (col & IM_COL32_A_MASK) == 0) return;
  if (font == nullptr) font = dl->_Data->Font;
  if (size == 0.0f) size = dl->_Data->FontSize;
  DrawnText t;
  t.text.assign(begin, end);
  const ImVec2 s = font->CalcTextSizeA(size, FLT_MAX, wrap_width, begin, end);
  // ImFont::RenderText draws from the floored position.
  const ImVec2 p(std::floor(pos.x), std::floor(pos.y));
  t.box = ImRect(p, ImVec2(p.x + s.x, p.y + s.y));
  const ImVec4 c = dl->_CmdHeader.ClipRect;
  t.clip = ImRect(c.x, c.y, c.z, c.w);
  if (fine_clip != nullptr) {
    t.clip.ClipWith(ImRect(fine_clip->x, fine_clip->y, fine_clip->z, fine_clip->w));
  }
  Locate(dl, &t);
  g_drawn->push_back(std::move(t));
}

}  // namespace
}  // namespace spherecal

// The linker's wraps (--wrap=SYMBOL in app/CMakeLists.txt): each records, then calls ImGui's.
// Member functions take `this` first (Itanium C++ ABI).
extern "C" {
void __real__ZN10ImDrawList7AddTextEPK6ImFontfRK6ImVec2jPKcS7_fPK6ImVec4(ImDrawList*, const ImFont*,
                                                                         float, const ImVec2&,
                                                                         ImU32, const char*,
                                                                         const char*, float,
                                                                         const ImVec4*);
void __wrap__ZN10ImDrawList7AddTextEPK6ImFontfRK6ImVec2jPKcS7_fPK6ImVec4(
    ImDrawList* self, const ImFont* font, float size, const ImVec2& pos, ImU32 col,
    const char* begin, const char* end, float wrap_width, const ImVec4* fine_clip) {
  spherecal::Record(self, font, size, pos, col, begin, end, wrap_width, fine_clip);
  __real__ZN10ImDrawList7AddTextEPK6ImFontfRK6ImVec2jPKcS7_fPK6ImVec4(
      self, font, size, pos, col, begin, end, wrap_width, fine_clip);
}
void __real__ZN10ImDrawList7AddTextERK6ImVec2jPKcS4_(ImDrawList*, const ImVec2&, ImU32, const char*,
                                                     const char*);
void __wrap__ZN10ImDrawList7AddTextERK6ImVec2jPKcS4_(ImDrawList* self, const ImVec2& pos, ImU32 col,
                                                     const char* begin, const char* end) {
  spherecal::Record(self, nullptr, 0.0f, pos, col, begin, end, 0.0f, nullptr);
  __real__ZN10ImDrawList7AddTextERK6ImVec2jPKcS4_(self, pos, col, begin, end);
}
void __real__ZN5ImGui18RenderTextEllipsisEP10ImDrawListRK6ImVec2S4_ffPKcS6_PS3_(
    ImDrawList*, const ImVec2&, const ImVec2&, float, float, const char*, const char*,
    const ImVec2*);
void __wrap__ZN5ImGui18RenderTextEllipsisEP10ImDrawListRK6ImVec2S4_ffPKcS6_PS3_(
    ImDrawList* dl, const ImVec2& pos_min, const ImVec2& pos_max, float clip_max_x,
    float ellipsis_max_x, const char* text, const char* text_end, const ImVec2* known_size) {
  using spherecal::g_drawn;
  if (g_drawn != nullptr && text != nullptr) {
    const char* end = text_end != nullptr ? text_end : ImGui::FindRenderedTextEnd(text);
    const ImVec2 s = known_size != nullptr ? *known_size : ImGui::CalcTextSize(text, end);
    if (s.x > pos_max.x - pos_min.x) {  // ImGui cuts it and draws "...".
      spherecal::DrawnText t;
      t.text.assign(text, end);
      t.box = ImRect(pos_min, ImVec2(pos_min.x + s.x, pos_min.y + s.y));
      t.clip = ImRect(pos_min, ImVec2(std::min(pos_max.x, clip_max_x), pos_max.y));
      t.ellipsis = true;
      spherecal::Locate(dl, &t);
      g_drawn->push_back(std::move(t));
    }
  }
  ++spherecal::g_in_ellipsis;
  __real__ZN5ImGui18RenderTextEllipsisEP10ImDrawListRK6ImVec2S4_ffPKcS6_PS3_(
      dl, pos_min, pos_max, clip_max_x, ellipsis_max_x, text, text_end, known_size);
  --spherecal::g_in_ellipsis;
}
}

namespace spherecal {
namespace {
namespace fs = std::filesystem;

constexpr float kTolerancePx = 1.0f;

// What of `t` is cut, in words ("" when nothing is): the sides it leaves its clip rectangle by.
std::string Cut(const DrawnText& t) {
  if (t.ellipsis) return "cut with \"...\" to " + Describe(t.clip);
  std::string cut;
  auto side = [&](float by, bool scrolls, const char* name) {
    if (by <= kTolerancePx || scrolls) return;
    cut += (cut.empty() ? "" : ", ") + std::to_string(static_cast<int>(std::ceil(by))) +
           " px cut on the " + name;
  };
  // An edge of a scrolling window's view that the window scrolls past: in a table, a text that
  // fits its column, the column's edge out of view (under the frozen columns or past the
  // view's end); elsewhere the view's own edge.
  const bool at_left = t.in_column ? t.box.Min.x >= t.column_min_x - kTolerancePx &&
                                         t.column_min_x < t.clip.Min.x - 0.5f
                                   : t.clip.Min.x <= t.view.Min.x + 0.5f;
  const bool at_right = t.in_column ? t.box.Max.x <= t.column_max_x + kTolerancePx &&
                                          t.column_max_x > t.clip.Max.x + 0.5f
                                    : t.clip.Max.x >= t.view.Max.x - 0.5f;
  side(t.clip.Min.x - t.box.Min.x, at_left && t.scroll_x_left, "left");
  side(t.box.Max.x - t.clip.Max.x, at_right && t.scroll_x_right, "right");
  side(t.clip.Min.y - t.box.Min.y, t.scroll_y_up, "top");
  side(t.box.Max.y - t.clip.Max.y, t.scroll_y_down, "bottom");
  return cut;
}

// Every text of the frame that is cut, or an overlay that leaves its view or overlaps another,
// one line each, naming the text and where it is.
std::vector<std::string> Problems(const std::vector<DrawnText>& texts,
                                  const std::map<std::string, PixelRect>& rects,
                                  const ImVec2& display) {
  std::vector<std::string> out;
  std::vector<std::pair<ImRect, const DrawnText*>> overlays;
  for (const DrawnText& t0 : texts) {
    DrawnText t = t0;
    std::string in = t.where;
    if (t.overlay) {
      // Over the view it starts in (the views tile the middle of the window), else the display.
      ImRect bound(ImVec2(0, 0), display);
      for (const char* v : {"view.3d", "view.profile", "view.delta_d", "view.ratio"}) {
        const auto it = rects.find(v);
        if (it == rects.end()) continue;
        const PixelRect& r = it->second;
        if (r.Contains(t.box.Min.x + 1, t.box.Min.y + 1)) {
          bound = ImRect(r.x, r.y, r.x + r.w, r.y + r.h);
          in += std::string(" over ") + v;
        }
      }
      t.clip.ClipWith(bound);
      overlays.push_back({t.box, &t0});
    }
    const std::string cut = Cut(t);
    if (!cut.empty()) {
      out.push_back("\"" + t.text + "\" in " + in + ": " + cut + " (text " + Describe(t.box) +
                    ", clip " + Describe(t.clip) + ")");
    }
  }
  for (size_t i = 0; i < overlays.size(); ++i) {
    for (size_t j = i + 1; j < overlays.size(); ++j) {
      const ImRect& a = overlays[i].first;
      const ImRect& b = overlays[j].first;
      const float dx = std::min(a.Max.x, b.Max.x) - std::max(a.Min.x, b.Min.x);
      const float dy = std::min(a.Max.y, b.Max.y) - std::max(a.Min.y, b.Min.y);
      if (dx > kTolerancePx && dy > kTolerancePx) {
        out.push_back("overlays overlap: \"" + overlays[i].second->text + "\" " + Describe(a) +
                      " and \"" + overlays[j].second->text + "\" " + Describe(b));
      }
    }
  }
  return out;
}

std::string Lines(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& l : v) s += "  " + l + "\n";
  return s;
}

// The states the window is checked in.
enum class Hard {
  kSample,         // The sample session as it opens.
  kSelected,       // ... with a sample selected (its profile, the Review panel's details).
  kFailedSolve,    // The paper method with a window that leaves no group.
  kJump,           // One group's sides forced wrong: the hand-eye jumps (a long announcement).
  kWindowApplied,  // The paper's r/R window and two operator rejections, one sample selected.
  kSidesChanged,   // A bumped sensor: forcing one group's sides makes the search flip others.
  kHelp,           // The F1 help overlay.
  kReasons,        // kJump with the samples table scrolled right to its reason column.
};

struct ClipCase {
  int width, height;
  Hard state;
};

std::string CaseName(const ::testing::TestParamInfo<ClipCase>& info) {
  static const char* const kNames[] = {"Sample",        "Selected",     "FailedSolve", "Jump",
                                       "WindowApplied", "SidesChanged", "Help",        "Reasons"};
  return std::string(kNames[static_cast<int>(info.param.state)]) + "At" +
         std::to_string(info.param.width) + "x" + std::to_string(info.param.height);
}

class GuiClipTest : public ::testing::TestWithParam<ClipCase> {
 protected:
  void SetUp() override {
    width_ = GetParam().width;
    height_ = GetParam().height;
    std::string error;
    window_ = OffscreenWindow::Create(width_, height_, &error);
    if (!window_) GTEST_SKIP() << "no EGL: " << error;
    dir_ = fs::temp_directory_path() /
           ("spherecal_gui_clip_" + std::to_string(getpid()) + "_" + std::to_string(width_) + "_" +
            std::to_string(static_cast<int>(GetParam().state)));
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
  AppState& state() { return *app_->state(); }
  void Frames(int n) {
    for (int i = 0; i < n; ++i) {
      probe_.Clear();
      NewHeadlessImGuiFrame(width_, height_);
      app_->Frame(width_, height_);
      ImGui::Render();
      ASSERT_TRUE(window_->MakeCurrentAndBind());
      app_->RenderVtk();
      app_->DrawImGui();
    }
  }
  void CommitAndShow(const Decisions& d) {
    state().Commit(d);
    state().WaitForSolve();
    Frames(4);
  }
  // The window in state `hard`, its views settled.
  void Reach(Hard hard) {
    std::string folder = std::string(SPHERECAL_SOURCE_DIR) + "/resources/sample-session";
    if (hard == Hard::kSidesChanged) {
      SimulatorOptions sim;
      sim.seed = 3;
      sim.bump_mm = 1.0;
      WriteSession(Simulate(sim).session, dir_ / "session", false);
      folder = (dir_ / "session").string();
    }
    ASSERT_TRUE(app_->Open(folder));
    state().WaitForSolve();
    Frames(4);
    Decisions d = state().decisions();
    switch (hard) {
      case Hard::kSample:
        break;
      case Hard::kSelected:
        app_->Select(14);
        break;
      case Hard::kFailedSolve:
        d.method = Method::kPaper;
        d.window = std::array<double, 2>{0.30, 0.305};
        CommitAndShow(d);
        ASSERT_TRUE(state().failed()) << "the window leaves no group";
        break;
      case Hard::kJump:
      case Hard::kReasons:
      case Hard::kSidesChanged: {
        const CalibrationResult& r = *state().result();
        for (const SampleResult& s : r.samples) {
          if (s.group == r.samples[0].group && s.side != 0) d.side_overrides[s.id] = -s.side;
        }
        CommitAndShow(d);
        ASSERT_TRUE(state().last_change().announce()) << "announced";
        if (hard == Hard::kSidesChanged) {
          ASSERT_FALSE(state().last_change().sides.empty()) << "the search flipped sides";
        }
        app_->Select(3);
        break;
      }
      case Hard::kWindowApplied:
        d.window = std::array<double, 2>{0.6, 0.92};
        d.operator_rejected.insert(state().session().samples[11].id);
        d.operator_rejected.insert(state().session().samples[25].id);
        CommitAndShow(d);
        app_->Select(11);
        break;
      case Hard::kHelp:
        app_->set_help_visible(true);
        break;
    }
    Frames(8);
    if (hard == Hard::kReasons) {
      // As the operator drags the table's scroll bar to its right end.
      for (int k = 0; k < 2; ++k) {
        bool found = false;
        for (ImGuiWindow* w : GImGui->Windows) {
          if (std::string(w->Name).rfind("Samples/samples_", 0) != 0) continue;
          ImGui::SetScrollX(w, w->ScrollMax.x);
          found = true;
        }
        ASSERT_TRUE(found) << "the samples table's scrolling window";
        Frames(2);
      }
      ASSERT_TRUE(drawn_any("outlier: ")) << "the reason column in view";
    }
  }
  bool drawn_any(const std::string& s) const {
    return std::any_of(probe_.texts().begin(), probe_.texts().end(),
                       [&](const DrawnText& t) { return t.text.find(s) != std::string::npos; });
  }

  int width_ = 0, height_ = 0;
  TextProbe probe_;
  std::unique_ptr<OffscreenWindow> window_;
  std::unique_ptr<GuiApp> app_;
  fs::path dir_;
};

// The frame draws text (the probe sees it), none of it is cut, and no overlay leaves its view or
// covers another.
TEST_P(GuiClipTest, NoTextIsCutOff) {
  Reach(GetParam().state);
  ASSERT_FALSE(HasFatalFailure());
  const std::vector<DrawnText>& texts = probe_.texts();
  ASSERT_GT(texts.size(), 50u) << "the probe sees the frame's text";
  auto drawn = [&](const std::string& s) {
    return std::any_of(texts.begin(), texts.end(),
                       [&](const DrawnText& t) { return t.text.find(s) != std::string::npos; });
  };
  EXPECT_TRUE(drawn("Samples")) << "a panel's title";
  if (GetParam().state != Hard::kFailedSolve) {
    EXPECT_TRUE(drawn("3D view, robot base frame"));
  }
  const std::vector<std::string> problems =
      Problems(texts, app_->layout().rects(),
               ImVec2(static_cast<float>(width_), static_cast<float>(height_)));
  EXPECT_TRUE(problems.empty()) << problems.size() << " cut or overlapping:\n" << Lines(problems);
  // No legend entry is left out for want of room (each chart's legend rows are drawn whole).
  auto legend_drawn = [&](const std::vector<LegendEntry>& legend, const char* chart) {
    for (const LegendEntry& e : legend) {
      EXPECT_TRUE(std::any_of(texts.begin(), texts.end(),
                              [&](const DrawnText& t) { return t.text == e.label; }))
          << chart << " legend: \"" << e.label << "\" not drawn";
    }
  };
  if (const DeltaDChart* c = app_->views().delta_d()) legend_drawn(c->legend, "ΔD");
  if (const RatioChart* c = app_->views().ratio()) legend_drawn(c->legend, "r/R");
  if (const ProfileChart* c = app_->views().profile()) legend_drawn(c->legend, "profile");
  // A banner (solving, calibration impossible) inside the 3D view, clear of the triad and the
  // residual colour bar.
  const auto& rects = app_->layout().rects();
  if (const auto banner = rects.find("view3d.banner"); banner != rects.end()) {
    auto apart = [](const PixelRect& a, const PixelRect& b) {
      return a.x + a.w <= b.x || b.x + b.w <= a.x || a.y + a.h <= b.y || b.y + b.h <= a.y;
    };
    const PixelRect& b = banner->second;
    const PixelRect& view = rects.at("view.3d");
    EXPECT_TRUE(b.x >= view.x && b.y >= view.y && b.x + b.w <= view.x + view.w &&
                b.y + b.h <= view.y + view.h);
    EXPECT_TRUE(apart(b, rects.at("view3d.triad"))) << "the banner covers the triad";
    ASSERT_EQ(rects.count("view3d.colour_bar"), 1u);
    EXPECT_TRUE(apart(b, rects.at("view3d.colour_bar"))) << "the banner covers the colour bar";
  }
  if (GetParam().state == Hard::kFailedSolve) {
    EXPECT_EQ(rects.count("view3d.banner"), 1u) << "calibration impossible is said in the view";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Sizes, GuiClipTest,
    ::testing::Values(ClipCase{1600, 1000, Hard::kSample}, ClipCase{1600, 1000, Hard::kSelected},
                      ClipCase{1600, 1000, Hard::kFailedSolve}, ClipCase{1600, 1000, Hard::kJump},
                      ClipCase{1600, 1000, Hard::kWindowApplied},
                      ClipCase{1600, 1000, Hard::kSidesChanged}, ClipCase{1600, 1000, Hard::kHelp},
                      ClipCase{1920, 1080, Hard::kSample}, ClipCase{1920, 1080, Hard::kSelected},
                      ClipCase{1920, 1080, Hard::kFailedSolve}, ClipCase{1920, 1080, Hard::kJump},
                      ClipCase{1920, 1080, Hard::kWindowApplied},
                      ClipCase{1920, 1080, Hard::kSidesChanged}, ClipCase{1920, 1080, Hard::kHelp},
                      ClipCase{1600, 1000, Hard::kReasons}, ClipCase{1920, 1080, Hard::kReasons}),
    CaseName);

// The probe itself: a text wider than its window is reported as cut on the right, one that fits
// is not, and a table header ImGui cuts with "..." is reported.
TEST(TextProbeTest, ReportsACutTextAndNotOneThatFits) {
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  unsigned char* pixels = nullptr;
  int w = 0, h = 0;
  io.Fonts->GetTexDataAsAlpha8(&pixels, &w, &h);
  io.DisplaySize = ImVec2(800, 600);
  io.DeltaTime = 1.0f / 30.0f;
  TextProbe probe;
  for (int frame = 0; frame < 2; ++frame) {
    probe.Clear();
    ImGui::NewFrame();
    ImGui::SetNextWindowPos(ImVec2(10, 10));
    ImGui::SetNextWindowSize(ImVec2(200, 150));
    ImGui::Begin("probe", nullptr, ImGuiWindowFlags_NoDecoration);
    ImGui::TextUnformatted("fits");
    ImGui::TextUnformatted("a text much wider than the two hundred pixels of its window");
    if (ImGui::BeginTable("t", 2, ImGuiTableFlags_SizingFixedFit)) {
      ImGui::TableSetupColumn("a very long column header", ImGuiTableColumnFlags_WidthFixed, 40);
      ImGui::TableSetupColumn("b", ImGuiTableColumnFlags_WidthFixed, 40);
      ImGui::TableHeadersRow();
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted("a cell wider than its column");
      ImGui::TableNextColumn();
      ImGui::TextUnformatted("b1");
      ImGui::EndTable();
    }
    ImGui::End();
    ImGui::Render();
  }
  const std::vector<std::string> p = Problems(probe.texts(), {}, ImVec2(800, 600));
  const std::string all = Lines(p);
  auto reported = [&](const std::string& s) {
    return std::any_of(p.begin(), p.end(),
                       [&](const std::string& l) { return l.rfind("\"" + s + "\"", 0) == 0; });
  };
  EXPECT_FALSE(reported("fits")) << all;
  EXPECT_FALSE(reported("b1")) << all;
  EXPECT_TRUE(reported("a text much wider than the two hundred pixels of its window")) << all;
  EXPECT_NE(all.find("px cut on the right"), std::string::npos) << all;
  EXPECT_TRUE(reported("a cell wider than its column")) << all;
  EXPECT_NE(all.find("table column 0"), std::string::npos) << all;
  EXPECT_TRUE(reported("a very long column header")) << all;
  EXPECT_NE(all.find("cut with \"...\""), std::string::npos) << all;
  ImGui::DestroyContext();
}

}  // namespace
}  // namespace spherecal
