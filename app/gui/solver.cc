#include "app/gui/solver.h"

#include <exception>

#include "core/error.h"

namespace spherecal {

BackgroundSolver::~BackgroundSolver() {
  if (current_) current_->cancelled = true;
  Reap(true);
}

void BackgroundSolver::Start(std::shared_ptr<const Session> session,
                             std::shared_ptr<const std::vector<ArcFit>> arcs,
                             const CalibrationOptions& options) {
  Cancel();
  auto job = std::make_shared<Job>();
  job->started = std::chrono::steady_clock::now();
  current_ = job;
  CalibrationOptions job_options = options;
  job_options.cancel = &job->cancelled;  // Cancel() stops the solve at its next iteration.
  job_options.iterations = &job->iterations;
  std::thread thread([job, session, arcs, options = std::move(job_options)] {
    SolveOutcome outcome;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      outcome.result =
          std::make_unique<CalibrationResult>(CalibrateFromArcs(*session, *arcs, options));
    } catch (const SolveCancelled&) {
      outcome.error = "cancelled";
    } catch (const std::exception& e) {
      outcome.error = e.what();
    }
    const auto t1 = std::chrono::steady_clock::now();
    outcome.milliseconds = std::chrono::duration<double, std::milli>(t1 - t0).count();
    if (outcome.result) {
      BaseCloudOptions co;
      co.robot_position_sigma_mm = options.robot_accuracy_mm;
      try {
        outcome.cloud =
            std::make_shared<const BaseCloud>(ComputeBaseCloud(*session, *outcome.result, co));
      } catch (const std::exception&) {  // Not reached: the result is the session's.
      }
      outcome.cloud_milliseconds =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
    }
    outcome.iterations = job->iterations.load();
    std::lock_guard<std::mutex> lock(job->mutex);
    job->outcome = std::move(outcome);
    job->done = true;
    job->finished.notify_all();
  });
  threads_.emplace_back(job, std::move(thread));
  Reap(false);
}

std::optional<SolveOutcome> BackgroundSolver::Poll(double wait_ms) {
  Reap(false);
  if (!current_) return std::nullopt;
  std::unique_lock<std::mutex> lock(current_->mutex);
  if (!current_->done && wait_ms > 0) {
    current_->finished.wait_for(lock, std::chrono::duration<double, std::milli>(wait_ms),
                                [&] { return current_->done; });
  }
  if (!current_->done) return std::nullopt;
  SolveOutcome outcome = std::move(current_->outcome);
  lock.unlock();
  current_ = nullptr;
  Reap(false);
  return outcome;
}

void BackgroundSolver::Cancel() {
  if (current_) current_->cancelled = true;
  current_ = nullptr;
}

double BackgroundSolver::busy_seconds() const {
  if (!current_) return 0.0;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - current_->started)
      .count();
}

void BackgroundSolver::Reap(bool all) {
  for (auto it = threads_.begin(); it != threads_.end();) {
    bool done = all;
    if (!done) {
      std::lock_guard<std::mutex> lock(it->first->mutex);
      done = it->first->done;
    }
    if (done) {
      it->second.join();
      it = threads_.erase(it);
    } else {
      ++it;
    }
  }
}

}  // namespace spherecal
