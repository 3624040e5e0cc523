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

namespace {
constexpr const char* kReviewFormat = "spherecal-review/1";
constexpr std::uintmax_t kMaxReviewBytes = 16u << 20;

double Number(const nlohmann::json& j, const char* field) {
  if (!j.is_number())
    throw InputError(std::string("review.json: ") + field + ": expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw InputError(std::string("review.json: ") + field + ": not finite");
  return v;
}
}  // namespace

bool Decisions::operator==(const Decisions& o) const {
  return window == o.window && method == o.method && estimate_radius == o.estimate_radius &&
         robot_accuracy_mm == o.robot_accuracy_mm && robot_accuracy_deg == o.robot_accuracy_deg &&
         robust_loss == o.robust_loss && robust_scale_sigma == o.robust_scale_sigma &&
         rejected == o.rejected && sides == o.sides && target_mm == o.target_mm &&
         target_deg == o.target_deg;
}

CalibrationOptions Decisions::ToOptions() const {
  CalibrationOptions o;
  o.method = method;
  o.window = window;
  o.estimate_radius = estimate_radius;
  o.robot_accuracy_mm = robot_accuracy_mm;
  o.robot_accuracy_deg = robot_accuracy_deg;
  o.robust_loss = robust_loss;
  o.robust_scale_sigma = robust_scale_sigma;
  o.operator_rejected = rejected;
  o.side_overrides = sides;
  o.verdict.target_mm = target_mm;
  o.verdict.target_deg = target_deg;
  return o;
}

nlohmann::json DecisionsToJson(const Decisions& d) {
  nlohmann::json j;
  j["format"] = kReviewFormat;
  j["window"] =
      d.window ? nlohmann::json::array({(*d.window)[0], (*d.window)[1]}) : nlohmann::json(nullptr);
  j["method"] = d.method;
  j["estimate_radius"] = d.estimate_radius;
  j["robot_accuracy"] = {{"mm", d.robot_accuracy_mm}, {"deg", d.robot_accuracy_deg}};
  j["robust_loss"] =
      d.robust_loss.empty() ? nlohmann::json(nullptr) : nlohmann::json(d.robust_loss);
  j["robust_scale_sigma"] =
      d.robust_scale_sigma > 0 ? nlohmann::json(d.robust_scale_sigma) : nlohmann::json(nullptr);
  j["rejected"] = nlohmann::json::array();
  for (const std::string& id : d.rejected) j["rejected"].push_back(id);
  j["sides"] = nlohmann::json::object();
  for (const auto& [id, side] : d.sides) j["sides"][id] = side > 0 ? "+" : "-";
  j["target"] = d.target_mm > 0 || d.target_deg > 0
                    ? nlohmann::json{{"mm", d.target_mm}, {"deg", d.target_deg}}
                    : nlohmann::json(nullptr);
  return j;
}

Decisions DecisionsFromJson(const nlohmann::json& j, const Session& session,
                            std::vector<std::string>* dropped) {
  if (!j.is_object()) throw InputError("review.json: expected an object");
  if (j.value("format", std::string()) != kReviewFormat) {
    throw InputError(std::string("review.json: format: expected \"") + kReviewFormat + "\"");
  }
  Decisions d;
  if (j.contains("window") && !j["window"].is_null()) {
    const auto& w = j["window"];
    if (!w.is_array() || w.size() != 2) throw InputError("review.json: window: expected [lo, hi]");
    d.window = std::array<double, 2>{Number(w[0], "window[0]"), Number(w[1], "window[1]")};
  }
  if (j.contains("method")) {
    if (!j["method"].is_string()) throw InputError("review.json: method: expected a string");
    d.method = j["method"].get<std::string>();
  }
  if (j.contains("estimate_radius")) {
    if (!j["estimate_radius"].is_boolean()) {
      throw InputError("review.json: estimate_radius: expected true or false");
    }
    d.estimate_radius = j["estimate_radius"].get<bool>();
  }
  if (j.contains("robot_accuracy")) {
    const auto& a = j["robot_accuracy"];
    if (!a.is_object()) throw InputError("review.json: robot_accuracy: expected {mm, deg}");
    d.robot_accuracy_mm = Number(a.value("mm", nlohmann::json()), "robot_accuracy.mm");
    d.robot_accuracy_deg = Number(a.value("deg", nlohmann::json()), "robot_accuracy.deg");
  }
  if (j.contains("robust_loss") && !j["robust_loss"].is_null()) {
    if (!j["robust_loss"].is_string()) {
      throw InputError("review.json: robust_loss: expected huber, cauchy, none or null");
    }
    d.robust_loss = j["robust_loss"].get<std::string>();
  }
  if (j.contains("robust_scale_sigma") && !j["robust_scale_sigma"].is_null()) {
    d.robust_scale_sigma = Number(j["robust_scale_sigma"], "robust_scale_sigma");
  }
  if (j.contains("rejected")) {
    const auto& r = j["rejected"];
    if (!r.is_array()) throw InputError("review.json: rejected: expected a list of sample ids");
    for (const auto& id : r) {
      if (!id.is_string()) throw InputError("review.json: rejected: expected sample ids");
      const std::string s = id.get<std::string>();
      bool known = false;
      for (const Sample& x : session.samples) known = known || x.id == s;
      if (known) {
        d.rejected.insert(s);
      } else if (dropped != nullptr) {
        dropped->push_back(s);
      }
    }
  }
  // Version-1 files written before sides and targets existed have neither: both optional.
  if (j.contains("sides") && !j["sides"].is_null()) {
    const auto& m = j["sides"];
    if (!m.is_object()) throw InputError("review.json: sides: expected {\"ID\": \"+\" or \"-\"}");
    for (const auto& [id, v] : m.items()) {
      if (!v.is_string() || (v.get<std::string>() != "+" && v.get<std::string>() != "-")) {
        throw InputError("review.json: sides: " + id + ": expected \"+\" or \"-\"");
      }
      bool known = false;
      for (const Sample& x : session.samples) known = known || x.id == id;
      if (known) {
        d.sides[id] = v.get<std::string>() == "+" ? 1 : -1;
      } else if (dropped != nullptr) {
        dropped->push_back(id);
      }
    }
  }
  if (j.contains("target") && !j["target"].is_null()) {
    const auto& t = j["target"];
    if (!t.is_object()) throw InputError("review.json: target: expected {mm, deg} or null");
    d.target_mm = Number(t.value("mm", nlohmann::json()), "target.mm");
    d.target_deg = Number(t.value("deg", nlohmann::json()), "target.deg");
  }
  // A well-formed file is restored even if its options do not go together (e.g. estimate the
  // radius with the paper method): the Solve panel shows why, the operator changes it.
  return d;
}

fs::path ReviewPath(const fs::path& session_folder) { return session_folder / "review.json"; }

ReviewLoad LoadReview(const Session& session, bool keep_aside) {
  ReviewLoad load;
  const fs::path path = ReviewPath(session.folder);
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    load.message = "no review.json yet: defaults (decisions are saved there as you make them)";
    return load;
  }
  try {
    // session.json's checks: UTF-8, nesting, duplicate keys, numbers in range, the line named.
    SessionReadOptions limits;
    limits.max_session_json_bytes = kMaxReviewBytes;
    const nlohmann::json j = ReadJsonFile(path, limits);
    std::vector<std::string> dropped;
    load.decisions = DecisionsFromJson(j, session, &dropped);
    load.found = true;
    load.message = "restored review.json: " + std::to_string(load.decisions.rejected.size()) +
                   " rejected, method " + load.decisions.method;
    if (!dropped.empty()) {
      load.message +=
          "; ignored " + std::to_string(dropped.size()) + " rejected id(s) not in this session";
    }
  } catch (const InputError& e) {
    load = ReviewLoad();
    load.message = std::string(e.what()) + "; using defaults";
    if (keep_aside) {
      for (int n = 1; n < 10000; ++n) {
        fs::path aside = path;
        aside += ".corrupt-" + std::to_string(n);
        if (fs::exists(fs::symlink_status(aside, ec))) continue;
        // Never over an existing name, even one that appeared since the check.
        if (::renameat2(AT_FDCWD, path.c_str(), AT_FDCWD, aside.c_str(), RENAME_NOREPLACE) != 0) {
          if (errno == EEXIST) continue;
          load.message += "; could not move it aside: " + std::string(std::strerror(errno));
        } else {
          load.kept_aside = aside;
          load.message += "; the file was kept as " + aside.filename().string();
        }
        break;
      }
    }
  }
  return load;
}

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
  CalibrationOptions options = current_.ToOptions();
  if (live) options.window_probe = 0.0;
  live_solve_ = live;
  if (!options.IsValid(&error)) {
    solver_.Cancel();
    result_.reset();
    solve_error_ = "invalid option: " + error;
    ++generation_;
    return;
  }
  solver_.Start(session_, arcs_, options);
}

void AppState::Poll(double wait_ms) {
  std::optional<SolveOutcome> outcome = solver_.Poll(wait_ms);
  if (!outcome) return;
  last_solve_ms_ = outcome->milliseconds;
  solve_error_ = outcome->error;
  result_ = std::move(outcome->result);
  if (result_) last_good_ = result_;
  ++generation_;
}

void AppState::CancelSolve() { solver_.Cancel(); }

}  // namespace spherecal
