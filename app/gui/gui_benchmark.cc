// The window's VTK step at 1600x1000 on the bundled sample session, off-screen (EGL, llvmpipe
// without a GPU): a render after the camera moved (what a drag costs per frame), a render after
// the selection changed (rebuild + render), and a frame with nothing changed (the cached image,
// one blit). ImGui's share of a frame is measured by the whole-window timings in the README.
//
//   build/release/app/spherecal_gui_benchmark [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include <vtkCamera.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>

#include "app/gui/app_state.h"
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

vtkCamera* Camera3D(const Fixture& f) {
  return f.window->render_window()->GetRenderers()->GetFirstRenderer()->GetActiveCamera();
}

void BM_GuiRenderCameraMoved(benchmark::State& st) {
  Fixture& f = Shared();
  if (!f.ok) return st.SkipWithError(f.error.c_str());
  for (auto _ : st) {
    Camera3D(f)->Azimuth(1.0);
    f.window->MakeCurrentAndBind();
    benchmark::DoNotOptimize(f.views->Render());
  }
}
BENCHMARK(BM_GuiRenderCameraMoved)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_GuiRenderSelectionChanged(benchmark::State& st) {
  Fixture& f = Shared();
  if (!f.ok) return st.SkipWithError(f.error.c_str());
  const int n = static_cast<int>(f.state->session().samples.size());
  int i = 0;
  for (auto _ : st) {
    f.state->selected = (i++) % n;
    f.views->Update(*f.state);
    f.window->MakeCurrentAndBind();
    benchmark::DoNotOptimize(f.views->Render());
  }
}
BENCHMARK(BM_GuiRenderSelectionChanged)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_GuiFrameUnchanged(benchmark::State& st) {
  Fixture& f = Shared();
  if (!f.ok) return st.SkipWithError(f.error.c_str());
  f.window->MakeCurrentAndBind();
  f.views->Render();
  f.views->Render();  // Settled after the previous benchmark's changes.
  const int renders = f.views->renders();
  for (auto _ : st) {
    f.window->MakeCurrentAndBind();
    benchmark::DoNotOptimize(f.views->Render());
  }
  if (f.views->renders() != renders) st.SkipWithError("an unchanged frame rendered");
}
BENCHMARK(BM_GuiFrameUnchanged)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace spherecal

BENCHMARK_MAIN();
