#include "core/review_io.h"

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

nlohmann::json DecisionsToJson(const Decisions& d) {
  nlohmann::json j;
  j["format"] = kReviewFormat;
  j["window"] =
      d.window ? nlohmann::json::array({(*d.window)[0], (*d.window)[1]}) : nlohmann::json(nullptr);
  j["method"] = MethodName(d.method);
  j["estimate_radius"] = d.estimate_radius;
  j["robot_accuracy"] = {{"mm", d.robot_accuracy_mm}, {"deg", d.robot_accuracy_deg}};
  j["robust_loss"] =
      d.robust_loss ? nlohmann::json(RobustLossName(*d.robust_loss)) : nlohmann::json(nullptr);
  j["robust_scale_sigma"] =
      d.robust_scale_sigma > 0 ? nlohmann::json(d.robust_scale_sigma) : nlohmann::json(nullptr);
  j["rejected"] = nlohmann::json::array();
  for (const std::string& id : d.operator_rejected) j["rejected"].push_back(id);
  j["sides"] = nlohmann::json::object();
  for (const auto& [id, side] : d.side_overrides) j["sides"][id] = side > 0 ? "+" : "-";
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
    d.method = ParseMethod(j["method"].get<std::string>(), "review.json: method");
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
    d.robust_loss = j["robust_loss"].is_string()
                        ? ParseRobustLoss(j["robust_loss"].get<std::string>())
                        : std::nullopt;
    if (!d.robust_loss) {
      throw InputError("review.json: robust_loss: expected huber, cauchy, none or null");
    }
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
        d.operator_rejected.insert(s);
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
        d.side_overrides[id] = v.get<std::string>() == "+" ? 1 : -1;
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
    // What the file holds, not what follows from it (the window rejects more once solved).
    const Decisions& d = load.decisions;
    load.message =
        "restored review.json: method " + MethodName(d.method) + ", r/R window " +
        (d.window ? "[" + FormatDouble((*d.window)[0]) + ", " + FormatDouble((*d.window)[1]) + "]"
                  : std::string("none")) +
        ", " + std::to_string(d.operator_rejected.size()) + " rejected by the operator, " +
        std::to_string(d.side_overrides.size()) + " side(s) set";
    if (!dropped.empty()) {
      load.message += "; ignored " + std::to_string(dropped.size()) + " id(s) not in this session";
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

// The calibration options of a review.json written by the window (its decisions), so that the
// command line reproduces what the operator saw. Rejected ids the session does not have are an
// error: the file belongs to another session.
CalibrationOptions ReviewOptions(const std::string& path, const Session& session,
                                 const CalibrationOptions& base) {
  SessionReadOptions limits;
  limits.max_session_json_bytes = 1u << 20;
  const nlohmann::json j = ReadJsonFile(path, limits);  // session.json's checks.
  std::vector<std::string> dropped;
  Decisions d;
  try {
    d = DecisionsFromJson(j, session, &dropped);
  } catch (const InputError& e) {
    std::string m = e.what();
    if (m.rfind("review.json: ", 0) == 0) m = m.substr(13);
    throw InputError(path + ": " + m);
  }
  if (!dropped.empty()) {
    throw InputError(path + ": rejected: no sample '" + dropped.front() + "' in " +
                     session.folder.string() + " (a review.json of another session?)");
  }
  CalibrationOptions o = base;
  static_cast<Decisions&>(o) = d;
  return o;
}

}  // namespace spherecal
