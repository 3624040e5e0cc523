#include "app/gui/app_state.h"

#include <fcntl.h>
#include <stdio.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <system_error>

#include "core/error.h"
#include "core/session_io.h"

namespace spherecal {
namespace fs = std::filesystem;

std::unique_ptr<AppState> AppState::Open(const fs::path& folder, bool persist,
                                         const SessionReadOptions& read) {
  std::unique_ptr<AppState> s(new AppState());
  auto session = std::make_shared<Session>(ReadSession(folder, read));
  s->arcs_ =
      std::make_shared<const std::vector<ArcFit>>(FitArcs(*session, CalibrationOptions().arc));
  s->session_ = session;
  s->persist_ = persist;
  s->review_ = LoadReview(*session, persist);
  s->committed_ = s->current_ = s->review_.decisions;
  s->StartSolve();
  return s;
}

AppState::~AppState() = default;

int AppState::IndexOf(const std::string& id) const {
  for (size_t i = 0; i < session_->samples.size(); ++i) {
    if (session_->samples[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

void AppState::Preview(const Decisions& d) {
  if (d == current_) return;
  current_ = d;
  StartSolve(true);
}

void AppState::Commit(const Decisions& d) {
  const bool changed = d != current_;
  current_ = d;
  if (d != committed_) {
    undo_.push_back(committed_);
    redo_.clear();
    committed_ = d;
    Save();
  }
  if (changed || live_solve_) StartSolve();
}

std::string DescribeChange(const Decisions& before, const Decisions& after) {
  std::vector<std::string> parts;
  auto window = [](const std::optional<std::array<double, 2>>& w) {
    return w ? "[" + FormatDouble((*w)[0]) + ", " + FormatDouble((*w)[1]) + "]"
             : std::string("none");
  };
  if (before.window != after.window) {
    parts.push_back("r/R window " + window(before.window) + " -> " + window(after.window));
  }
  if (before.method != after.method)
    parts.push_back("method " + MethodName(before.method) + " -> " + MethodName(after.method));
  if (before.estimate_radius != after.estimate_radius) {
    parts.push_back(after.estimate_radius ? "radius estimated" : "radius certified");
  }
  if (before.robust_loss != after.robust_loss ||
      before.robust_scale_sigma != after.robust_scale_sigma) {
    parts.push_back("robust loss changed");
  }
  if (before.robot_accuracy_mm != after.robot_accuracy_mm ||
      before.robot_accuracy_deg != after.robot_accuracy_deg) {
    parts.push_back("robot accuracy " + FormatDouble(after.robot_accuracy_mm) + " mm, " +
                    FormatDouble(after.robot_accuracy_deg) + " deg");
  }
  for (const std::string& id : after.operator_rejected) {
    if (!before.operator_rejected.count(id)) parts.push_back(id + " rejected");
  }
  for (const std::string& id : before.operator_rejected) {
    if (!after.operator_rejected.count(id)) parts.push_back(id + " used again");
  }
  for (const auto& [id, side] : after.side_overrides) {
    const auto it = before.side_overrides.find(id);
    if (it == before.side_overrides.end() || it->second != side) {
      parts.push_back(id + " side " + (side > 0 ? "+" : "-"));
    }
  }
  for (const auto& [id, side] : before.side_overrides) {
    if (!after.side_overrides.count(id)) parts.push_back(id + " side found by the search");
  }
  if (before.target_mm != after.target_mm || before.target_deg != after.target_deg) {
    parts.push_back(after.target_mm > 0 || after.target_deg > 0
                        ? "target " + FormatDouble(after.target_mm) + " mm, " +
                              FormatDouble(after.target_deg) + " deg"
                        : std::string("no target"));
  }
  std::string out;
  for (size_t k = 0; k < parts.size() && k < 4; ++k) out += (k ? "; " : "") + parts[k];
  if (parts.size() > 4) out += "; and " + std::to_string(parts.size() - 4) + " more";
  return out;
}

SampleStatus AppState::DecidedStatus(int i) const {
  const Decisions& d = current_;
  if (i < 0 || i >= static_cast<int>(session_->samples.size())) return SampleStatus::kUsed;
  if (d.operator_rejected.count(session_->samples[i].id)) return SampleStatus::kOperator;
  const ArcFit& arc = (*arcs_)[i];
  if (!arc.ok) return SampleStatus::kFitFailed;
  if (d.window) {
    const double radius = d.estimate_radius && last_good_ && last_good_->ratio_radius_mm > 0
                              ? last_good_->ratio_radius_mm
                              : session_->sphere_radius_mm;
    const double q = arc.radius / radius;
    if (q < (*d.window)[0] || q > (*d.window)[1]) return SampleStatus::kOutsideWindow;
  }
  return SampleStatus::kUsed;
}

int AppState::OutsideWindowCount() const {
  int n = 0;
  for (int i = 0; i < static_cast<int>(session_->samples.size()); ++i) {
    n += DecidedStatus(i) == SampleStatus::kOutsideWindow;
  }
  return n;
}

bool AppState::Undo() {
  if (undo_.empty()) return false;
  redo_.push_back(committed_);
  committed_ = undo_.back();
  undo_.pop_back();
  current_ = committed_;
  Save();
  StartSolve();
  return true;
}

bool AppState::Redo() {
  if (redo_.empty()) return false;
  undo_.push_back(committed_);
  committed_ = redo_.back();
  redo_.pop_back();
  current_ = committed_;
  Save();
  StartSolve();
  return true;
}

void AppState::Save() {
  if (!persist_) return;
  try {
    WriteFileAtomically(ReviewPath(session_->folder), DecisionsToJson(committed_).dump(2) + "\n");
    save_error_.clear();
    ++saves_;
  } catch (const std::exception& e) {
    save_error_ = std::string("cannot save review.json: ") + e.what();
  }
}

void AppState::StartSolve(bool live) {
  std::string error;
  CalibrationOptions options(current_);
  if (live) options.window_probe = 0.0;
  live_solve_ = live;
  if (!options.IsValid(&error)) {
    solver_.Cancel();
    result_.reset();
    change_ = ResultChange();
    solve_error_ = "invalid option: " + error;
    ++generation_;
    return;
  }
  solving_decisions_ = current_;
  solver_.Start(session_, arcs_, options);
}

void AppState::Poll(double wait_ms) {
  std::optional<SolveOutcome> outcome = solver_.Poll(wait_ms);
  if (!outcome) return;
  last_solve_ms_ = outcome->milliseconds;
  last_solve_iterations_ = outcome->iterations;
  solve_error_ = outcome->error;
  result_ = std::move(outcome->result);
  change_ = ResultChange();
  if (result_) {
    last_good_ = result_;
    result_decisions_ = solving_decisions_;
    cloud_ = std::move(outcome->cloud);
    if (baseline_) {
      change_ = CompareResults(*baseline_, *result_);
      change_.decision = DescribeChange(baseline_decisions_, solving_decisions_);
    }
    if (!live_solve_) {
      baseline_ = result_;
      baseline_decisions_ = solving_decisions_;
    }
  }
  ++generation_;
}

void AppState::CancelSolve() { solver_.Cancel(); }

bool AppState::PinA() {
  if (result_ == nullptr) return false;
  pinned_a_ = result_;
  pinned_a_decisions_ = result_decisions_;
  ++pin_generation_;
  return true;
}

void AppState::ClearA() {
  if (pinned_a_ == nullptr) return;
  pinned_a_.reset();
  ++pin_generation_;
}

std::optional<AbComparison> AppState::Comparison() const {
  if (pinned_a_ == nullptr || result_ == nullptr) return std::nullopt;
  return CompareAb(*pinned_a_, pinned_a_decisions_, *result_, result_decisions_);
}

}  // namespace spherecal
