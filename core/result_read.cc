#include "core/result_read.h"

#include <cmath>
#include <map>

#include "core/error.h"
#include "core/evaluation.h"
#include "core/hand_eye.h"
#include "core/import_text.h"
#include "core/methods.h"
#include "core/session_io.h"

namespace spherecal {
namespace {

using nlohmann::json;

class Reader {
 public:
  explicit Reader(const std::string& name) : name_(name) {}

  [[noreturn]] void Fail(const std::string& field, const std::string& what) const {
    throw InputError(name_ + ": " + field + ": " + what);
  }

  const json& Child(const json& parent, const char* key, const std::string& field) const {
    if (!parent.is_object() || !parent.contains(key)) Fail(field, "missing");
    return parent.at(key);
  }

  double Number(const json& v, const std::string& field) const {
    if (!v.is_number()) Fail(field, "expected a number");
    const double x = v.get<double>();
    if (!std::isfinite(x)) Fail(field, "expected a finite number");
    return x;
  }

  Eigen::Vector3d Vec3(const json& v, const std::string& field) const {
    if (!v.is_array() || v.size() != 3) Fail(field, "expected 3 numbers");
    return {Number(v[0], field + "[0]"), Number(v[1], field + "[1]"), Number(v[2], field + "[2]")};
  }

 private:
  std::string name_;
};

}  // namespace

CalibrationResult ResultFromJson(const json& root, const Session& session,
                                 const std::string& display_name, const ArcFitOptions& arc,
                                 bool accept_partial) {
  const Reader in(display_name);
  if (!root.is_object()) in.Fail("(root)", "expected a JSON object");
  const json& format = in.Child(root, "format", "format");
  if (!format.is_string() || format.get<std::string>() != "spherecal-result/1") {
    in.Fail("format", "expected \"spherecal-result/1\"");
  }
  std::string units = session.units;
  if (root.contains("units")) {
    if (!root["units"].is_string() ||
        (root["units"].get<std::string>() != "mm" && root["units"].get<std::string>() != "m")) {
      in.Fail("units", "expected \"mm\" or \"m\"");
    }
    units = root["units"].get<std::string>();
  }
  const double to_mm = units == "m" ? 1000.0 : 1.0;

  CalibrationResult result;
  if (root.contains("method") && root["method"].is_string()) {
    result.method = root["method"].get<std::string>();
  }
  if (root.contains("window") && !root["window"].is_null()) {
    const json& w = root["window"];
    if (!w.is_array() || w.size() != 2) in.Fail("window", "expected null or [LO, HI]");
    result.window =
        std::array<double, 2>{in.Number(w[0], "window[0]"), in.Number(w[1], "window[1]")};
  }

  // Hand-eye.
  const json& he = in.Child(root, "hand_eye", "hand_eye");
  const json& m = in.Child(he, "matrix", "hand_eye.matrix");
  if (!m.is_array() || m.size() != 4) in.Fail("hand_eye.matrix", "expected 4 rows of 4 numbers");
  Eigen::Matrix4d mat;
  for (int i = 0; i < 4; ++i) {
    if (!m[i].is_array() || m[i].size() != 4) {
      in.Fail("hand_eye.matrix", "expected 4 rows of 4 numbers");
    }
    for (int j = 0; j < 4; ++j) {
      mat(i, j) = in.Number(
          m[i][j], "hand_eye.matrix[" + std::to_string(i) + "][" + std::to_string(j) + "]");
    }
  }
  const Eigen::Matrix3d rot = mat.topLeftCorner<3, 3>();
  if ((rot.transpose() * rot - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-4 ||
      rot.determinant() <= 0 ||
      (mat.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    in.Fail("hand_eye.matrix",
            "expected a rigid transform (orthonormal rotation, last row 0 0 0 1)");
  }
  HandEyeSolution& sol = result.solution;
  sol.flange_from_sensor.linear() = Eigen::Quaterniond(rot).normalized().toRotationMatrix();
  sol.flange_from_sensor.translation() = mat.topRightCorner<3, 1>() * to_mm;
  // Absurd values are refused here, before they reach a chart (issue 20 #5: a translation of
  // 1e200 made VTK's tick computation loop): a tool frame and a sphere within 10 km, 1 sigma
  // within 10 km and 360 deg, the radius within 0 and 10 m.
  constexpr double kFar = 1e7;  // mm
  if (!(sol.flange_from_sensor.translation().cwiseAbs().maxCoeff() <= kFar)) {
    in.Fail("hand_eye.matrix", "translation out of range (more than 10 km)");
  }
  if (he.contains("std") && !he["std"].is_null()) {
    result.has_std = true;
    result.std_translation_mm =
        in.Vec3(in.Child(he["std"], "translation", "hand_eye.std.translation"),
                "hand_eye.std.translation") *
        to_mm;
    result.std_rotation_deg =
        in.Vec3(in.Child(he["std"], "rotation_deg", "hand_eye.std.rotation_deg"),
                "hand_eye.std.rotation_deg");
  }

  if (result.has_std && !(result.std_translation_mm.cwiseAbs().maxCoeff() <= kFar &&
                          result.std_rotation_deg.cwiseAbs().maxCoeff() <= 360.0)) {
    in.Fail("hand_eye.std", "out of range (more than 10 km or 360 deg)");
  }

  // Sphere.
  const json& sphere = in.Child(root, "sphere", "sphere");
  sol.sphere_center = in.Vec3(in.Child(sphere, "center", "sphere.center"), "sphere.center") * to_mm;
  sol.sphere_radius =
      in.Number(in.Child(sphere, "radius", "sphere.radius"), "sphere.radius") * to_mm;
  if (!(sol.sphere_radius > 0 && sol.sphere_radius <= 1e4)) {
    in.Fail("sphere.radius", "expected a positive number up to 10 m");
  }
  if (!(sol.sphere_center.cwiseAbs().maxCoeff() <= kFar)) {
    in.Fail("sphere.center", "out of range (more than 10 km)");
  }
  if (sphere.contains("std") && sphere["std"].is_array()) {
    result.std_center_mm = in.Vec3(sphere["std"], "sphere.std") * to_mm;
  }
  if (sphere.contains("radius_std") && sphere["radius_std"].is_number()) {
    result.std_radius_mm = in.Number(sphere["radius_std"], "sphere.radius_std") * to_mm;
  }
  if (root.contains("verdict") && root["verdict"].is_object()) {
    const json& v = root["verdict"];
    const std::string level =
        v.contains("level") && v["level"].is_string() ? v["level"].get<std::string>() : "";
    if (level != "pass" && level != "warn" && level != "fail") {
      in.Fail("verdict.level", "expected \"pass\", \"warn\" or \"fail\"");
    }
    result.verdict.level = level == "pass"   ? VerdictLevel::kPass
                           : level == "warn" ? VerdictLevel::kWarn
                                             : VerdictLevel::kFail;
    if (v.contains("reasons") && v["reasons"].is_array()) {
      for (const json& r : v["reasons"]) {
        if (r.is_string()) result.verdict.reasons.push_back(r.get<std::string>());
      }
    }
  } else {
    result.verdict.level = VerdictLevel::kWarn;
    result.verdict.reasons.push_back(
        "warn: this result has no verdict (written before verdicts "
        "existed); calibrate again for one");
  }
  const MethodInfo* method = FindMethod(result.method);
  result.sigma_includes_robot = method != nullptr && method->calibrated_sigma && result.has_std;
  if (root.contains("diagnostics") && root["diagnostics"].is_object()) {
    const json& d = root["diagnostics"];
    auto number = [&](const char* key, double scale) {
      return d.contains(key) && d[key].is_number() ? d[key].get<double>() * scale : 0.0;
    };
    result.radius_from_data_mm = number("radius_from_data", to_mm);
    result.radius_from_data_sigma_mm = number("radius_from_data_std", to_mm);
    result.robot_sigma_from_data_mm = number("robot_sigma_from_data", to_mm);
    result.chi2 = number("chi2", 1.0);
    result.chi2_dof = number("chi2_dof", 1.0);
    if (d.contains("sigma_includes_robot_error") && d["sigma_includes_robot_error"].is_boolean()) {
      result.sigma_includes_robot = d["sigma_includes_robot_error"].get<bool>();
    }
    if (d.contains("window_shift_sigma") && d["window_shift_sigma"].is_number()) {
      result.window_shift_sigma = d["window_shift_sigma"].get<double>();
    }
    if (d.contains("window_shift") && d["window_shift"].is_string()) {
      result.window_shift = d["window_shift"].get<std::string>();
    }
    if (d.contains("r_over_R_radius") && d["r_over_R_radius"].is_number()) {
      const double r = d["r_over_R_radius"].get<double>() * to_mm;
      if (std::isfinite(r) && r > 0 && r <= 1e4) result.ratio_radius_mm = r;
    }
    if (d.contains("checks") && d["checks"].is_array()) {
      for (const json& c : d["checks"]) {
        if (c.is_string() && result.checks.size() < 16)
          result.checks.push_back(c.get<std::string>());
      }
    }
  }
  if (root.contains("warnings") && root["warnings"].is_array()) {
    for (const json& w : root["warnings"]) {
      if (w.is_string()) result.warnings.push_back(w.get<std::string>());
    }
  }

  // Samples, by id.
  const json& samples = in.Child(root, "samples", "samples");
  if (!samples.is_array()) in.Fail("samples", "expected an array");
  std::map<std::string, const json*> by_id;
  for (size_t k = 0; k < samples.size(); ++k) {
    const std::string field = "samples[" + std::to_string(k) + "]";
    const json& id = in.Child(samples[k], "id", field + ".id");
    if (!id.is_string()) in.Fail(field + ".id", "expected a string");
    const json& status = in.Child(samples[k], "status", field + ".status");
    if (!status.is_string() ||
        (status.get<std::string>() != "used" && status.get<std::string>() != "rejected")) {
      in.Fail(field + ".status", "expected \"used\" or \"rejected\"");
    }
    by_id[id.get<std::string>()] = &samples[k];
  }

  const std::vector<ArcFit> fits = FitArcs(session, arc);
  const std::vector<std::string> inferred =
      EffectiveGroups(session, CalibrationOptions().group_tolerance_deg);
  const size_t n = session.samples.size();
  // r/R against the radius the result took it against (diagnostics.r_over_R_radius); files
  // without it: the estimated radius when the result estimated it, else the certified one.
  const double ratio_radius = result.ratio_radius_mm > 0 ? result.ratio_radius_mm
                              : result.std_radius_mm > 0 ? result.solution.sphere_radius
                                                         : session.sphere_radius_mm;
  result.ratio_radius_mm = ratio_radius;
  result.samples.resize(n);
  std::vector<Eigen::Vector3d> centers(n, Eigen::Vector3d::Zero());
  std::vector<std::string> groups(n);
  std::vector<bool> used(n, false);
  int matched = 0;
  for (size_t i = 0; i < n; ++i) {
    const Sample& s = session.samples[i];
    SampleResult& r = result.samples[i];
    r.id = s.id;
    r.arc = fits[i];
    r.group = inferred[i];
    const auto it = by_id.find(s.id);
    const json* js = it == by_id.end() ? nullptr : it->second;
    if (js != nullptr) {
      ++matched;
      if (js->contains("group") && (*js)["group"].is_string())
        r.group = (*js)["group"].get<std::string>();
      const bool file_used = (*js)["status"].get<std::string>() == "used";
      const std::string reason = js->contains("reason") && (*js)["reason"].is_string()
                                     ? (*js)["reason"].get<std::string>()
                                     : "";
      if (file_used) {
        r.status = SampleStatus::kUsed;
      } else if (reason == "operator") {
        r.status = SampleStatus::kOperator;
      } else if (reason.rfind("r/R", 0) == 0) {
        r.status = SampleStatus::kOutsideWindow;
      } else if (reason.rfind("side ambiguous", 0) == 0 || reason.rfind("outlier", 0) == 0) {
        r.status = SampleStatus::kSolveRejected;
      } else {
        r.status = SampleStatus::kFitFailed;
      }
      r.reason = file_used ? "" : reason;
      if (js->contains("side") && (*js)["side"].is_string()) {
        const std::string side = (*js)["side"].get<std::string>();
        r.side = side == "-" ? -1 : side == "+" ? 1 : 0;
      }
      if (js->contains("side_inferred") && (*js)["side_inferred"].is_boolean()) {
        r.side_inferred = (*js)["side_inferred"].get<bool>();
      }
      if (js->contains("side_from_operator") && (*js)["side_from_operator"].is_boolean()) {
        r.side_from_operator = (*js)["side_from_operator"].get<bool>();
      }
      if (js->contains("side_ambiguous") && (*js)["side_ambiguous"].is_boolean()) {
        r.side_ambiguous = (*js)["side_ambiguous"].get<bool>();
      }
      if (js->contains("influence_sigma") && (*js)["influence_sigma"].is_number()) {
        r.influence_sigma = (*js)["influence_sigma"].get<double>();
      }
      if (js->contains("side_flip_shift_sigma") && (*js)["side_flip_shift_sigma"].is_number()) {
        r.side_flip_shift_sigma = (*js)["side_flip_shift_sigma"].get<double>();
      }
    } else {
      r.status = SampleStatus::kOperator;
      r.reason = "not in " + display_name;
      result.warnings.push_back("sample " + s.id + " is not in " + display_name);
    }
    groups[i] = r.group;
    if (!r.arc.ok) {
      if (r.status == SampleStatus::kUsed) {
        result.warnings.push_back("sample " + s.id + ": used in " + display_name +
                                  " but its arc does not fit now (" + r.arc.reason + ")");
      }
      if (r.status == SampleStatus::kUsed || r.status == SampleStatus::kFitFailed) {
        r.status = SampleStatus::kFitFailed;
        r.reason = r.arc.reason;
      }
      r.side = 0;
      continue;
    }
    r.r_over_R = r.arc.radius / ratio_radius;
    CenterObservation o;
    o.base_from_flange = s.base_from_flange;
    o.circle_center = session.SensorPoint(r.arc.center);
    o.circle_radius = r.arc.radius;
    o.normal_axis = session.NormalAxis();
    if (r.side == 0) {
      // No side in the file: the one the hand-eye predicts.
      const Eigen::Vector3d p =
          (s.base_from_flange * sol.flange_from_sensor).inverse() * sol.sphere_center;
      r.side = p[o.normal_axis] >= 0 ? 1 : -1;
    }
    o.side = r.side;
    r.center_sensor = o.SensorCenter(sol.sphere_radius);
    r.center_base = s.base_from_flange * (sol.flange_from_sensor * r.center_sensor);
    centers[i] = r.center_base;
    used[i] = r.status == SampleStatus::kUsed;
    r.weight = used[i] ? 1.0 : 0.0;
    if (used[i]) ++result.used;
  }
  if (matched == 0 && n > 0) {
    throw InputError(display_name + ": samples: no sample id matches the session's");
  }
  // Another session's result (issue 20 #7): every id must match both ways, unless the caller
  // accepts a partial match (report --force).
  if (!accept_partial && (static_cast<size_t>(matched) != n || by_id.size() != n)) {
    std::string example;
    for (const Sample& smp : session.samples) {
      if (!by_id.count(smp.id)) {
        example = "; '" + import_text::Excerpt(smp.id) + "' is not in it";
        break;
      }
    }
    if (example.empty()) {
      for (const auto& [id, js] : by_id) {
        bool known = false;
        for (const Sample& smp : session.samples) known = known || smp.id == id;
        if (!known) {
          example = "; it has '" + import_text::Excerpt(id) + "', which the session has not";
          break;
        }
      }
    }
    throw InputError(display_name + ": samples: " + std::to_string(matched) + " of " +
                     std::to_string(n) + " sample ids match the session's" + example +
                     " (the result of another session?); pass --force to show it anyway");
  }
  result.groups = ComputeGroupStats(centers, groups, used);
  const std::vector<double> dd = ComputeDeltaD(centers, groups, result.groups);
  for (size_t i = 0; i < n; ++i) result.samples[i].delta_d = result.samples[i].arc.ok ? dd[i] : 0.0;
  result.between_groups = ComputeBetweenGroups(result.groups);
  return result;
}

CalibrationResult ReadResult(const std::filesystem::path& path, const Session& session,
                             const ArcFitOptions& arc, const SessionReadOptions& limits,
                             bool accept_partial) {
  // The same limits and checks as session.json (issue 20 #8: 1e400 was an internal error, a
  // 200 MB file ran out of memory).
  return ResultFromJson(ReadJsonFile(path, limits), session, path.string(), arc, accept_partial);
}

}  // namespace spherecal
