// Exports from the window, through the same functions as the CLI: ResultToJson,
// ResultToOpenCvYaml, and BuildReportPage rendered off-screen. Each returns a one-line message
// for the status bar ("wrote ..." or why not). Never writes into the session folder.
#pragma once

#include <functional>
#include <string>

namespace spherecal {

class AppState;

std::string ExportResultJson(const AppState& state, const std::string& path);
std::string ExportOpenCvYaml(const AppState& state, const std::string& path);

// The window's GL context around the off-screen render of the report: released before it (an
// EGL context cannot be made current while the window's GLX context is current on the same
// thread: EGL_BAD_ACCESS) and made current again after it.
struct GlContextSwitch {
  std::function<void()> release;
  std::function<void()> restore;
};

// Renders the 1920x1080 report page, as `spherecal report`. `window_context` may be null (no
// window: the headless path and tests).
std::string ExportReportPng(const AppState& state, const std::string& path,
                            const GlContextSwitch* window_context);

}  // namespace spherecal
