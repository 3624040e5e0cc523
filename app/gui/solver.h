// Runs CalibrateFromArcs off the UI thread. A new request supersedes the running one: the old
// job's cancel flag is set, which stops its solve at the next stage or Ceres iteration
// (CalibrationOptions::cancel), and its thread is joined once it has ended.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <list>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/base_cloud.h"
#include "core/calibration.h"
#include "core/session.h"

namespace spherecal {

struct SolveOutcome {
  std::unique_ptr<CalibrationResult> result;  // Null on error.
  // The base-frame cloud of the result at its hand-eye (core/base_cloud.h), at the decisions'
  // robot accuracy; null on error. Its time is in cloud_milliseconds, not in milliseconds.
  std::shared_ptr<const BaseCloud> cloud;
  double cloud_milliseconds = 0.0;
  std::string error;          // CalibrationError / InputError text.
  double milliseconds = 0.0;  // Wall time of CalibrateFromArcs.
  // Iterations of the refining solver in the solve (not in the r/R window's stability probes).
  int iterations = 0;
};

class BackgroundSolver {
 public:
  BackgroundSolver() = default;
  ~BackgroundSolver();  // Joins every thread.
  BackgroundSolver(const BackgroundSolver&) = delete;
  BackgroundSolver& operator=(const BackgroundSolver&) = delete;

  void Start(std::shared_ptr<const Session> session,
             std::shared_ptr<const std::vector<ArcFit>> arcs, const CalibrationOptions& options);
  // The outcome of the latest request once it has finished (waiting up to wait_ms), else none.
  std::optional<SolveOutcome> Poll(double wait_ms);
  // Abandons the latest request.
  void Cancel();
  bool busy() const { return current_ != nullptr; }
  // Solver iterations of the latest request so far (0 when idle).
  int iterations() const { return current_ ? current_->iterations.load() : 0; }
  double busy_seconds() const;

 private:
  struct Job {
    std::atomic<bool> cancelled{false};
    std::atomic<int> iterations{0};
    std::mutex mutex;
    std::condition_variable finished;
    bool done = false;
    SolveOutcome outcome;
    std::chrono::steady_clock::time_point started;
  };
  void Reap(bool all);

  std::shared_ptr<Job> current_;
  std::list<std::pair<std::shared_ptr<Job>, std::thread>> threads_;
};

}  // namespace spherecal
