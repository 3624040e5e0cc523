// Exports from the window, through the same functions as the CLI: ResultToJson,
// ResultToOpenCvYaml, ResultToSamplesCsv, and BuildReportPage rendered off-screen. Each returns a
// one-line message for the status bar ("wrote ..." or why not). Never writes into the session
// folder.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace spherecal {

class AppState;

std::string ExportResultJson(const AppState& state, const std::string& path);
std::string ExportOpenCvYaml(const AppState& state, const std::string& path);
// samples.csv (ResultToSamplesCsv, with the diagnosis column), as `calibrate --samples-csv`.
std::string ExportSamplesCsv(const AppState& state, const std::string& path);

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

// Why `folder` cannot take an export, in one line ("folder '/x' does not exist"), or empty.
std::string ExportFolderProblem(const std::string& folder);

// The report PNG rendered off the UI thread (issue 19 #8: rendering it froze the window for
// 1.2 s): a thread of its own with an EGL context of its own, from a copy of the result. The
// window renders no VTK view while it runs (running()): VTK's text rendering is shared by all
// its windows and not thread-safe; the views show their last images and follow when it is done.
class ReportExport {
 public:
  ReportExport() = default;
  ~ReportExport();  // Waits for a render in progress.
  ReportExport(const ReportExport&) = delete;
  ReportExport& operator=(const ReportExport&) = delete;
  // Starts rendering `state`'s result to `path` (state must outlive the render: Wait() before
  // it goes). Returns the status line: "rendering …", or why not (nothing to export, a folder
  // that does not exist, one rendering already).
  std::string Start(const AppState& state, const std::string& path);
  bool running() const { return running_.load(); }
  double seconds() const;  // Since the start of the render in progress.
  // The last render's time, s (0 before the first).
  double last_seconds() const { return last_seconds_.load(); }
  const std::string& path() const { return path_; }
  // The finished render's message ("wrote …" or why not), once; empty until it finished.
  std::string TakeMessage();
  void Wait();

 private:
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<double> last_seconds_{0.0};
  std::mutex mutex_;
  std::string message_;  // Guarded by mutex_.
  std::string path_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace spherecal
