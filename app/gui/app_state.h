// The window's small shared state: the open session, its arc fits (fitted once), the operator's
// decisions (r/R window, method options, rejected samples) with undo/redo, the current result,
// and the selected sample. Every committed decision is written to SESSION/review.json at once
// (atomically), so a crash loses nothing decided before it. No GUI code here: the panels read
// and change this state, the headless screenshot path drives the same object.
#pragma once

#include <array>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/gui/ab_compare.h"
#include "app/gui/result_change.h"
#include "app/gui/solver.h"
#include "core/calibration.h"
#include "core/review_io.h"
#include "core/session.h"
#include "core/session_io.h"

namespace spherecal {

// What changed from `before` to `after`, for the status line: "x03 rejected", "r/R window
// [0.6, 0.92] -> none", "method joint -> eiv", joined by "; " (empty when nothing did).
std::string DescribeChange(const Decisions& before, const Decisions& after);

class AppState {
 public:
  // Reads the session, fits its arcs once and restores review.json. With persist false
  // (screenshots, tests) nothing is ever written. Throws InputError.
  static std::unique_ptr<AppState> Open(const std::filesystem::path& folder, bool persist,
                                        const SessionReadOptions& read = SessionReadOptions());
  ~AppState();

  const Session& session() const { return *session_; }
  const std::vector<ArcFit>& arcs() const { return *arcs_; }
  const ReviewLoad& review() const { return review_; }

  // The decisions in effect (including a live, not yet committed edit such as a dragged slider).
  const Decisions& decisions() const { return current_; }
  // A live edit: recomputes, but neither saves nor makes an undo step.
  void Preview(const Decisions& d);
  // An operator decision: recomputes, becomes one undo step, is saved to review.json at once.
  void Commit(const Decisions& d);
  // Commits the live edit, if any.
  void CommitPreview() { Commit(current_); }
  bool CanUndo() const { return !undo_.empty(); }
  bool CanRedo() const { return !redo_.empty(); }
  bool Undo();
  bool Redo();
  size_t undo_depth() const { return undo_.size(); }

  // Result of the latest finished solve for the current decisions (nullptr while none, or
  // after a CalibrationError).
  const CalibrationResult* result() const { return result_.get(); }
  // The latest successful result, possibly for earlier decisions (what the views keep showing,
  // marked as such, while result() is null after an error); nullptr before the first success.
  const CalibrationResult* last_good() const { return last_good_.get(); }
  // The same, shared: a view that keeps it compares what it drew by identity without a freed
  // result's address coming back as a new one's (the views skip frames while a report renders).
  const std::shared_ptr<const CalibrationResult>& last_good_shared() const { return last_good_; }
  // The base-frame cloud of last_good() at its hand-eye (core/base_cloud.h, computed with the
  // solve); nullptr when there is no result.
  const BaseCloud* cloud() const { return cloud_.get(); }
  const std::shared_ptr<const BaseCloud>& cloud_shared() const { return cloud_; }
  // The CalibrationError / InputError of the last solve; empty when it succeeded.
  const std::string& solve_error() const { return solve_error_; }
  // True when the current decisions have no result: their solve failed (solve_error says why).
  bool failed() const { return result_ == nullptr && !solving() && !solve_error_.empty(); }
  // What the current decisions make of sample i, whether or not they could be solved: rejected
  // by the operator, its arc fit failed, outside the r/R window (r/R against the radius of the
  // last result where it was estimated), else used (kUsed; the solve may still set it aside).
  SampleStatus DecidedStatus(int i) const;
  // The samples the current window leaves out (DecidedStatus kOutsideWindow).
  int OutsideWindowCount() const;
  // True while the result is stale: a solve for the current decisions is running.
  bool solving() const { return solver_.busy(); }
  double solving_seconds() const { return solver_.busy_seconds(); }
  int solving_iterations() const { return solver_.iterations(); }
  double last_solve_ms() const { return last_solve_ms_; }
  // Iterations of the last finished solve (not its window probes).
  int last_solve_iterations() const { return last_solve_iterations_; }
  // Changes every time result() or solve_error() changes (for views that cache).
  unsigned long result_generation() const { return generation_; }
  // What the latest result changed against the result of the decisions before (the last
  // committed ones that solved; a live preview is compared with them too): the decisions, the
  // hand-eye's move in that result's 1 sigma and the inferred sides that changed. Empty
  // (nothing to announce) for the first result, after a failed solve and while none.
  const ResultChange& last_change() const { return change_; }
  // The decisions result() was solved for (the current ones once its solve is picked up).
  const Decisions& result_decisions() const { return result_decisions_; }

  // A/B comparison (issue 19): PinA keeps result() as A (false, nothing changed, while there is
  // none); every later result is B, compared with A by Comparison(). A is kept across undo and
  // redo until ClearA, and is never written to review.json.
  bool PinA();
  void ClearA();
  // The pinned result and the decisions it was solved for; null while none is pinned.
  const CalibrationResult* pinned_a() const { return pinned_a_.get(); }
  const Decisions& pinned_a_decisions() const { return pinned_a_decisions_; }
  // Changes at every PinA and ClearA (for views that overlay A).
  unsigned long pin_generation() const { return pin_generation_; }
  // B (result()) against A; nullopt while either is missing.
  std::optional<AbComparison> Comparison() const;

  // Picks up a finished solve, waiting up to wait_ms for it.
  void Poll(double wait_ms = 0.0);
  void WaitForSolve() { Poll(1e9); }
  // Abandons the running solve (its result will be discarded); the previous result stays.
  void CancelSolve();

  // Where the last save went wrong; empty if it worked.
  const std::string& save_error() const { return save_error_; }
  // Saves of review.json since the session was opened.
  int saves() const { return saves_; }
  bool persist() const { return persist_; }

  // Selected sample, session index, -1 for none.
  int selected = -1;
  // Index of the sample with `id`, -1 if none.
  int IndexOf(const std::string& id) const;

 private:
  AppState() = default;
  // `live`: a preview while a control is dragged, solved without the window's stability check
  // (5 solves instead of 1); the commit that ends the drag solves in full.
  void StartSolve(bool live = false);
  void Save();

  std::shared_ptr<const Session> session_;
  std::shared_ptr<const std::vector<ArcFit>> arcs_;
  ReviewLoad review_;
  bool persist_ = true;
  Decisions committed_, current_;
  std::vector<Decisions> undo_, redo_;
  std::shared_ptr<const CalibrationResult> result_, last_good_;
  std::shared_ptr<const BaseCloud> cloud_;  // last_good_'s.
  // The last committed decisions' result and those decisions (what a new result is compared
  // with), the decisions of the solve running, and what the latest result changed.
  std::shared_ptr<const CalibrationResult> baseline_;
  Decisions baseline_decisions_, solving_decisions_;
  ResultChange change_;
  Decisions result_decisions_;
  std::shared_ptr<const CalibrationResult> pinned_a_;
  Decisions pinned_a_decisions_;
  unsigned long pin_generation_ = 0;
  std::string solve_error_;
  std::string save_error_;
  int saves_ = 0;
  double last_solve_ms_ = 0.0;
  int last_solve_iterations_ = 0;
  bool live_solve_ = false;  // The latest solve started was a live preview's.
  unsigned long generation_ = 0;
  BackgroundSolver solver_;
};

}  // namespace spherecal
