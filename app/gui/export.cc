#include "app/gui/export.h"

#include <ctime>

#include "app/gui/app_state.h"
#include "app/offscreen_window.h"
#include "app/paths.h"
#include "app/report_command.h"
#include "core/result_io.h"
#include "core/session_io.h"
#include "views/report_page.h"

namespace spherecal {

namespace {
template <typename Fn>
std::string Guarded(const AppState& state, const std::string& path, Fn&& write) {
  if (state.result() == nullptr) return "nothing to export: no valid solution for these decisions";
  try {
    CheckOutputPath(path, state.session().folder, "export");
    write();
    return "wrote " + path;
  } catch (const std::exception& e) {
    return std::string("export failed: ") + e.what();
  }
}
}  // namespace

std::string ExportResultJson(const AppState& state, const std::string& path) {
  return Guarded(state, path, [&] {
    WriteFileAtomically(path, ResultToJson(state.session(), *state.result()).dump(2) + "\n");
  });
}

std::string ExportOpenCvYaml(const AppState& state, const std::string& path) {
  return Guarded(state, path, [&] {
    WriteFileAtomically(path, ResultToOpenCvYaml(state.session(), *state.result()));
  });
}

std::string ExportReportPng(const AppState& state, const std::string& path,
                            const GlContextSwitch* window_context) {
  if (window_context != nullptr && window_context->release) window_context->release();
  std::string message = Guarded(state, path, [&] {
    std::string error;
    auto window = OffscreenWindow::Create(1920, 1080, &error);
    if (!window) throw std::runtime_error("cannot create the off-screen renderer: " + error);
    const std::string date = LocalDate();
    ReportInput input;
    input.session = &state.session();
    input.result = state.result();
    input.date = date;
    input.source = "reviewed in spherecal gui";
    {
      const ReportPage page = BuildReportPage(input, window->render_window());
      if (!window->Screenshot(path, &error)) throw std::runtime_error(error);
    }
  });
  if (window_context != nullptr && window_context->restore) window_context->restore();
  return message;
}

}  // namespace spherecal
