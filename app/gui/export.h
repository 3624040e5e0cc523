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
// `restore_context` (a std::function<void()>*, may be null) makes the window's GL context
// current again after the off-screen render.
std::string ExportReportPng(const AppState& state, const std::string& path, void* restore_context);

}  // namespace spherecal
