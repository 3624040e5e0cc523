#include "core/result_io.h"

#include <cmath>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "core/diagnosis.h"
#include "core/session_io.h"

namespace spherecal {
namespace {

using nlohmann::json;

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

// A finite number, or null.
json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json Vec(const Eigen::Vector3d& v, double scale = 1.0) {
  return json::array({Num(v[0] * scale), Num(v[1] * scale), Num(v[2] * scale)});
}

json Values(const std::vector<double>& values) {
  json a = json::array();
  for (double v : values) a.push_back(Num(v));
  return a;
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

}  // namespace

json ResultToJson(const Session& session, const CalibrationResult& result) {
  const double to_mm = session.LengthToMm();
  const double s = 1.0 / to_mm;
  const Eigen::Isometry3d& he = result.solution.flange_from_sensor;
  json matrix = json::array();
  for (int i = 0; i < 4; ++i) {
    json row = json::array();
    for (int j = 0; j < 4; ++j) row.push_back(Num(j == 3 && i < 3 ? he(i, j) * s : he(i, j)));
    matrix.push_back(row);
  }
  Eigen::Quaterniond q(he.linear());
  if (q.w() < 0) q.coeffs() *= -1.0;
  json conventions = json::object();
  for (PoseConvention c : AllPoseConventions()) {
    conventions[PoseConventionName(c)] = Values(ValuesFromPose(c, he, to_mm));
  }
  json hand_eye = {
      {"matrix", matrix},
      {"translation", Vec(he.translation(), s)},
      {"quat_wxyz", {Num(q.w()), Num(q.x()), Num(q.y()), Num(q.z())}},
      {"conventions", conventions},
  };
  json sphere = {{"center", Vec(result.solution.sphere_center, s)},
                 {"radius", Num(result.solution.sphere_radius * s)}};
  if (result.has_std) {
    hand_eye["std"] = {{"translation", Vec(result.std_translation_mm, s)},
                       {"rotation_deg", Vec(result.std_rotation_deg)}};
    sphere["std"] = Vec(result.std_center_mm, s);
    if (result.std_radius_mm > 0) sphere["radius_std"] = Num(result.std_radius_mm * s);
  } else {
    hand_eye["std"] = nullptr;
  }
  // The covariance of [hand-eye rotation vector about the flange axes (deg), translation
  // (units), sphere centre (units)] with its correlations, for `spherecal verify`.
  json covariance = nullptr;
  const Eigen::MatrixXd& cov = result.solution.covariance;
  if (result.has_std && cov.rows() >= 9 && cov.cols() >= 9 && cov.topLeftCorner(9, 9).allFinite()) {
    json rows = json::array();
    for (int i = 0; i < 9; ++i) {
      json row = json::array();
      for (int j = 0; j < 9; ++j) {
        row.push_back(Num(cov(i, j) * (i < 3 ? kRadToDeg : s) * (j < 3 ? kRadToDeg : s)));
      }
      rows.push_back(row);
    }
    covariance = {{"order", {"rx_deg", "ry_deg", "rz_deg", "tx", "ty", "tz", "cx", "cy", "cz"}},
                  {"matrix", rows}};
  }
  json samples = json::array();
  for (const SampleResult& r : result.samples) {
    const bool arc = r.arc.ok;
    json js = {
        {"id", r.id},
        {"group", r.group},
        {"status", SampleStatusName(r.status)},
        {"reason", r.reason.empty() ? json(nullptr) : json(r.reason)},
        {"points", r.arc.points},
        {"arc_points", r.arc.arc_points},
        {"r", arc ? Num(r.arc.radius * s) : json(nullptr)},
        {"r_over_R", arc ? Num(r.r_over_R) : json(nullptr)},
        {"side", arc ? json(r.side > 0 ? "+" : "-") : json(nullptr)},
        {"side_inferred", r.side_inferred},
        {"fit_rms", arc ? Num(r.arc.rms * s) : json(nullptr)},
        {"arc_span_deg", arc ? Num(r.arc.span_deg) : json(nullptr)},
        {"center_sensor", arc ? Vec(r.center_sensor, s) : json(nullptr)},
        {"center_base", arc ? Vec(r.center_base, s) : json(nullptr)},
        {"delta_d", arc ? Num(r.delta_d * s) : json(nullptr)},
        {"weight", Num(r.weight)},
        {"influence_sigma",
         r.status == SampleStatus::kUsed ? Num(r.influence_sigma) : json(nullptr)},
        {"side_from_operator", r.side_from_operator},
        {"side_ambiguous", r.side_ambiguous},
        {"side_flip_shift_sigma", arc ? Num(r.side_flip_shift_sigma) : json(nullptr)},
    };
    samples.push_back(js);
  }
  json groups = json::array();
  for (const GroupStats& g : result.groups) {
    groups.push_back({{"name", g.name},
                      {"used", g.used},
                      {"mean", g.used > 0 ? Vec(g.mean, s) : json(nullptr)},
                      {"sigma", g.used > 1 ? Num(g.sigma * s) : json(nullptr)}});
  }
  json between = json::array();
  for (const BetweenGroups& b : result.between_groups) {
    between.push_back({{"a", b.a}, {"b", b.b}, {"delta_d", Num(b.delta_d * s)}});
  }
  std::string session_name = session.folder.filename().string();
  if (session_name.empty()) session_name = session.folder.parent_path().filename().string();
  json root = {
      {"format", "spherecal-result/1"},
      {"verdict",
       {{"level", VerdictLevelName(result.verdict.level)}, {"reasons", result.verdict.reasons}}},
      {"session", session_name},
      {"session_name", session.name},
      {"method", result.method},
      {"units", session.units},
      {"pose_convention", PoseConventionName(session.convention)},
      {"profile_axes",
       {std::string(1, "xyz"[session.profile_axes[0]]),
        std::string(1, "xyz"[session.profile_axes[1]])}},
      {"hand_eye", hand_eye},
      {"sphere", sphere},
      {"covariance", covariance},
      {"window",
       result.window ? json::array({(*result.window)[0], (*result.window)[1]}) : json(nullptr)},
      {"samples", samples},
      {"groups", groups},
      {"between_groups", between},
      {"warnings", result.warnings},
      {"solver",
       {{"iterations", result.solution.iterations},
        {"condition_number", result.solution.condition_number > 0
                                 ? Num(result.solution.condition_number)
                                 : json(nullptr)},
        {"robot_sigma_over_prior", Num(result.solution.variance_factor)}}},
      {"diagnostics",
       {{"radius_from_data", result.radius_from_data_sigma_mm > 0
                                 ? Num(result.radius_from_data_mm * s)
                                 : json(nullptr)},
        {"radius_from_data_std", result.radius_from_data_sigma_mm > 0
                                     ? Num(result.radius_from_data_sigma_mm * s)
                                     : json(nullptr)},
        {"robot_sigma_from_data", Num(result.robot_sigma_from_data_mm * s)},
        {"chi2", Num(result.chi2)},
        {"chi2_dof", Num(result.chi2_dof)},
        {"sigma_includes_robot_error", result.sigma_includes_robot},
        {"window_shift_sigma",
         result.window_shift_sigma >= 0 ? Num(result.window_shift_sigma) : json(nullptr)},
        {"window_shift", result.window_shift},
        {"checks", result.checks},
        {"r_over_R_radius",
         result.ratio_radius_mm > 0 ? Num(result.ratio_radius_mm * s) : json(nullptr)}}},
      {"used", result.used},
  };
  return root;
}

std::string ResultToOpenCvYaml(const Session& session, const CalibrationResult& result) {
  const double s = 1.0 / session.LengthToMm();
  const Eigen::Isometry3d& he = result.solution.flange_from_sensor;
  cv::Mat r, t, c;
  cv::eigen2cv(Eigen::Matrix3d(he.linear()), r);
  cv::eigen2cv(Eigen::Vector3d(he.translation() * s), t);
  cv::eigen2cv(Eigen::Vector3d(result.solution.sphere_center * s), c);
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs.writeComment(
      "spherecal hand-eye: sensor (\"cam\") to flange (\"gripper\"), as cv::calibrateHandEye "
      "returns it: p_flange = R_cam2gripper * p_sensor + t_cam2gripper");
  fs << "R_cam2gripper" << r;
  fs << "t_cam2gripper" << t;
  fs << "units" << session.units;
  fs << "method" << result.method;
  fs << "sphere_center_base" << c;
  fs << "sphere_radius" << result.solution.sphere_radius * s;
  if (result.has_std) {
    cv::Mat st, sr;
    cv::eigen2cv(Eigen::Vector3d(result.std_translation_mm * s), st);
    cv::eigen2cv(result.std_rotation_deg, sr);
    fs << "t_cam2gripper_std" << st;
    fs << "rotation_std_deg" << sr;
  }
  return fs.releaseAndGetString();
}

std::string ResultToSamplesCsv(const Session& session, const CalibrationResult& result) {
  const double s = 1.0 / session.LengthToMm();
  const std::string u = session.units;
  std::ostringstream out;
  out << "id,group,status,reason,points,arc_points,r_" << u
      << ",r_over_R,side,side_inferred,fit_rms_" << u << ",arc_span_deg,center_sensor_x_" << u
      << ",center_sensor_y_" << u << ",center_sensor_z_" << u << ",center_base_x_" << u
      << ",center_base_y_" << u << ",center_base_z_" << u << ",delta_d_" << u
      << ",influence_sigma,diagnosis\n";
  auto num = [](double v) { return std::isfinite(v) ? FormatDouble(v) : std::string(); };
  // The diagnosis (core/diagnosis.h), always quoted: it holds commas, and UTF-8.
  const std::vector<SampleDiagnosis> diagnoses = DiagnoseSamples(session, result);
  auto quoted = [](const std::string& text) {
    std::string q = "\"";
    for (char c : text) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  };
  for (size_t i = 0; i < result.samples.size(); ++i) {
    const SampleResult& r = result.samples[i];
    out << CsvField(r.id) << "," << CsvField(r.group) << "," << SampleStatusName(r.status) << ","
        << CsvField(r.reason) << "," << r.arc.points << "," << r.arc.arc_points << ",";
    if (r.arc.ok) {
      out << num(r.arc.radius * s) << "," << num(r.r_over_R) << "," << (r.side > 0 ? "+" : "-")
          << "," << (r.side_inferred ? "yes" : "no") << "," << num(r.arc.rms * s) << ","
          << num(r.arc.span_deg);
      for (int k = 0; k < 3; ++k) out << "," << num(r.center_sensor[k] * s);
      for (int k = 0; k < 3; ++k) out << "," << num(r.center_base[k] * s);
      out << "," << num(r.delta_d * s) << ","
          << (r.status == SampleStatus::kUsed ? num(r.influence_sigma) : std::string());
    } else {
      out << ",,,,,,,,,,,,,";
    }
    out << "," << quoted(i < diagnoses.size() ? diagnoses[i].text : std::string()) << "\n";
  }
  return out.str();
}

}  // namespace spherecal
