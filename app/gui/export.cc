#include "app/gui/export.h"

#include <ctime>
#include <filesystem>
#include <memory>
#include <system_error>

#include "app/gui/app_state.h"
#include "app/offscreen_window.h"
#include "app/paths.h"
#include "app/report_command.h"
#include "core/result_io.h"
#include "core/session_io.h"
#include "views/report_page.h"

namespace spherecal {

std::string ExportFolderProblem(const std::string& folder) {
  std::error_code ec;
  if (folder.empty()) return "no folder given";
  if (!std::filesystem::is_directory(folder, ec)) {
    return "folder '" + std::filesystem::absolute(folder, ec).lexically_normal().string() +
           "' does not exist";
  }
  return "";
}

namespace {
// What stops `path` from being written, as "not exported: …" (CheckOutputPath's reasons
// without its flag), or empty.
std::string OutputProblem(const AppState& state, const std::string& path) {
  if (state.result() == nullptr) return "nothing to export: no valid solution for these decisions";
  const std::string folder =
      ExportFolderProblem(std::filesystem::path(path).has_parent_path()
                              ? std::filesystem::path(path).parent_path().string()
                              : ".");
  if (!folder.empty()) return "not exported: " + folder + " (\"create\" makes it)";
  try {
    CheckOutputPath(path, state.session().folder, "export");
  } catch (const std::exception& e) {
    std::string what = e.what();
    if (what.rfind("export: ", 0) == 0) what = what.substr(8);
    return "not exported: " + what;
  }
  return "";
}

template <typename Fn>
std::string Guarded(const AppState& state, const std::string& path, Fn&& write) {
  const std::string problem = OutputProblem(state, path);
  if (!problem.empty()) return problem;
  try {
    write();
    return "wrote " + path;
  } catch (const std::exception& e) {
    return std::string("export failed: ") + e.what();
  }
}

// Renders the report page of `result` to `path` in a new off-screen window (EGL, current on
// the calling thread).
void RenderReport(const Session& session, const CalibrationResult& result,
                  const std::string& path) {
  std::string error;
  auto window = OffscreenWindow::Create(1920, 1080, &error);
  if (!window) throw std::runtime_error("cannot create the off-screen renderer: " + error);
  const std::string date = LocalDate();
  ReportInput input;
  input.session = &session;
  input.result = &result;
  input.date = date;
  input.source = "reviewed in spherecal gui";
  const ReportPage page = BuildReportPage(input, window->render_window());
  if (!window->Screenshot(path, &error)) throw std::runtime_error(error);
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

std::string ExportSamplesCsv(const AppState& state, const std::string& path) {
  return Guarded(state, path, [&] {
    WriteFileAtomically(path, ResultToSamplesCsv(state.session(), *state.result()));
  });
}

std::string ExportReportPng(const AppState& state, const std::string& path,
                            const GlContextSwitch* window_context) {
  if (window_context != nullptr && window_context->release) window_context->release();
  std::string message =
      Guarded(state, path, [&] { RenderReport(state.session(), *state.result(), path); });
  if (window_context != nullptr && window_context->restore) window_context->restore();
  return message;
}

ReportExport::~ReportExport() { Wait(); }

void ReportExport::Wait() {
  if (thread_.joinable()) thread_.join();
}

double ReportExport::seconds() const {
  return running()
             ? std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count()
             : 0.0;
}

std::string ReportExport::TakeMessage() {
  if (running()) return "";
  std::lock_guard<std::mutex> lock(mutex_);
  std::string m;
  m.swap(message_);
  return m;
}

std::string ReportExport::Start(const AppState& state, const std::string& path) {
  if (running()) return "the report PNG is still rendering (" + path_ + ")";
  const std::string problem = OutputProblem(state, path);
  if (!problem.empty()) return problem;
  Wait();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    message_.clear();
  }
  path_ = path;
  start_ = std::chrono::steady_clock::now();
  running_ = true;
  // A copy: the window's result may be replaced by the next solve while the page renders.
  auto result = std::make_shared<const CalibrationResult>(*state.result());
  const Session* session = &state.session();
  thread_ = std::thread([this, result, session, path] {
    std::string message;
    try {
      RenderReport(*session, *result, path);
      message = "wrote " + path;
    } catch (const std::exception& e) {
      message = std::string("export failed: ") + e.what();
    }
    last_seconds_ =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      message_ = message;
    }
    running_ = false;
  });
  return "rendering " + path + " …";
}

}  // namespace spherecal
