#include "app/gui/gui_frame.h"

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <map>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <vtkCamera.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>

#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include "app/gui/export.h"
#include "app/gui/imgui_draw.h"
#include "app/gui/overlay_layout.h"
#include "app/gui/recent.h"
#include "core/error.h"

namespace spherecal {
namespace {

// GLFW key codes, as Dear ImGui 1.86's GLFW backend stores them in io.KeysDown[]. The headless
// path feeds none.
enum Key {
  kKeyC = 67,
  kKeyF = 70,
  kKeyL = 76,
  kKeyN = 78,
  kKeyP = 80,
  kKeyQ = 81,
  kKeyR = 82,
  kKeyS = 83,
  kKeyY = 89,
  kKeyZ = 90,
  kKeyEscape = 256,
  kKeyF1 = 290,
};

ImU32 U32(const Rgb& c, float a = 1.0f) { return ImGui::GetColorU32(ToImColor(c, a)); }

// Where everything goes in a width x height window.
struct FrameLayout {
  PixelRect session, window, solve, samples, review, status;
  ViewLayout views;
};

FrameLayout MakeLayout(int W, int H) {
  FrameLayout f;
  const float w = static_cast<float>(W), h = static_cast<float>(H);
  const float status_h = 26.0f;
  const float body = h - status_h;
  const float left = std::clamp(0.24f * w, 300.0f, 420.0f);
  const float right = std::clamp(0.29f * w, 330.0f, 520.0f);
  const float center = std::max(100.0f, w - left - right);
  f.session = {0, 0, left, 200};
  f.window = {0, 200, left, 180};
  f.solve = {0, 380, left, body - 380};
  const float review_h = std::min(230.0f, 0.3f * body);
  f.samples = {w - right, 0, right, body - review_h};
  f.review = {w - right, body - review_h, right, review_h};
  f.status = {0, body, w, status_h};
  const float view_h = std::floor(0.56f * body);
  const float chart_h = body - view_h;
  const float profile_w = std::floor(0.40f * center);
  f.views.view3d = {left, 0, center, view_h};
  f.views.profile = {left, view_h, profile_w, chart_h};
  f.views.delta_d = {left + profile_w, view_h, center - profile_w, std::floor(0.5f * chart_h)};
  f.views.ratio = {left + profile_w, view_h + f.views.delta_d.h, center - profile_w,
                   chart_h - f.views.delta_d.h};
  f.views.width = W;
  f.views.height = H;
  return f;
}

float TextWidth(const std::string& s) { return ImGui::CalcTextSize(s.c_str()).x; }

// Every entry, in rows within max_x (GuiViews leaves the charts' room for them).
void DrawLegend(ImDrawList* dl, const std::vector<LegendEntry>& entries, float x, float y,
                float max_x) {
  const float row = ImGui::GetTextLineHeight() + 2;
  for (const PlacedLegendEntry& p : LayOutLegend(entries, x, y, max_x, row, &TextWidth)) {
    dl->AddText(ImVec2(p.x, p.y), U32(p.entry->color), p.entry->symbol.c_str());
    dl->AddText(ImVec2(p.label_x, p.y), U32(kTextColor), p.entry->label.c_str());
  }
}

// The 3D view's header: what it shows, then the status legend in rows (a result's statuses,
// each with its count), laid out from (x, y) within max_x.
struct Header3D {
  struct Entry {
    SampleStatus status;
    std::string text;
    float x = 0, y = 0;
  };
  std::vector<Entry> legend;
  float legend_y = 0, bottom = 0;  // Window pixels.
};

Header3D LayOutHeader3D(const CalibrationResult* r, float x, float y, float max_x) {
  const float lh = ImGui::GetTextLineHeight();
  Header3D h;
  h.legend_y = y + 3 * (lh + 2) + 4;
  h.bottom = h.legend_y;
  if (r == nullptr) return h;
  std::map<SampleStatus, int> counts;
  for (const SampleResult& s : r->samples) ++counts[s.status];
  float xx = x, yy = h.legend_y;
  for (SampleStatus st :
       {SampleStatus::kUsed, SampleStatus::kOutsideWindow, SampleStatus::kOperator,
        SampleStatus::kFitFailed, SampleStatus::kSolveRejected}) {
    if (counts[st] == 0) continue;
    Header3D::Entry e{st, Format("%s (%d)", StatusLabel(st).c_str(), counts[st])};
    const float w = 14 + ImGui::CalcTextSize(e.text.c_str()).x;
    if (xx > x && xx + w > max_x) {
      xx = x;
      yy += lh + 2;
    }
    e.x = xx;
    e.y = yy;
    h.legend.push_back(e);
    xx += w + 18;
  }
  h.bottom = h.legend.empty() ? h.legend_y : yy + lh + 2;
  return h;
}

}  // namespace

void KeepFreedMemoryForFrames() {
#if defined(__GLIBC__)
  // Setting the trim threshold also fixes the mmap threshold (glibc then stops raising it for
  // large blocks freed): up to 32 MiB, blocks come from the heap and stay there.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

void SetUpImGuiStyle() {
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // No imgui.ini: the layout is fixed.
  static const ImWchar ranges[] = {0x0020, 0x00FF, 0x0370, 0x03FF, 0x2010, 0x205E, 0x2190, 0x21FF,
                                   0x2200, 0x22FF, 0x2500, 0x25FF, 0x2600, 0x26FF, 0};
  for (const char* font : {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                           "/usr/share/fonts/truetype/noto/NotoSans-Regular.ttf"}) {
    if (std::filesystem::exists(font) &&
        io.Fonts->AddFontFromFileTTF(font, 15.0f, nullptr, ranges)) {
      break;
    }
  }
  ImGui::StyleColorsLight();
  ImGuiStyle& style = ImGui::GetStyle();
  style.WindowRounding = 0.0f;
  style.WindowBorderSize = 1.0f;
  style.FrameRounding = 2.0f;
  style.Colors[ImGuiCol_WindowBg] = ToImColor(kPanelBackground);
  style.Colors[ImGuiCol_TitleBg] = ImVec4(0.80f, 0.84f, 0.88f, 1.0f);
  style.Colors[ImGuiCol_TitleBgActive] = ImVec4(0.80f, 0.84f, 0.88f, 1.0f);
  style.Colors[ImGuiCol_Text] = ToImColor(kTextColor);
}

void NewHeadlessImGuiFrame(int width, int height, float mouse_x, float mouse_y) {
  ImGui_ImplOpenGL3_NewFrame();
  ImGuiIO& io = ImGui::GetIO();
  io.DisplaySize = ImVec2(static_cast<float>(width), static_cast<float>(height));
  io.DisplayFramebufferScale = ImVec2(1, 1);
  io.DeltaTime = 1.0f / 30.0f;
  io.MousePos = mouse_x > -1e29f ? ImVec2(mouse_x, mouse_y) : ImVec2(-FLT_MAX, -FLT_MAX);
  ImGui::NewFrame();
}

GuiApp::GuiApp(vtkRenderWindow* window, GuiAppOptions options)
    : window_(window), options_(std::move(options)) {
  views_ = std::make_unique<GuiViews>(window_);
  views_->SetStillDelay(options_.still_delay_s);
  views_->SetFinalInStrips(options_.final_in_strips);
  ctx_.views = views_.get();
  ctx_.layout = &layout_;
  ctx_.export_folder = options_.export_folder;
  ctx_.export_result_json = &ExportResultJson;
  ctx_.export_opencv_yaml = &ExportOpenCvYaml;
  ctx_.export_report_png = &ExportReportPng;
  ctx_.export_context = options_.window_context.restore ? &options_.window_context : nullptr;
  ctx_.report = &report_;
  if (!options_.recent_file.empty()) ctx_.recent = LoadRecent(options_.recent_file);
}

GuiApp::~GuiApp() = default;

bool GuiApp::Open(const std::string& folder) {
  report_.Wait();  // It reads the session open now.
  try {
    std::unique_ptr<AppState> s = AppState::Open(folder, options_.persist, options_.read);
    // A fresh view for a fresh session (camera framed anew), the base-frame cloud shown or not
    // as it was.
    const bool cloud_shown = views_ && views_->cloud().shown();
    views_.reset();
    state_ = std::move(s);
    compositor_.Invalidate();  // New views: none of their images is on screen.
    started_ = false;
    announced_generation_ = ~0ul;
    framed_.clear();
    frame_ms_ = shown_frame_ms_ = 0.0;
    views_ = std::make_unique<GuiViews>(window_);
    views_->SetStillDelay(options_.still_delay_s);
    views_->SetFinalInStrips(options_.final_in_strips);
    views_->cloud().SetShown(cloud_shown);
    ctx_.views = views_.get();
    ctx_.diagnosis = {};  // Its yardsticks were the previous session's.
    ctx_.open_error.clear();
    // The folder given, else the one this session's results were last exported to (kept with
    // the recent sessions), else the session's parent.
    const std::string kept =
        options_.recent_file.empty() ? "" : RecentExportFolder(options_.recent_file, folder);
    if (!options_.export_folder.empty()) {
      ctx_.export_folder = options_.export_folder;
    } else if (!kept.empty()) {
      ctx_.export_folder = kept;
    } else {
      ctx_.export_folder = std::filesystem::absolute(folder).parent_path().string();
    }
    if (!options_.recent_file.empty()) ctx_.recent = AddRecent(options_.recent_file, folder);
    return true;
  } catch (const std::exception& e) {
    ctx_.open_error = e.what();
    return false;
  }
}

void GuiApp::Select(int index) {
  if (!state_) return;
  state_->selected = index;
  ctx_.frame_selection = index >= 0;
}

void GuiApp::Frame(int width, int height) {
  width_ = width;
  height_ = height;
  layout_.Clear();
  const FrameLayout f = MakeLayout(width, height);
  views_->SetLayout(f.views);
  layout_.Rect("view.3d", f.views.view3d);
  layout_.Rect("view.profile", f.views.profile);
  layout_.Rect("view.delta_d", f.views.delta_d);
  layout_.Rect("view.ratio", f.views.ratio);

  if (state_) {
    state_->Poll(0.0);
    // A new result that moved the hand-eye beyond 3 sigma or changed an inferred side says so.
    if (state_->result_generation() != announced_generation_) {
      announced_generation_ = state_->result_generation();
      // "⚠ undone: x03 used again: the hand-eye moved ..." after Ctrl+Z.
      if (state_->last_change().announce()) {
        ctx_.status =
            "⚠ " + (undo_word_.empty() ? "" : undo_word_ + ": ") + state_->last_change().Text();
      }
      if (!state_->solving()) undo_word_.clear();
    }
  }

  // The report rendered off the UI thread says how it went when it is done.
  if (std::string done = report_.TakeMessage(); !done.empty()) {
    ctx_.status = done;
    if (done.rfind("wrote ", 0) == 0) ctx_.export_folder_used = true;
  }
  if (!ctx_.open_request.empty()) {
    const std::string folder = ctx_.open_request;
    ctx_.open_request.clear();
    Open(folder);
  }
  // The panels' windows have no background of their own: DrawImGui clears their rectangles
  // (ClearWindowBackgrounds). Popups, tooltips and the help overlay keep theirs.
  compositor_.SetPanels({});
  const bool clear_panels = compositor_.clear_panels();
  auto begin_panels = [&](std::initializer_list<PixelRect> rects) {
    if (!clear_panels) return;
    compositor_.SetPanels(rects);
    ImGui::PushStyleColor(ImGuiCol_WindowBg, ImVec4(0, 0, 0, 0));
  };
  auto end_panels = [&] {
    if (clear_panels) ImGui::PopStyleColor();
  };
  if (!state_) {
    PixelRect r = {0.5f * width - 300, 0.25f * height, 600, 360};
    begin_panels({r, f.status});
    DrawSessionPanel(nullptr, r, ctx_);
    StatusBar(f.status);
    end_panels();
    if (help_) HelpOverlay();
    Shortcuts();
    if (!options_.layout_json.empty()) {
      layout_.WriteIfChanged(options_.layout_json, width, height, nullptr);
    }
    return;
  }
  Shortcuts();
  begin_panels({f.session, f.window, f.solve, f.samples, f.review, f.status});
  DrawSessionPanel(state_.get(), f.session, ctx_);
  DrawWindowPanel(*state_, f.window, ctx_);
  DrawSolvePanel(*state_, f.solve, ctx_);
  DrawSamplesPanel(*state_, f.samples, ctx_);
  DrawReviewPanel(*state_, f.review, ctx_);
  StatusBar(f.status);
  end_panels();
  if (ctx_.export_folder_used) {
    ctx_.export_folder_used = false;
    if (!options_.recent_file.empty()) {
      RememberExportFolder(options_.recent_file, state_->session().folder.string(),
                           ctx_.export_folder);
    }
  }
  // A solve started this frame runs in the background: its result is picked up by the next
  // frames' Poll (a fast recompute, ~2-9 ms, by the next frame). Waiting for it here would add
  // the solve to this frame's time.
  Mouse();
  // A slider held with the mouse is an interaction like a camera drag: the 3D view may render
  // at reduced resolution until it is let go.
  views_->SetInteractive(ImGui::IsAnyItemActive() && ImGui::IsMouseDown(ImGuiMouseButton_Left));
  // The camera frames the scene below the 3D view's header and legend.
  views_->SetHeaderHeight(LayOutHeader3D(state_->last_good(), f.views.view3d.x + 10,
                                         f.views.view3d.y + 8,
                                         f.views.view3d.x + f.views.view3d.w - 10)
                              .bottom -
                          f.views.view3d.y);
  // The charts leave room for the legends the overlays draw in ImGui's font.
  views_->SetTextMeasure(&TextWidth, ImGui::GetTextLineHeight());
  // While the report renders on its thread, VTK (whose text rendering is not thread-safe) is
  // left alone: the views keep their last images and follow when it is done.
  if (!report_.running()) views_->Update(*state_);
  if (ctx_.frame_selection) {
    views_->FrameSample(*state_, state_->selected);
    ctx_.frame_selection = false;
    framed_ = state_->selected >= 0 ? state_->session().samples[state_->selected].id : "";
  }
  layout_.Value("view3d.framed", framed_);
  Overlays();
  DrawCloudToggle(f.views.view3d, ctx_);
  if (help_) HelpOverlay();
  layout_.Value("perf.frame_ms", Format("%.2f", frame_ms_));
  layout_.Value("perf.solve_ms", Format("%.2f", state_->last_solve_ms()));
  layout_.Value("perf.vtk_render_ms", Format("%.2f", views_->last_render_ms()));
  layout_.Value("perf.vtk_renders", std::to_string(views_->renders()));
  layout_.Value("perf.vtk_blits", std::to_string(views_->blits()));
  layout_.Value("undo_depth", std::to_string(state_->undo_depth()));
  layout_.Value("selected", state_->selected >= 0 ? state_->session().samples[state_->selected].id
                                                  : std::string());
  layout_.Value("solving", state_->solving() ? "1" : "0");
  layout_.Value("hovered",
                hovered_ >= 0 && hovered_ < static_cast<int>(state_->session().samples.size())
                    ? state_->session().samples[hovered_].id
                    : "");
  if (!options_.layout_json.empty()) {
    std::string error;
    if (!layout_.WriteIfChanged(options_.layout_json, width, height, &error)) {
      ctx_.status = "cannot write the layout file: " + error;
    }
  }
}

void GuiApp::ReportFrameTime(double ms) {
  if (state_ && !started_) {
    started_ = views_->settled();
    return;
  }
  frame_ms_ = frame_ms_ == 0.0 ? ms : 0.9 * frame_ms_ + 0.1 * ms;
  const auto now = std::chrono::steady_clock::now();
  // Twice a second: a figure that changed every frame would make every frame redraw it.
  if (now - frame_ms_shown_at_ >= std::chrono::milliseconds(500)) {
    shown_frame_ms_ = frame_ms_;
    frame_ms_shown_at_ = now;
  }
}

void GuiApp::RenderVtk() {
  const ImDrawData* data = ImGui::GetDrawData();
  const bool views_render = data != nullptr && state_ && !report_.running();
  if (views_render) views_->RenderParts(options_.always_render);
  compositor_.ComposeViews(data, state_ ? views_.get() : nullptr, views_render,
                           options_.retained_frame, width_, height_);
}

void GuiApp::DrawImGui() { compositor_.DrawImGui(ImGui::GetDrawData(), options_.retained_frame); }

void GuiApp::Shortcuts() {
  const ImGuiIO& io = ImGui::GetIO();
  std::vector<KeyEvent> keys;
  keys.swap(keys_);
  for (const KeyEvent& k : keys) {
    if (k.key == kKeyF1) help_ = !help_;
    if (k.key == kKeyEscape && help_) {
      help_ = false;
      continue;
    }
    if (k.ctrl && k.key == kKeyQ) quit_ = true;
    if (!state_ || io.WantTextInput) continue;
    // Says what was undone or redone ("undone: x03 used again").
    const Decisions before = state_->decisions();
    auto said = [&](const char* done) {
      const std::string what = DescribeChange(before, state_->decisions());
      undo_word_ = done;  // For the announcement of what the result then did.
      return std::string(done) + (what.empty() ? "" : ": " + what);
    };
    if (k.ctrl && k.key == kKeyZ && k.shift) {
      ctx_.status = state_->Redo() ? said("redone") : "nothing to redo";
    } else if (k.ctrl && k.key == kKeyZ) {
      ctx_.status = state_->Undo() ? said("undone") : "nothing to undo";
    } else if (k.ctrl && k.key == kKeyY) {
      ctx_.status = state_->Redo() ? said("redone") : "nothing to redo";
    }
    if (k.ctrl) continue;
    if (k.key == kKeyN) StepSelection(*state_, ctx_, +1);
    if (k.key == kKeyP) StepSelection(*state_, ctx_, -1);
    if (k.key == kKeyR) views_->ResetCamera();
    if (k.key == kKeyS) {
      views_->Rescale();
      ctx_.status = "views rescaled to this result";
    }
    if (k.key == kKeyL) views_->LookAlongLaserPlane(*state_);
    if (k.key == kKeyF) views_->FaceLaserPlane(*state_);
    if (k.key == kKeyC) views_->cloud().SetShown(!views_->cloud().shown());
    if (k.key == kKeyEscape) state_->selected = -1;
  }
}

void GuiApp::Mouse() {
  const ImGuiIO& io = ImGui::GetIO();
  const ImVec2 m = io.MousePos;
  const bool free = !io.WantCaptureMouse;
  for (int b = 0; b < 3; ++b) {
    if (io.MouseClicked[b] && free) {
      views_->MouseDown(b, m.x, m.y, io.KeyCtrl, io.KeyShift);
      if (b == 0) press_in_views_ = true;
    }
  }
  if (views_->dragging()) views_->MouseMove(m.x, m.y);
  for (int b = 0; b < 3; ++b) {
    if (!io.MouseReleased[b]) continue;
    views_->MouseUp(b, m.x, m.y);  // Every release, whoever had the press.
    if (b == 0 && press_in_views_) {
      press_in_views_ = false;
      const ImVec2 c = io.MouseClickedPos[0];
      if (std::hypot(m.x - c.x, m.y - c.y) < 4.0f) {
        const int hit = views_->SampleAt(*state_, m.x, m.y, true);
        if (hit >= 0) {
          state_->selected = hit;
          ctx_.status = "selected " + state_->session().samples[hit].id;
        }
      }
    }
  }
  if (free && io.MouseWheel != 0) views_->MouseWheel(io.MouseWheel, m.x, m.y);
  hovered_ = (free && !views_->dragging()) ? views_->SampleAt(*state_, m.x, m.y, false) : -1;
}

void GuiApp::Overlays() {
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const ViewLayout& v = views_->layout();
  const CalibrationResult* r = state_->last_good();
  const float lh = ImGui::GetTextLineHeight();
  // 3D view: what it shows, status legend, staleness.
  {
    const float x = v.view3d.x + 10, y = v.view3d.y + 8;
    const Header3D header = LayOutHeader3D(r, x, y, v.view3d.x + v.view3d.w - 10);
    const char* title = "3D view, robot base frame (mm)";
    const std::string scales =
        views_->scene() == nullptr
            ? std::string()
            : Format(
                  "centre observations: deviation drawn ×%g (scales kept for the session: "
                  "S rescales)",
                  views_->scene()->center_exaggeration);
    const char* hints =
        "drag: rotate · right: zoom · middle: pan · R reset · L along plane · F face plane";
    // Over whatever the operator turned under it, the header stays legible (the camera frames
    // the scene below it): a backing of the page's colour, invisible on the page itself.
    float right = x + ImGui::CalcTextSize(title).x;
    if (!scales.empty()) {
      right = std::max(
          {right, x + ImGui::CalcTextSize(scales.c_str()).x, x + ImGui::CalcTextSize(hints).x});
    }
    for (const Header3D::Entry& e : header.legend) {
      right = std::max(right, e.x + 14 + ImGui::CalcTextSize(e.text.c_str()).x);
    }
    right = std::min(right + 6, v.view3d.x + v.view3d.w - 2);
    dl->AddRectFilled(ImVec2(x - 6, y - 4), ImVec2(right, header.bottom + 2),
                      U32(kPageBackground, 0.85f), 3.0f);
    layout_.Rect("view3d.header", {x - 6, y - 4, right - x + 6, header.bottom + 6 - y});
    dl->AddText(ImVec2(x, y), U32(kTextColor), title);
    if (!scales.empty()) {
      dl->AddText(ImVec2(x, y + lh + 2), U32(kMutedTextColor), scales.c_str());
      dl->AddText(ImVec2(x, y + 2 * (lh + 2)), U32(kMutedTextColor), hints);
    }
    for (const Header3D::Entry& e : header.legend) {
      dl->AddCircleFilled(ImVec2(e.x + 5, e.y + 0.5f * lh), 5, U32(StatusColor(e.status)));
      dl->AddText(ImVec2(e.x + 14, e.y), U32(kTextColor), e.text.c_str());
    }
    SensorPointer(PixelRect{v.view3d.x, header.bottom + 4, v.view3d.w,
                            v.view3d.y + v.view3d.h - header.bottom - 4});
    Triad(v.view3d);
    std::string banner;
    if (state_->solving()) banner = Format("solving … %.1f s", state_->solving_seconds());
    if (!state_->solve_error().empty()) {
      banner = state_->last_good() != nullptr
                   ? "calibration impossible with these decisions — showing the last valid "
                     "solution"
                   : "calibration impossible with these decisions — no solution to show";
    }
    if (!banner.empty()) {
      // In the bottom band the camera keeps free, between the triad and the residual colour
      // bar (wrapped to that room), never over either.
      const float band_left =
          layout_.rects().at("view3d.triad").x + layout_.rects().at("view3d.triad").w + 12;
      float band_right = v.view3d.x + v.view3d.w - 8;
      if (vtkScalarBarActor* scalar_bar = views_->residual_bar(); scalar_bar != nullptr) {
        const double* bar = scalar_bar->GetPosition();
        band_right = v.view3d.x + static_cast<float>(bar[0]) * v.view3d.w - 12;
        const double* size = scalar_bar->GetPosition2();  // Relative to its corner.
        layout_.Rect(
            "view3d.colour_bar",
            {band_right + 12, v.view3d.y + v.view3d.h * static_cast<float>(1 - bar[1] - size[1]),
             static_cast<float>(size[0]) * v.view3d.w, static_cast<float>(size[1]) * v.view3d.h});
      }
      const float wrap = std::max(80.0f, band_right - band_left - 16);
      const ImVec2 ts = ImGui::CalcTextSize(banner.c_str(), nullptr, false, wrap);
      const ImVec2 p(std::max(band_left + 8, 0.5f * (band_left + band_right - ts.x)),
                     v.view3d.y + v.view3d.h - ts.y - 12);
      dl->AddRectFilled(ImVec2(p.x - 8, p.y - 4), ImVec2(p.x + ts.x + 8, p.y + ts.y + 4),
                        U32({1.0, 0.95, 0.85}, 0.95f), 3.0f);
      dl->AddText(ImGui::GetFont(), ImGui::GetFontSize(), p, U32(okabe_ito::kVermillion),
                  banner.c_str(), nullptr, wrap);
      layout_.Rect("view3d.banner", {p.x - 8, p.y - 4, ts.x + 16, ts.y + 8});
    }
  }
  // Selection and hover markers.
  const Scene* sc = views_->scene();
  auto mark_3d = [&](int i, float radius, const Rgb& c, float thick) {
    if (sc == nullptr || i < 0 || i >= static_cast<int>(sc->samples.size())) return;
    const SampleProps& p = sc->samples[i];
    float px, py;
    if (p.has_arc && views_->Project(p.center_drawn, &px, &py) && v.view3d.Contains(px, py)) {
      dl->AddCircle(ImVec2(px, py), radius, U32(c), 24, thick);
    }
  };
  // Test mode: where each sample can be clicked (its centre glyph; its column in the charts).
  if (!options_.layout_json.empty() && sc != nullptr) {
    for (const SampleProps& p : sc->samples) {
      float px, py;
      if (p.has_arc && views_->Project(p.center_drawn, &px, &py) && v.view3d.Contains(px, py)) {
        layout_.Rect("glyph." + state_->session().samples[p.index].id, {px - 3, py - 3, 6, 6});
      }
    }
    const ChartFrame& f = views_->delta_d_frame();
    if (const DeltaDChart* chart = views_->delta_d(); chart != nullptr && f.valid) {
      for (size_t i = 0; i < chart->axis.x.size() && i < state_->session().samples.size(); ++i) {
        layout_.Rect("delta_d." + state_->session().samples[i].id,
                     {f.XToPixel(chart->axis.x[i]) - 2, f.axes.y + 0.5f * f.axes.h - 2, 4, 4});
      }
    }
  }
  mark_3d(state_->selected, 11, okabe_ito::kBlack, 2.0f);
  if (hovered_ != state_->selected) mark_3d(hovered_, 9, kMutedTextColor, 1.5f);
  const std::pair<const ChartFrame*, const SampleChart*> charts[] = {
      {&views_->delta_d_frame(), views_->delta_d()}, {&views_->ratio_frame(), views_->ratio()}};
  const std::string* titles[] = {&views_->delta_d_title(), &views_->ratio_title()};
  const PixelRect* boxes[] = {&v.delta_d, &v.ratio};
  for (int k = 0; k < 2; ++k) {
    const ChartFrame* frame = charts[k].first;
    const SampleChart* chart = charts[k].second;
    if (chart == nullptr || !frame->valid) continue;
    const PixelRect& a = frame->axes;
    dl->AddText(ImVec2(boxes[k]->x + 8, boxes[k]->y + 4), U32(kTextColor), titles[k]->c_str());
    DrawLegend(dl, chart->legend, boxes[k]->x + 8, boxes[k]->y + 6 + lh, a.x + a.w);
    // Values above the axis (the scale is the session's): an arrow and the value beside each
    // marker at the top edge, in one row below the markers (no label hides a neighbour's
    // marker); neighbours whose labels would overlap share one ("↑3 up to 15.2").
    std::string listed;
    std::vector<SampleChart::OffScale> off;
    std::vector<float> marker_x;
    for (const SampleChart::OffScale& p : chart->off_scale_points) {
      if (p.sample < 0 || p.sample >= static_cast<int>(chart->axis.x.size())) continue;
      off.push_back(p);
      marker_x.push_back(frame->XToPixel(chart->axis.x[p.sample]));
      listed += (listed.empty() ? "" : " ") + state_->session().samples[p.sample].id + "=" +
                Format("%.3g", p.value);
    }
    const std::string name = k == 0 ? "delta_d" : "ratio";
    int labels = 0;
    for (const OffScaleGroup& g :
         GroupOffScaleLabels(off, marker_x, a.x + 2, a.x + a.w - 2, 6.0f, &TextWidth)) {
      // In the colour of the value it names (the group's largest).
      int top = g.points.front();
      for (int p : g.points) top = off[p].value > off[top].value ? p : top;
      const ImVec2 at(g.x, a.y + 6);
      dl->AddText(at, U32(StatusColor(off[top].status)), g.text.c_str());
      const PixelRect box{at.x, at.y, g.width, lh};
      for (int p : g.points) {
        if (off[p].status != off[top].status) continue;
        layout_.Rect(name + ".off_scale." + state_->session().samples[off[p].sample].id, box);
      }
      ++labels;
    }
    layout_.Value(name + ".off_scale", listed);
    layout_.Value(name + ".off_scale_labels", std::to_string(labels));
    for (int i : {state_->selected, hovered_}) {
      if (i < 0 || i >= static_cast<int>(chart->axis.x.size())) continue;
      const float px0 = frame->XToPixel(chart->axis.x[i] - 0.45);
      const float px1 = frame->XToPixel(chart->axis.x[i] + 0.45);
      dl->AddRectFilled(ImVec2(px0, a.y), ImVec2(px1, a.y + a.h),
                        U32(i == state_->selected ? okabe_ito::kBlack : kMutedTextColor,
                            i == state_->selected ? 0.12f : 0.07f));
    }
  }
  if (const ProfileChart* profile = views_->profile(); profile != nullptr && v.profile.w > 0) {
    // Above the plot, in rows (GuiViews leaves the room; VTK's legend would cover the plot).
    DrawLegend(dl, profile->legend, v.profile.x + 8, v.profile.y + 4,
               v.profile.x + v.profile.w - 8);
  }
  if (state_->selected < 0 && v.profile.w > 0) {
    const char* t = "select a sample to see its profile";
    const ImVec2 ts = ImGui::CalcTextSize(t);
    dl->AddText(ImVec2(v.profile.x + 0.5f * (v.profile.w - ts.x), v.profile.y + 0.5f * v.profile.h),
                U32(kMutedTextColor), t);
  }
  // Hover tooltip.
  if (hovered_ >= 0 && r != nullptr && hovered_ < static_cast<int>(r->samples.size())) {
    const SampleResult& s = r->samples[hovered_];
    ImGui::BeginTooltip();
    StatusDot(StatusColor(s.status));
    ImGui::Text("%s (group %s): %s", s.id.c_str(), s.group.c_str(), StatusLabel(s.status).c_str());
    if (s.arc.ok)
      ImGui::Text("r/R %.3f   ΔD %.4f mm   RMS %.4f mm", s.r_over_R, s.delta_d, s.arc.rms);
    if (!s.reason.empty()) ImGui::TextUnformatted(s.reason.c_str());
    ImGui::TextDisabled("click to select");
    layout_.Window("tooltip");
    ImGui::EndTooltip();
  }
}

void GuiApp::Triad(const PixelRect& view) {
  // The base axes as the camera sees them, in the view's bottom left corner, over the scene
  // (no box of its own), the axes pointing away drawn first.
  const float side = std::min({130.0f, view.w * 0.22f, view.h * 0.3f});
  const ImVec2 o(view.x + 4 + 0.5f * side, view.y + view.h - 4 - 0.5f * side);
  const float length = 0.345f * side;
  const CameraAxes axes = ScreenAxes(views_->renderer3d()->GetActiveCamera());
  const Eigen::Vector3d &d = axes.forward, &right = axes.right, &u = axes.up;
  static const Rgb kColors[] = {okabe_ito::kVermillion, okabe_ito::kBluishGreen, okabe_ito::kBlue};
  static const char* const kNames[] = {"X", "Y", "Z"};
  int order[3] = {0, 1, 2};
  std::sort(order, order + 3, [&](int a, int b) { return d[a] > d[b]; });  // Away first.
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  for (int k : order) {
    const ImVec2 tip(o.x + length * static_cast<float>(right[k]),
                     o.y - length * static_cast<float>(u[k]));
    dl->AddLine(o, tip, U32(kColors[k]), 2.5f);
    const ImVec2 ts = ImGui::CalcTextSize(kNames[k]);
    const ImVec2 at(o.x + 1.25f * length * static_cast<float>(right[k]) - 0.5f * ts.x,
                    o.y - 1.25f * length * static_cast<float>(u[k]) - 0.5f * ts.y);
    dl->AddText(at, U32(kColors[k]), kNames[k]);
    layout_.Rect(std::string("view3d.triad.") + kNames[k], {at.x, at.y, ts.x, ts.y});
  }
  layout_.Rect("view3d.triad", {o.x - 0.5f * side, o.y - 0.5f * side, side, side});
}

void GuiApp::SensorPointer(const PixelRect& band) {
  const CalibrationResult* r = state_->last_good();
  const int i = state_->selected;
  std::string where;
  if (r != nullptr && i >= 0 && i < static_cast<int>(r->samples.size()) &&
      views_->selection() != nullptr) {
    // The selected sample's sensor frame is labelled in the view ("sensor ID") when it is in
    // view; framed on the sphere it is not: an arrow at the view's edge points to it.
    const Eigen::Vector3d sensor = BaseFromSensor(state_->session(), *r, i).translation();
    const Eigen::Vector3d c = r->solution.sphere_center;
    float sx = 0, sy = 0, cx = 0, cy = 0;
    const bool projected = views_->Project(sensor, &sx, &sy);
    where = projected && band.Contains(sx, sy) ? "in view" : "";
    if (where.empty() && views_->Project(c, &cx, &cy)) {
      // Its direction on screen from the sphere (also when the sensor is behind the camera,
      // where its projection is meaningless).
      const CameraAxes axes = ScreenAxes(views_->renderer3d()->GetActiveCamera());
      const Eigen::Vector3d &right = axes.right, &u = axes.up;
      sx = cx + static_cast<float>((sensor - c).dot(right));
      sy = cy - static_cast<float>((sensor - c).dot(u));
      ImDrawList* dl = ImGui::GetBackgroundDrawList();
      const float margin = 8.0f;
      const float x0 = band.x + margin, x1 = band.x + band.w - margin;
      const float y0 = band.y + margin, y1 = band.y + band.h - margin;
      cx = std::clamp(cx, x0, x1);
      cy = std::clamp(cy, y0, y1);
      float dx = sx - cx, dy = sy - cy;
      const float n = std::hypot(dx, dy);
      if (n > 1e-3f) {
        dx /= n;
        dy /= n;
        float t = 1e9f;
        if (dx > 1e-6f) t = std::min(t, (x1 - cx) / dx);
        if (dx < -1e-6f) t = std::min(t, (x0 - cx) / dx);
        if (dy > 1e-6f) t = std::min(t, (y1 - cy) / dy);
        if (dy < -1e-6f) t = std::min(t, (y0 - cy) / dy);
        // The arrow's head at the view's edge, on the line from the sphere to the sensor.
        const ImVec2 tip(cx + t * dx, cy + t * dy);
        const ImVec2 base(tip.x - 12 * dx, tip.y - 12 * dy);
        const ImVec2 tail(tip.x - 34 * dx, tip.y - 34 * dy);
        const ImU32 col = U32(kTextColor);
        dl->AddLine(tail, base, col, 3.0f);
        dl->AddTriangleFilled(tip, ImVec2(base.x - 7 * dy, base.y + 7 * dx),
                              ImVec2(base.x + 7 * dy, base.y - 7 * dx), col);
        const std::string label =
            Format("sensor %s, %.0f mm", r->samples[i].id.c_str(), (sensor - c).norm());
        const ImVec2 ts = ImGui::CalcTextSize(label.c_str());
        // Beside the arrow: right of it (left near the right edge) when it points up or down,
        // below it (above near the bottom) when it points sideways.
        const ImVec2 mid(0.5f * (tail.x + tip.x), 0.5f * (tail.y + tip.y));
        ImVec2 at;
        if (std::abs(dy) >= std::abs(dx)) {
          at = ImVec2(mid.x + 14, mid.y - 0.5f * ts.y);
          if (at.x + ts.x > band.x + band.w - 4) at.x = mid.x - 14 - ts.x;
        } else {
          at = ImVec2(mid.x - 0.5f * ts.x, mid.y + 12);
          if (at.y + ts.y > band.y + band.h - 4) at.y = mid.y - 12 - ts.y;
        }
        at.x = std::clamp(at.x, band.x + 4, band.x + band.w - ts.x - 4);
        at.y = std::clamp(at.y, band.y + 2, band.y + band.h - ts.y - 2);
        dl->AddRectFilled(ImVec2(at.x - 3, at.y - 1), ImVec2(at.x + ts.x + 3, at.y + ts.y + 1),
                          U32(kPageBackground, 0.85f), 3.0f);
        dl->AddText(at, col, label.c_str());
        layout_.Rect("view3d.sensor_label", {at.x, at.y, ts.x, ts.y});
        where = "pointed to";
      }
    }
  }
  layout_.Value("view3d.sensor", where);
}

void GuiApp::StatusBar(const PixelRect& rect) {
  ImGui::SetNextWindowPos(ImVec2(rect.x, rect.y));
  ImGui::SetNextWindowSize(ImVec2(rect.w, rect.h));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(8, 4));
  ImGui::Begin("##status", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove |
                   ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoBringToFrontOnFocus);
  ImGui::PopStyleVar();
  layout_.Window("panel.status");
  // The keys that act on a session only once one is open.
  ImGui::Text(state_ ? "F1 help · Ctrl+Z undo · Ctrl+Shift+Z redo · N/P next/previous"
                     : "F1 help · Ctrl+Q quit");
  layout_.Value("status.hints", state_ ? "session" : "no session");
  layout_.Value("status.text", ctx_.status);
  if (state_) {
    ImGui::SameLine();
    // No frame time until one was measured after the session's start (see ReportFrameTime).
    const std::string frame = !options_.measured_frames ? "  |  headless frame"
                              : shown_frame_ms_ > 0.0
                                  ? Format("  |  frame %.1f ms", shown_frame_ms_)
                                  : "";
    // The refining solver's iterations (none for the linear methods), not the window's probes.
    const int iterations = state_->last_solve_iterations();
    const std::string solve = Format("solve %.1f ms", state_->last_solve_ms()) +
                              (iterations > 0 ? Format(", %d iterations", iterations) : "");
    ImGui::TextDisabled("  |  undo %zu%s  |  %s", state_->undo_depth(), frame.c_str(),
                        solve.c_str());
    layout_.Value("status.solve", solve);
  }
  if (!ctx_.status.empty()) {
    ImGui::SameLine();
    // A long announcement is cut to the bar with "…" and shown whole on hover (and in the
    // Review panel, wrapped).
    const std::string shown = FitToWidth("  |  " + ctx_.status, ImGui::GetContentRegionAvail().x);
    ImGui::TextUnformatted(shown.c_str());
    if (shown.size() != ctx_.status.size() + 5 && ImGui::IsItemHovered()) {
      ImGui::SetTooltip("%s", ctx_.status.c_str());
    }
  }
  ImGui::End();
}

void GuiApp::HelpOverlay() {
  ImGui::SetNextWindowPos(ImVec2(0.5f * width_, 0.5f * height_), ImGuiCond_Always,
                          ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowBgAlpha(0.97f);
  ImGui::Begin("Help — shortcuts (F1 or Esc closes)", &help_,
               ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings |
                   ImGuiWindowFlags_NoCollapse);
  layout_.Window("panel.help");
  const char* rows[][2] = {
      {"F1", "this help"},
      {"Ctrl+Z", "undo the last decision (rejection, window, method options)"},
      {"Ctrl+Shift+Z, Ctrl+Y", "redo"},
      {"N / P", "next / previous sample in the Review order (frames it in 3D)"},
      {"Esc", "clear the selection"},
      {"R", "reset the 3D camera"},
      {"S", "rescale the views (ΔD axis, glyph exaggeration, colour bar) to this result"},
      {"L", "look along the selected sample's laser plane (edge-on)"},
      {"F", "face the selected sample's laser plane (the arc as a circle)"},
      {"C (or the 3D view's checkbox)",
       "show / hide the base-frame cloud: used arc points by distance"},
      {"", "to their sphere at this hand-eye (its R ± σ, RMS: Session panel)"},
      {"left drag / right drag / middle drag / wheel", "rotate / zoom / pan / zoom the 3D view"},
      {"click a centre, an arc or a chart point", "select that sample everywhere"},
      {"Ctrl+Q", "quit (every decision is already saved in review.json)"},
  };
  if (ImGui::BeginTable("keys", 2, ImGuiTableFlags_RowBg)) {
    for (const auto& row : rows) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(row[0]);
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(row[1]);
    }
    ImGui::EndTable();
  }
  ImGui::End();
}

}  // namespace spherecal
