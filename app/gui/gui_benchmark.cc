// The window's VTK step at 1600x1000 on the bundled sample session, off-screen (EGL, llvmpipe
// without a GPU), each timed until its pixels are drawn (glFinish): a frame of a camera drag
// (the 3D draft), the final 3D image once the camera stopped, a new selection (overlay and
// profile chart rebuilt, 3D draft, charts rendered), and a frame with nothing changed (the
// cached images, two blits), and ImGui's draw of the panels on an unchanged frame. The
// whole-window timings of the README add the UI step and the swap.
//
//   build/release/app/spherecal_gui_benchmark [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <GL/gl.h>

#include <array>
#include <chrono>
#include <memory>
#include <string>

#include <vtkCamera.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>

#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include "app/gui/app_state.h"
#include "app/gui/gui_frame.h"
#include "app/gui/gui_views.h"
#include "app/offscreen_window.h"

namespace spherecal {
namespace {

constexpr int kWidth = 1600, kHeight = 1000;

// The window's layout at 1600x1000 (as gui_frame.cc's MakeLayout places the views).
ViewLayout SampleLayout() {
  ViewLayout v;
  v.view3d = {384, 0, 752, 545};
  v.profile = {384, 545, 300, 429};
  v.delta_d = {684, 545, 452, 214};
  v.ratio = {684, 759, 452, 215};
  v.width = kWidth;
  v.height = kHeight;
  return v;
}

struct Fixture {
  std::unique_ptr<OffscreenWindow> window;
  std::unique_ptr<AppState> state;
  std::unique_ptr<GuiViews> views;
  bool ok = false;
  std::string error;

  Fixture() {
    window = OffscreenWindow::Create(kWidth, kHeight, &error);
    if (!window) return;
    state = AppState::Open(std::string(SPHERECAL_SOURCE_DIR) + "/resources/sample-session", false);
    state->WaitForSolve();
    views = std::make_unique<GuiViews>(window->render_window());
    views->SetLayout(SampleLayout());
    views->Update(*state);
    window->MakeCurrentAndBind();
    views->Render(true);
    views->Render(true);  // Settled: shaders compiled, scalar bar laid out.
    ok = true;
  }
};

Fixture& Shared() {
  static Fixture f;
  return f;
}

vtkCamera* Camera3D(const Fixture& f) { return f.views->renderer3d()->GetActiveCamera(); }

// Every camera benchmark turns the camera about the sphere in 5 degree steps from the reset
// view, a full turn per 72 iterations: the cost depends on the view (how much of the image
// the translucent patches cover).
constexpr double kStepDeg = 5.0;
constexpr int kTurn = 72;

void Finish() {
  glFinish();
}  // llvmpipe draws asynchronously: a frame is done when its pixels are.

// A frame of a camera drag, through the mouse calls the window makes: the 3D draft (half
// resolution, no FXAA, no patches or points, as every draft), the charts' image reused.
void BM_GuiRenderCameraDragged(benchmark::State& st) {
  Fixture& f = Shared();
  if (!f.ok) return st.SkipWithError(f.error.c_str());
  f.views->ResetCamera();
  const PixelRect v = SampleLayout().view3d;
  const float x0 = v.x + 0.3f * v.w, y = v.y + 0.5f * v.h;
  f.views->MouseDown(0, x0, y, false, false);
  int k = 0;
  for (auto _ : st) {
    // Back and forth across 40% of the view.
    const int step = k++ % 80;
    f.views->MouseMove(x0 + 0.01f * v.w * static_cast<float>(step < 40 ? step : 80 - step), y);
    f.window->MakeCurrentAndBind();
    benchmark::DoNotOptimize(f.views->Render());
    Finish();
  }
  if (f.views->reduction() != GuiViews::kDraftReduction || f.views->final_image()) {
    st.SkipWithError("the drag rendered a final image");
  }
  f.views->MouseUp(0, x0, y);
}
BENCHMARK(BM_GuiRenderCameraDragged)
    ->Iterations(kTurn)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The frames after the camera stopped (the still delay passed): the final 3D image (full
// resolution, FXAA), once per interaction. Argument 1: in strips, one a frame, as the window
// renders it (the time is all of them; counter strip_ms: one frame's share); 0: whole.
void BM_GuiRenderFinalImage(benchmark::State& st) {
  Fixture& f = Shared();
  if (!f.ok) return st.SkipWithError(f.error.c_str());
  f.views->ResetCamera();
  f.views->SetStillDelay(0.0);
  f.views->SetFinalInStrips(st.range(0) != 0);
  const int strips = f.views->final_strips();
  double total_ms = 0.0;
  for (auto _ : st) {
    st.PauseTiming();
    Camera3D(f)->Azimuth(kStepDeg);
    f.window->MakeCurrentAndBind();
    f.views->Render();  // The draft.
    Finish();
    st.ResumeTiming();
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < strips; ++k) {
      benchmark::DoNotOptimize(f.views->Render());
      Finish();
    }
    total_ms +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  if (!f.views->final_image()) st.SkipWithError("no final image");
  st.counters["strips"] = strips;
  st.counters["strip_ms"] =
      benchmark::Counter(static_cast<double>(st.iterations()) * strips * 1e-3,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  f.views->SetFinalInStrips(true);
}
BENCHMARK(BM_GuiRenderFinalImage)
    ->Arg(0)
    ->Arg(1)
    ->Iterations(kTurn)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

using Clock = std::chrono::steady_clock;
double MsSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

// The frames after an Update() until the 3D view has drawn its draft: the frame of the rebuild
// renders no view (GuiViews::Render), then one view a frame, the one out of date the longest
// first. Returns the draft's frame time (ms), or -1 if it did not come in five frames (the
// rebuild's, each chart's, the draft's).
double FramesUntilDraft(Fixture& f) {
  for (int k = 0; k < 5; ++k) {
    const auto t = Clock::now();
    f.window->MakeCurrentAndBind();
    benchmark::DoNotOptimize(f.views->Render());
    Finish();
    if (f.views->last_work() == "draft") return MsSince(t);
  }
  return -1.0;
}

// The benchmark loop of a change: `change(i)` makes the i-th change and calls GuiViews::Update
// (counter update_ms), then FramesUntilDraft (counter draft_ms: the draft's frame), per change.
template <typename Change>
void ChangeThenDraft(benchmark::State& st, Fixture& f, Change change) {
  double update_ms = 0.0, draft_ms = 0.0;
  int i = 0;
  for (auto _ : st) {
    const auto t0 = Clock::now();
    change(i++);
    update_ms += MsSince(t0);
    const double draft = FramesUntilDraft(f);
    if (draft < 0) return st.SkipWithError("no draft");
    draft_ms += draft;
  }
  const double changes = static_cast<double>(std::max<int64_t>(1, st.iterations()));
  st.counters["update_ms"] = update_ms / changes;
  st.counters["draft_ms"] = draft_ms / changes;
}

// A new selection (a click in the table; a step with N also frames it, below): GuiViews::Update
// and the frames until the 3D draft shows it.
void SelectionFrames(benchmark::State& st, bool frame_it) {
  Fixture& f = Shared();
  if (!f.ok) return st.SkipWithError(f.error.c_str());
  const int n = static_cast<int>(f.state->session().samples.size());
  ChangeThenDraft(st, f, [&](int i) {
    f.state->selected = i % n;
    f.views->Update(*f.state);
    if (frame_it) f.views->FrameSample(*f.state, f.state->selected);
  });
  f.views->ResetCamera();
}
void BM_GuiRenderSelectionChanged(benchmark::State& st) { SelectionFrames(st, false); }
BENCHMARK(BM_GuiRenderSelectionChanged)->Unit(benchmark::kMillisecond)->UseRealTime();
// A step to the next sample (the N key): the 3D camera frames the selected arc.
void BM_GuiRenderSampleFramed(benchmark::State& st) { SelectionFrames(st, true); }
BENCHMARK(BM_GuiRenderSampleFramed)->Unit(benchmark::kMillisecond)->UseRealTime();

// A new result, as while the r/R slider is held (SetInteractive): every sample's props, both
// charts and the profile follow it, the 3D view draws a draft. Two results of the sample
// session (the default window and r/R in [0.3, 0.9]) alternate. The time is all the frames
// until every view shows the result (the rebuild's, each chart's, the 3D draft's; the charts
// still out of date from the result before render first); counters per result: update_ms
// (GuiViews::Update: building props and charts) and draft_ms (the 3D draft's frame).
void BM_GuiRenderNewResult(benchmark::State& st) {
  Fixture& f = Shared();
  if (!f.ok) return st.SkipWithError(f.error.c_str());
  static std::unique_ptr<AppState> other = [] {
    auto s = AppState::Open(std::string(SPHERECAL_SOURCE_DIR) + "/resources/sample-session", false);
    Decisions d = s->decisions();
    d.window = std::array<double, 2>{0.3, 0.9};
    s->Preview(d);
    s->WaitForSolve();
    return s;
  }();
  other->selected = f.state->selected;
  f.views->SetInteractive(true);
  ChangeThenDraft(st, f, [&](int i) { f.views->Update(i % 2 == 0 ? *other : *f.state); });
  f.views->SetInteractive(false);
  f.views->Update(*f.state);
}
BENCHMARK(BM_GuiRenderNewResult)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_GuiFrameUnchanged(benchmark::State& st) {
  Fixture& f = Shared();
  if (!f.ok) return st.SkipWithError(f.error.c_str());
  f.window->MakeCurrentAndBind();
  f.views->Render(true);
  // Settled after the previous benchmark's changes: one view renders a frame, so this takes a
  // frame for each view still out of date.
  for (int i = 0; i < 40 && !(f.views->last_work() == "blit" && f.views->settled()); ++i) {
    f.views->Render();
  }
  const int renders = f.views->renders();
  for (auto _ : st) {
    f.window->MakeCurrentAndBind();
    benchmark::DoNotOptimize(f.views->Render());
    Finish();
  }
  if (f.views->renders() != renders) st.SkipWithError("an unchanged frame rendered");
}
BENCHMARK(BM_GuiFrameUnchanged)->Unit(benchmark::kMillisecond)->UseRealTime();

// ImGui's draw of the window on the sample session at 1600x1000 (five panels, the status bar,
// the views' captions), nothing changed since the last frame: GuiApp::DrawImGui, to its
// pixels. Argument 1: the panels' backgrounds cleared (the window's default), 0: drawn by
// ImGui. Counter ui_ms: the frame's UI step before it (GuiApp::Frame, ImGui::Render).
void BM_GuiImGuiDraw(benchmark::State& st) {
  std::string error;
  auto window = OffscreenWindow::Create(kWidth, kHeight, &error);
  if (!window) return st.SkipWithError(error.c_str());
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  SetUpImGuiStyle();
  ImGui_ImplOpenGL3_Init("#version 150");
  double ui_ms = 0.0;
  {
    GuiAppOptions ao;
    ao.persist = false;
    ao.measured_frames = false;
    ao.still_delay_s = 0.0;
    ao.final_in_strips = false;
    GuiApp app(window->render_window(), ao);
    app.set_clear_panels(st.range(0) != 0);
    app.Open(std::string(SPHERECAL_SOURCE_DIR) + "/resources/sample-session");
    app.state()->WaitForSolve();
    auto ui_and_vtk = [&] {
      NewHeadlessImGuiFrame(kWidth, kHeight);
      app.Frame(kWidth, kHeight);
      ImGui::Render();
      window->MakeCurrentAndBind();
      app.RenderVtk();
      Finish();
    };
    for (int i = 0; i < 40; ++i) ui_and_vtk();  // Tables and views settled.
    int n = 0;
    for (auto _ : st) {
      st.PauseTiming();
      const auto t = std::chrono::steady_clock::now();
      ui_and_vtk();
      ui_ms +=
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
      ++n;
      st.ResumeTiming();
      app.DrawImGui();
      Finish();
    }
    if (n > 0) ui_ms /= n;
  }
  ImGui_ImplOpenGL3_Shutdown();
  ImGui::DestroyContext();
  st.counters["ui_ms"] = ui_ms;
}
BENCHMARK(BM_GuiImGuiDraw)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace spherecal

int main(int argc, char** argv) {
  spherecal::KeepFreedMemoryForFrames();  // As `spherecal gui` does.
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
