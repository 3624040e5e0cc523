#include "core/verify.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

#include <ceres/ceres.h>
#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "core/calibration.h"
#include "core/cost_functions.h"
#include "core/error.h"
#include "core/hand_eye.h"
#include "core/refine.h"
#include "core/verdict.h"

namespace spherecal {
namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix9d = Eigen::Matrix<double, 9, 9>;
using Vector6d = Eigen::Matrix<double, 6, 1>;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::string Fmt(const char* format, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), format, a, b, c, d);
  return buf;
}

// One pose's sphere centre under a hand-eye, for one side: x = R_m (R0 p + t0) + T_m, its
// Jacobian in [w, T] (w about the flange axes) and its covariance (arc fit, propagated, plus the
// robot's position error and its orientation error acting on the lever arm, as SolveEiv's).
struct Centre {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 3, 6> j = Eigen::Matrix<double, 3, 6>::Zero();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d w = Eigen::Matrix3d::Identity();  // cov^-1.
};

Centre CentreOf(const CenterObservation& o, const Eigen::Isometry3d& flange_from_sensor,
                double radius, double sigma_pos, double sigma_rot) {
  Centre c;
  const Eigen::Matrix3d& rm = o.base_from_flange.linear();
  const Eigen::Matrix3d& r0 = flange_from_sensor.linear();
  const Eigen::Vector3d rp = r0 * o.SensorCenter(radius);
  const Eigen::Vector3d lever = rp + flange_from_sensor.translation();
  c.x = rm * lever + o.base_from_flange.translation();
  c.j.leftCols<3>() = -rm * Skew(rp);
  c.j.rightCols<3>() = rm;
  const Eigen::Matrix3d sensor =
      rm * r0 * o.SensorCenterCovariance(radius) * r0.transpose() * rm.transpose();
  c.cov = sensor + Eigen::Matrix3d::Identity() * (sigma_pos * sigma_pos) +
          sigma_rot * sigma_rot * rm * Skew(lever) * Skew(lever).transpose() * rm.transpose();
  c.w = c.cov.inverse();
  return c;
}

// The linear test of the centres under the reference: min over the reference's error
// eps = [delta_w, delta_T, delta_c] = L u (Sigma_ref = L L^T) and, when the sphere is free, a
// move dc of its centre, of
//   sum_i |x_i - c_ref + [J_i, -I] L u - dc|^2_{W_i} + |u|^2,
// which is chi^2 with 3n degrees of freedom (3n - 3 with dc) when nothing has moved. For a
// move m of the hand-eye the residuals shift by J_i m; the chi^2 then grows by m^T S m, S the
// information of m with u and dc eliminated (the sensitivity).
struct LinearTest {
  double chi2 = 0.0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // c_ref + L_c u + dc.
  std::vector<double> z;                             // Per pose: its term of the sum.
  Matrix6d sensitivity = Matrix6d::Zero();           // S.
};

LinearTest TestCentres(const std::vector<const Centre*>& centres, const Eigen::Vector3d& c_ref,
                       const Eigen::Matrix<double, 9, Eigen::Dynamic>& l, bool sphere_free,
                       bool with_sensitivity) {
  const int k = static_cast<int>(l.cols());
  const int m = k + (sphere_free ? 3 : 0);
  // Unknowns [u, dc], and for the sensitivity the move m in front: [m, u, dc].
  const int full = 6 + m;
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(full, full);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(m);
  g.block(6, 6, k, k).setIdentity();
  for (const Centre* c : centres) {
    Eigen::MatrixXd a(3, full);
    Eigen::Matrix<double, 3, 9> je;
    je << c->j, -Eigen::Matrix3d::Identity();
    a.leftCols<6>() = c->j;
    a.block(0, 6, 3, k) = je * l;
    if (sphere_free) a.rightCols<3>() = -Eigen::Matrix3d::Identity();
    g += a.transpose() * c->w * a;
    b -= a.rightCols(m).transpose() * c->w * (c->x - c_ref);
  }
  const Eigen::MatrixXd gzz = g.bottomRightCorner(m, m);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(gzz);
  const Eigen::VectorXd theta = ldlt.solve(b);
  LinearTest t;
  const Eigen::VectorXd eps = l * theta.head(k);
  t.centre = c_ref + eps.tail<3>() +
             (sphere_free ? Eigen::Vector3d(theta.tail<3>()) : Eigen::Vector3d::Zero());
  t.chi2 = theta.head(k).squaredNorm();
  for (const Centre* c : centres) {
    const Eigen::Vector3d r = c->x + c->j * eps.head<6>() - t.centre;
    t.z.push_back(r.dot(c->w * r));
    t.chi2 += t.z.back();
  }
  if (with_sensitivity) {
    const Eigen::MatrixXd gzm = g.bottomLeftCorner(m, 6);
    t.sensitivity = g.topLeftCorner<6, 6>() - gzm.transpose() * ldlt.solve(gzm);
  }
  return t;
}

// L with L L^T = cov, over the directions cov has (eigenvalues above a floor).
Eigen::Matrix<double, 9, Eigen::Dynamic> SquareRoot(const Matrix9d& cov) {
  const Eigen::SelfAdjointEigenSolver<Matrix9d> eig(cov);
  std::vector<int> keep;
  for (int i = 0; i < 9; ++i) {
    if (eig.eigenvalues()[i] > 1e-18) keep.push_back(i);
  }
  Eigen::Matrix<double, 9, Eigen::Dynamic> l(9, static_cast<int>(keep.size()));
  for (size_t c = 0; c < keep.size(); ++c) {
    l.col(static_cast<int>(c)) =
        eig.eigenvectors().col(keep[c]) * std::sqrt(eig.eigenvalues()[keep[c]]);
  }
  return l;
}

Eigen::Matrix3d Whiten(const Eigen::Matrix3d& cov) {
  return Eigen::LLT<Eigen::Matrix3d>(cov.inverse()).matrixU();
}

const nlohmann::json& Field(const nlohmann::json& obj, const char* key, const std::string& where) {
  if (!obj.is_object() || !obj.contains(key)) {
    throw InputError(where + ": missing field '" + key + "'");
  }
  return obj.at(key);
}

double Number(const nlohmann::json& v, const std::string& where) {
  if (!v.is_number() || !std::isfinite(v.get<double>())) {
    throw InputError(where + ": expected a number");
  }
  return v.get<double>();
}

}  // namespace

std::string VerifyLevelName(VerifyLevel level) {
  switch (level) {
    case VerifyLevel::kStillValid:
      return "still valid";
    case VerifyLevel::kMoved:
      return "moved";
    case VerifyLevel::kInconclusive:
      return "inconclusive";
  }
  return "inconclusive";
}

bool VerifyOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(robot_accuracy_mm > 0 && robot_accuracy_mm <= 100 && robot_accuracy_deg > 0 &&
        robot_accuracy_deg <= 10)) {
    return fail("robot accuracy: expected 0 < mm <= 100 and 0 < deg <= 10");
  }
  if (!(false_alarm > 0 && false_alarm < 0.5)) {
    return fail("false-alarm level: expected a probability in (0, 0.5)");
  }
  if (!(power > 0 && power < 1)) return fail("power: expected a probability in (0, 1)");
  if (!(resolution_mm > 0 && resolution_deg > 0 && std::isfinite(resolution_mm) &&
        std::isfinite(resolution_deg))) {
    return fail("resolution: expected positive mm and deg");
  }
  if (!(change_prior_mm > 0 && change_prior_deg > 0 && change_prior_mm <= 1000 &&
        change_prior_deg <= 90)) {
    return fail("change prior: expected 0 < mm <= 1000 and 0 < deg <= 90");
  }
  for (const auto& [id, side] : side_overrides) {
    if (side != 1 && side != -1) return fail("side of " + id + ": expected + or -");
  }
  if (!refine.IsValid(error)) return false;
  return true;
}

ReferenceHandEye ReadReferenceResult(const std::filesystem::path& path, const Session& session,
                                     const SessionReadOptions& limits) {
  ReferenceHandEye ref = ReferenceFromJson(ReadJsonFile(path, limits), session, path.string());
  return ref;
}

ResultHandEye ReadResultHandEye(const nlohmann::json& root, const std::string& file) {
  if (!root.is_object()) throw InputError(file + ": expected a JSON object (a result.json)");
  const nlohmann::json& format = Field(root, "format", file);
  if (!format.is_string() || format.get<std::string>() != "spherecal-result/1") {
    throw InputError(file +
                     ": format: expected \"spherecal-result/1\" (a result.json of "
                     "spherecal calibrate)");
  }
  const nlohmann::json& units = Field(root, "units", file);
  if (!units.is_string() || (units != "mm" && units != "m")) {
    throw InputError(file + ": units: expected \"mm\" or \"m\"");
  }
  ResultHandEye out;
  out.units = units.get<std::string>();
  const double to_mm = out.units == "m" ? 1000.0 : 1.0;
  if (root.contains("pose_convention")) {
    const nlohmann::json& pc = root.at("pose_convention");
    if (!pc.is_string() || !ParsePoseConvention(pc.get<std::string>())) {
      throw InputError(file + ": pose_convention: expected a pose convention name");
    }
    out.convention = pc.get<std::string>();
  }
  if (root.contains("profile_axes")) {
    const nlohmann::json& pa = root.at("profile_axes");
    auto axis = [&](const nlohmann::json& v) {
      if (!v.is_string() || v.get<std::string>().size() != 1 ||
          std::string("xyz").find(v.get<std::string>()[0]) == std::string::npos) {
        throw InputError(file + ": profile_axes: expected two of \"x\", \"y\", \"z\"");
      }
      return static_cast<int>(std::string("xyz").find(v.get<std::string>()[0]));
    };
    if (!pa.is_array() || pa.size() != 2) {
      throw InputError(file + ": profile_axes: expected two of \"x\", \"y\", \"z\"");
    }
    out.profile_axes = std::array<int, 2>{axis(pa[0]), axis(pa[1])};
  }
  const nlohmann::json& he = Field(root, "hand_eye", file);
  const nlohmann::json& matrix = Field(he, "matrix", file + ": hand_eye");
  Eigen::Matrix4d m;
  if (!matrix.is_array() || matrix.size() != 4) {
    throw InputError(file + ": hand_eye.matrix: expected 4 rows of 4 numbers");
  }
  for (int r = 0; r < 4; ++r) {
    if (!matrix[r].is_array() || matrix[r].size() != 4) {
      throw InputError(file + ": hand_eye.matrix: expected 4 rows of 4 numbers");
    }
    for (int c = 0; c < 4; ++c) {
      m(r, c) = Number(matrix[r][c], file + ": hand_eye.matrix[" + std::to_string(r) + "][" +
                                         std::to_string(c) + "]");
    }
  }
  const Eigen::Matrix3d rot = m.topLeftCorner<3, 3>();
  const bool last_row =
      m.row(3).head<3>().cwiseAbs().maxCoeff() <= 1e-9 && std::abs(m(3, 3) - 1.0) <= 1e-9;
  if (!last_row ||
      (rot.transpose() * rot - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
      rot.determinant() < 0) {
    throw InputError(file +
                     ": hand_eye.matrix: expected a rigid transform (an orthonormal "
                     "rotation, last row 0 0 0 1)");
  }
  if (!((m.topRightCorner<3, 1>() * to_mm).cwiseAbs().maxCoeff() <= 1e7)) {
    throw InputError(file + ": hand_eye.matrix: a translation beyond 10 km");
  }
  out.flange_from_sensor.linear() = Eigen::Quaterniond(rot).normalized().toRotationMatrix();
  out.flange_from_sensor.translation() = m.topRightCorner<3, 1>() * to_mm;
  return out;
}

ReferenceHandEye ReferenceFromJson(const nlohmann::json& root, const Session& session,
                                   const std::string& file) {
  const ResultHandEye he_read = ReadResultHandEye(root, file);
  if (he_read.units != session.units) {
    throw InputError(file + ": units: the result is in " + he_read.units + " but the session in " +
                     session.units +
                     "; record the check in the calibration's units, or give the hand-eye "
                     "with --tcp and --units");
  }
  if (!he_read.convention.empty() && he_read.convention != PoseConventionName(session.convention)) {
    throw InputError(file + ": pose_convention: the result's is '" + he_read.convention +
                     "' but the session's '" + PoseConventionName(session.convention) +
                     "'; record the check with the calibration's program, or give the "
                     "hand-eye with --tcp and --convention");
  }
  if (he_read.profile_axes && *he_read.profile_axes != session.profile_axes) {
    throw InputError(file +
                     ": profile_axes: the result's sensor axes are not the session's; the "
                     "hand-eye would be applied to the wrong axes: record the check with the "
                     "calibration's profile_axes");
  }
  const double to_mm = session.LengthToMm();
  const nlohmann::json& he = root.at("hand_eye");
  ReferenceHandEye ref;
  ref.flange_from_sensor = he_read.flange_from_sensor;
  const std::string method = root.contains("method") && root["method"].is_string()
                                 ? root["method"].get<std::string>()
                                 : "";
  ref.source =
      std::filesystem::path(file).filename().string() + (method.empty() ? "" : " (" + method + ")");
  // The sphere (optional: a hand-eye alone is checked with the centre free).
  const nlohmann::json* sphere =
      root.contains("sphere") && root["sphere"].is_object() ? &root["sphere"] : nullptr;
  if (root.contains("sphere") && !root["sphere"].is_object() && !root["sphere"].is_null()) {
    throw InputError(file + ": sphere: expected an object");
  }
  if (sphere && sphere->contains("center") && !(*sphere)["center"].is_null()) {
    const nlohmann::json& c = (*sphere)["center"];
    if (!c.is_array() || c.size() != 3) {
      throw InputError(file + ": sphere.center: expected 3 numbers");
    }
    for (int k = 0; k < 3; ++k) {
      ref.sphere_center[k] = Number(c[k], file + ": sphere.center") * to_mm;
    }
    if (!(ref.sphere_center.cwiseAbs().maxCoeff() <= 1e7)) {
      throw InputError(file + ": sphere.center: beyond 10 km");
    }
    ref.has_sphere = true;
  }
  if (root.contains("covariance") && !root["covariance"].is_null() &&
      !root["covariance"].is_object()) {
    throw InputError(file + ": covariance: expected an object with a 9x9 matrix");
  }
  if (root.contains("covariance") && root["covariance"].is_object()) {
    const nlohmann::json& cm = Field(root["covariance"], "matrix", file + ": covariance");
    const std::string what = file + ": covariance.matrix: expected 9 rows of 9 numbers";
    if (!cm.is_array() || cm.size() != 9) throw InputError(what);
    for (int r = 0; r < 9; ++r) {
      if (!cm[r].is_array() || cm[r].size() != 9) throw InputError(what);
      for (int c = 0; c < 9; ++c) {
        ref.covariance(r, c) = Number(cm[r][c], file + ": covariance.matrix[" + std::to_string(r) +
                                                    "][" + std::to_string(c) + "]") *
                               (r < 3 ? kDeg : to_mm) * (c < 3 ? kDeg : to_mm);
      }
    }
    ref.covariance = 0.5 * (ref.covariance + ref.covariance.transpose()).eval();
    // At most (10 km)^2 and (360 deg)^2: beyond, the numbers are not a calibration's.
    for (int k = 0; k < 9; ++k) {
      const double limit = k < 3 ? std::pow(360.0 * kDeg, 2) : 1e14;
      if (!(std::abs(ref.covariance(k, k)) <= limit) || !ref.covariance.allFinite()) {
        throw InputError(file +
                         ": covariance.matrix: expected a covariance (finite, at most "
                         "(360 deg)^2 and (10 km)^2 on the diagonal)");
      }
    }
    const Eigen::SelfAdjointEigenSolver<Matrix9d> eig(ref.covariance);
    if (eig.eigenvalues().minCoeff() < -1e-9 * std::max(1e-12, eig.eigenvalues().maxCoeff())) {
      throw InputError(file +
                       ": covariance.matrix: expected a covariance (symmetric, positive "
                       "semi-definite)");
    }
  } else {
    if (he.contains("std") && !he["std"].is_null() && !he["std"].is_object()) {
      throw InputError(file + ": hand_eye.std: expected translation and rotation_deg");
    }
    if (he.contains("std") && he["std"].is_object()) {
      const nlohmann::json& st = he["std"];
      const nlohmann::json& t = Field(st, "translation", file + ": hand_eye.std");
      const nlohmann::json& r = Field(st, "rotation_deg", file + ": hand_eye.std");
      if (!t.is_array() || t.size() != 3 || !r.is_array() || r.size() != 3) {
        throw InputError(file +
                         ": hand_eye.std: expected translation and rotation_deg of 3 "
                         "numbers");
      }
      for (int k = 0; k < 3; ++k) {
        const double sr = Number(r[k], file + ": hand_eye.std.rotation_deg") * kDeg;
        const double stt = Number(t[k], file + ": hand_eye.std.translation") * to_mm;
        if (!(sr >= 0 && sr <= 360.0 * kDeg && stt >= 0 && stt <= 1e7)) {
          throw InputError(file + ": hand_eye.std: expected sigmas of 0 to 360 deg and 10 km");
        }
        ref.covariance(k, k) = sr * sr;
        ref.covariance(3 + k, 3 + k) = stt * stt;
      }
    }
    if (sphere && sphere->contains("std") && (*sphere)["std"].is_array() &&
        (*sphere)["std"].size() == 3) {
      for (int k = 0; k < 3; ++k) {
        const double sc = Number((*sphere)["std"][k], file + ": sphere.std") * to_mm;
        if (!(sc >= 0 && sc <= 1e7)) {
          throw InputError(file + ": sphere.std: expected sigmas of 0 to 10 km");
        }
        ref.covariance(6 + k, 6 + k) = sc * sc;
      }
    }
  }
  if (root.contains("diagnostics") && root["diagnostics"].is_object()) {
    const nlohmann::json& d = root["diagnostics"];
    if (d.contains("robot_sigma_from_data") && d["robot_sigma_from_data"].is_number()) {
      ref.robot_sigma_mm = d["robot_sigma_from_data"].get<double>() * to_mm;
      if (!(ref.robot_sigma_mm >= 0 && ref.robot_sigma_mm <= 100)) {
        throw InputError(file + ": diagnostics.robot_sigma_from_data: expected 0 to 100 mm");
      }
    }
  }
  return ref;
}

ReferenceHandEye ReferenceFromValues(const std::vector<double>& values, PoseConvention convention,
                                     const std::string& units, double sigma_mm, double sigma_deg) {
  if (units != "mm" && units != "m") {
    throw InputError("--units: '" + units + "': expected mm or m");
  }
  if (!(sigma_mm >= 0 && sigma_deg >= 0 && std::isfinite(sigma_mm) && std::isfinite(sigma_deg))) {
    throw InputError("--tcp-std: expected MM,DEG, both 0 or more");
  }
  ReferenceHandEye ref;
  std::string error;
  if (!PoseFromValues(convention, values, units == "m" ? 1000.0 : 1.0, &ref.flange_from_sensor,
                      &error)) {
    throw InputError("--tcp: " + error);
  }
  for (int k = 0; k < 3; ++k) {
    ref.covariance(k, k) = std::pow(sigma_deg * kDeg, 2);
    ref.covariance(3 + k, 3 + k) = sigma_mm * sigma_mm;
  }
  ref.has_sphere = false;
  ref.source = "--tcp (" + PoseConventionName(convention) + ")";
  return ref;
}

VerifyResult Verify(const Session& session, const ReferenceHandEye& reference,
                    const VerifyOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("verify options: " + error);
  const double radius = session.sphere_radius_mm;
  const double sigma_pos = std::max(options.robot_accuracy_mm, reference.robot_sigma_mm);
  const double sigma_rot =
      options.robot_accuracy_deg * kDeg * sigma_pos / options.robot_accuracy_mm;
  const std::vector<ArcFit> arcs = FitArcs(session, options.arc);
  const size_t n = session.samples.size();

  VerifyResult result;
  result.robot_sigma_mm = sigma_pos;
  result.samples.resize(n);
  // Per used pose: the observation and its centre for side + and side -.
  std::vector<size_t> used;
  std::vector<CenterObservation> obs;
  std::vector<std::array<Centre, 2>> centres;  // [0]: side +1, [1]: side -1.
  std::vector<bool> free_side;
  for (size_t i = 0; i < n; ++i) {
    const Sample& s = session.samples[i];
    VerifySample& vs = result.samples[i];
    vs.id = s.id;
    const ArcFit& fit = arcs[i];
    if (options.rejected.count(s.id)) {
      vs.reason = "rejected (--reject)";
      continue;
    }
    if (!fit.ok) {
      vs.reason = fit.reason;
      continue;
    }
    CenterObservation o;
    o.base_from_flange = s.base_from_flange;
    o.normal_axis = session.NormalAxis();
    o.circle_center = session.SensorPoint(fit.center);
    o.circle_radius = fit.radius;
    o.circle_covariance = SampleCircleCovariance(session, fit);
    if (!o.circle_center.allFinite() || !std::isfinite(o.circle_radius) ||
        !o.circle_covariance.allFinite()) {
      vs.reason = "arc fit failed: not finite (numerical fault)";
      continue;
    }
    vs.r_over_R = fit.radius / radius;
    std::optional<int> side = s.side;
    if (auto it = options.side_overrides.find(s.id); it != options.side_overrides.end()) {
      side = it->second;
    }
    std::array<Centre, 2> both;
    for (int k = 0; k < 2; ++k) {
      o.side = k == 0 ? 1 : -1;
      both[k] = CentreOf(o, reference.flange_from_sensor, radius, sigma_pos, sigma_rot);
    }
    o.side = side.value_or(1);
    vs.used = true;
    vs.side_inferred = !side.has_value();
    used.push_back(i);
    obs.push_back(o);
    centres.push_back(both);
    free_side.push_back(!side.has_value());
  }
  result.used = static_cast<int>(used.size());
  if (used.size() < 3) {
    throw CalibrationError(
        "verify needs 3 or more poses whose arc fits (" + std::to_string(used.size()) + " of " +
        std::to_string(n) +
        " do): measure at least 3, better 5, poses at orientations 30-60 deg apart");
  }

  // The sides: the pattern with the smallest chi^2 under the reference, exhaustively over up to
  // 12 free sides, the others then one at a time until no single flip lowers it.
  const bool sphere_free = options.sphere_moved || !reference.has_sphere;
  result.sphere_free = sphere_free;
  Matrix9d ref_cov = reference.covariance;
  // With the centre free the reference's sphere says nothing: the marginal of its hand-eye
  // (the top-left 6x6) is what remains (the centre's part would duplicate the free centre).
  if (sphere_free) ref_cov.bottomRows<3>().setZero(), ref_cov.rightCols<3>().setZero();
  const Eigen::Matrix<double, 9, Eigen::Dynamic> l = SquareRoot(ref_cov);
  const Eigen::Vector3d c_ref =
      reference.has_sphere ? reference.sphere_center : Eigen::Vector3d::Zero();
  std::vector<int> pick(used.size(), 0);
  for (size_t k = 0; k < used.size(); ++k) pick[k] = obs[k].side == 1 ? 0 : 1;
  auto chi2_of = [&](const std::vector<int>& p, bool with_sensitivity = false) {
    std::vector<const Centre*> cs;
    for (size_t k = 0; k < used.size(); ++k) cs.push_back(&centres[k][p[k]]);
    return TestCentres(cs, c_ref, l, sphere_free, with_sensitivity);
  };
  std::vector<size_t> free;
  for (size_t k = 0; k < used.size(); ++k) {
    if (free_side[k]) free.push_back(k);
  }
  const size_t exhaustive = std::min<size_t>(free.size(), 12);
  double best = INFINITY;
  std::vector<int> best_pick = pick;
  for (size_t mask = 0; mask < (size_t{1} << exhaustive); ++mask) {
    std::vector<int> p = pick;
    for (size_t b = 0; b < exhaustive; ++b) p[free[b]] = (mask >> b) & 1;
    const double c = chi2_of(p).chi2;
    if (c < best) {
      best = c;
      best_pick = p;
    }
  }
  for (bool improved = free.size() > exhaustive; improved;) {
    improved = false;
    for (size_t f : free) {
      std::vector<int> p = best_pick;
      p[f] ^= 1;
      const double c = chi2_of(p).chi2;
      if (c < best - 1e-9) {
        best = c;
        best_pick = p;
        improved = true;
      }
    }
  }
  pick = best_pick;
  const LinearTest test = chi2_of(pick, true);
  result.chi2 = test.chi2;
  result.dof = 3.0 * static_cast<double>(used.size()) - (sphere_free ? 3.0 : 0.0);
  result.limit = Chi2Quantile(result.dof, 1.0 - options.false_alarm);
  result.move_information = test.sensitivity;
  // Moves of the resolution's size (a translation of resolution_mm in a direction u and a
  // rotation of resolution_deg about an axis v) in 2000 directions drawn with a fixed seed: the
  // mean probability that the test sees one, each chi^2 excess m^T S m taken through the normal
  // approximation of the non-central chi^2 (mean dof + lambda, variance 2 (dof + 2 lambda)).
  {
    std::mt19937 rng(12345);
    std::normal_distribution<double> gauss;
    double power = 0.0;
    const int draws = 2000;
    for (int k = 0; k < draws; ++k) {
      Eigen::Vector3d u, v;
      for (int a = 0; a < 3; ++a) u[a] = gauss(rng), v[a] = gauss(rng);
      Vector6d m;
      m << v.normalized() * (options.resolution_deg * kDeg), u.normalized() * options.resolution_mm;
      const double lambda = std::max(0.0, m.dot(test.sensitivity * m));
      const double z =
          (result.dof + lambda - result.limit) / std::sqrt(2.0 * (result.dof + 2.0 * lambda));
      power += 0.5 * std::erfc(-z / std::sqrt(2.0));
    }
    result.power = power / draws;
    result.resolution_mm = options.resolution_mm;
    result.resolution_deg = options.resolution_deg;
  }
  result.sphere_center = test.centre;
  double sum_sq = 0.0;
  for (size_t k = 0; k < used.size(); ++k) {
    obs[k].side = pick[k] == 0 ? 1 : -1;
    VerifySample& vs = result.samples[used[k]];
    vs.side = obs[k].side;
    vs.center_base = centres[k][pick[k]].x;
    vs.offset_mm = (vs.center_base - test.centre).norm();
    vs.offset_sigma = std::sqrt(std::max(0.0, test.z[k]));
    sum_sq += vs.offset_mm * vs.offset_mm;
  }
  result.scatter_rms_mm = std::sqrt(sum_sq / static_cast<double>(used.size()));

  // The change: a solve from the reference with a prior of its covariance plus a broad one of
  // how far a sensor may move.
  const Eigen::Matrix3d r0 = reference.flange_from_sensor.linear();
  double w[3] = {0, 0, 0};
  Eigen::Vector3d tt = reference.flange_from_sensor.translation();
  Eigen::Vector3d c = test.centre;
  double radius_block = radius;
  std::vector<double> zero_group(12, 0.0);
  ceres::Problem problem;
  std::vector<Eigen::Matrix3d> whiten;
  for (size_t k = 0; k < used.size(); ++k) {
    whiten.push_back(Whiten(centres[k][pick[k]].cov));
    problem.AddResidualBlock(
        EivCenterCost::Create(obs[k], r0, whiten.back(), Eigen::Vector3d::Zero()), nullptr, w,
        tt.data(), c.data(), &radius_block, zero_group.data());
  }
  // The sphere, where free, with a prior of 1 m (none in effect).
  Matrix9d prior = ref_cov;
  for (int k = 0; k < 3; ++k) {
    prior(k, k) += std::pow(options.change_prior_deg * kDeg, 2);
    prior(3 + k, 3 + k) += options.change_prior_mm * options.change_prior_mm;
    // A reference taken as exact keeps its sphere within 1 um (an information, not infinity).
    prior(6 + k, 6 + k) += sphere_free ? 1e6 : 1e-6;
  }
  const Matrix9d prior_sqrt_information = Eigen::LLT<Matrix9d>(prior.inverse()).matrixU();
  problem.AddResidualBlock(
      ReferencePriorCost::Create(reference.flange_from_sensor.translation(),
                                 sphere_free ? test.centre : c_ref, prior_sqrt_information),
      nullptr, w, tt.data(), c.data());
  problem.SetParameterBlockConstant(&radius_block);
  problem.SetParameterBlockConstant(zero_group.data());
  Refine(&problem, ceres::DENSE_QR, options.refine, "verify: the change estimate");
  result.flange_from_sensor.linear() = ExpSO3(Eigen::Vector3d(w[0], w[1], w[2])) * r0;
  result.flange_from_sensor.translation() = tt;
  double data_chi2 = 0.0;
  for (size_t k = 0; k < used.size(); ++k) {
    double r[3];
    const double* params[] = {w, tt.data(), c.data(), &radius_block, zero_group.data()};
    EivCenterCost(obs[k], r0, whiten[k], Eigen::Vector3d::Zero())(params[0], params[1], params[2],
                                                                  params[3], params[4], r);
    data_chi2 += r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
  }
  result.chi2_after_change = data_chi2;
  ceres::Covariance::Options cov_options;
  cov_options.algorithm_type = ceres::DENSE_SVD;
  ceres::Covariance covariance(cov_options);
  const std::vector<const double*> blocks = {w, tt.data()};
  Matrix6d posterior = prior.topLeftCorner<6, 6>();
  if (covariance.Compute(blocks, &problem)) {
    Eigen::Matrix<double, 6, 6, Eigen::RowMajor> cm;
    covariance.GetCovarianceMatrix(blocks, cm.data());
    posterior = cm;
  }
  const Matrix6d with_reference = posterior + ref_cov.topLeftCorner<6, 6>();
  for (int k = 0; k < 6; ++k) {
    const double f = k < 3 ? 1.0 / kDeg : 1.0;
    result.change_sigma_poses[k] = std::sqrt(std::max(0.0, posterior(k, k))) * f;
    result.change_sigma[k] = std::sqrt(std::max(0.0, with_reference(k, k))) * f;
  }
  result.change =
      MoveOf(reference.flange_from_sensor, result.flange_from_sensor, result.change_sigma);

  if (!std::isfinite(result.chi2) || !std::isfinite(result.power) ||
      !result.change_sigma.allFinite() || !result.flange_from_sensor.matrix().allFinite()) {
    throw CalibrationError(
        "verify: the test is not finite (a numerical fault in the poses or the reference): "
        "check the session's poses and the reference's numbers");
  }

  // The verdict.
  const double t_move = result.change.translation_mm.norm();
  const double r_move = result.change.rotation_deg.norm();
  const std::string stats =
      Fmt("chi^2 %.1f for %.0f dof, limit %.1f at ", result.chi2, result.dof, result.limit) +
      Fmt("%g%% false alarms", 100.0 * options.false_alarm);
  const std::string change_text =
      Fmt("%.3f mm, %.4f deg", t_move, r_move) + Fmt(" (1 sigma per axis up to %.3f mm, %.4f deg)",
                                                     result.change_sigma.tail<3>().maxCoeff(),
                                                     result.change_sigma.head<3>().maxCoeff());
  // The worst pose.
  size_t worst = 0;
  for (size_t k = 1; k < used.size(); ++k) {
    if (test.z[k] > test.z[worst]) worst = k;
  }
  const VerifySample& w_s = result.samples[used[worst]];
  const bool one_pose = test.z[worst] > 0.5 * result.chi2 && w_s.offset_sigma > 4.0;
  const double after_dof = result.dof - 6.0;
  const bool explained = after_dof <= 0 || result.chi2_after_change <=
                                               Chi2Quantile(after_dof, 1.0 - options.false_alarm);
  if (result.chi2 > result.limit) {
    result.level = VerifyLevel::kMoved;
    if (explained && !one_pose) {
      result.headline =
          "moved by " + Fmt("%.2f mm, %.3f deg", t_move, r_move) +
          Fmt(" (1 sigma up to %.2f mm, %.3f deg)", result.change_sigma.tail<3>().maxCoeff(),
              result.change_sigma.head<3>().maxCoeff()) +
          ": recalibrate";
      result.reasons.push_back("under " + reference.source + " the " + std::to_string(used.size()) +
                               " centres scatter " + Fmt("%.3f mm RMS", result.scatter_rms_mm) +
                               " (" + stats + "); a moved hand-eye explains them" +
                               Fmt(" (chi^2 %.1f after the change)", result.chi2_after_change));
    } else {
      result.headline = "not confirmed: the centres disagree under the reference" +
                        std::string(explained ? "" : " and no move of the hand-eye explains them") +
                        ": check the robot, the sphere" +
                        std::string(one_pose ? " and pose " + w_s.id : "") + ", then recalibrate";
      result.reasons.push_back("under " + reference.source + " the " + std::to_string(used.size()) +
                               " centres scatter " + Fmt("%.3f mm RMS", result.scatter_rms_mm) +
                               " (" + stats + "); after the best change (" + change_text + ") " +
                               Fmt("chi^2 is %.1f", result.chi2_after_change));
    }
    if (one_pose) {
      result.reasons.push_back("pose " + w_s.id + "'s centre is " +
                               Fmt("%.3f mm (%.1f sigma)", w_s.offset_mm, w_s.offset_sigma) +
                               " from the others': re-measure it, or leave it out (--reject " +
                               w_s.id + ")");
    }
  } else if (result.power < options.power) {
    result.level = VerifyLevel::kInconclusive;
    result.headline =
        "inconclusive: these " + std::to_string(used.size()) + " poses would see a move of " +
        Fmt("%.2f mm, %.2f deg", options.resolution_mm, options.resolution_deg) + " " +
        Fmt("with %.0f%% odds (%.0f%% needed)", 100.0 * result.power, 100.0 * options.power) +
        ": add poses at orientations 30-60 deg apart" +
        std::string(sphere_free ? "" : " (or several per orientation)");
    result.reasons.push_back("the centres agree under " + reference.source + " (" + stats +
                             ") but the poses cannot tell such a move from none");
  } else {
    result.level = VerifyLevel::kStillValid;
    result.headline = "still valid: the " + std::to_string(used.size()) + " centres agree under " +
                      reference.source + Fmt(" (scatter %.3f mm RMS; ", result.scatter_rms_mm) +
                      stats + ")";
    result.reasons.push_back(
        "estimated change " + Fmt("%.3f mm, %.4f deg", t_move, r_move) +
        Fmt(" (%.1f sigma", result.change.sigmas) +
        Fmt("; 1 sigma up to %.3f mm, %.4f deg per axis)", result.change_sigma.tail<3>().maxCoeff(),
            result.change_sigma.head<3>().maxCoeff()) +
        " (a turn of the sensor about the sphere's centre is barely seen from one standoff)");
  }
  return result;
}

std::string VerifyResult::BriefReport() const {
  std::ostringstream out;
  out << "verify: " << headline << "\n";
  for (const std::string& r : reasons) out << "  " << r << "\n";
  out << Fmt("change: translation %+.3f %+.3f %+.3f mm", change.translation_mm[0],
             change.translation_mm[1], change.translation_mm[2])
      << Fmt(" (1 sigma %.3f %.3f %.3f)\n", change_sigma[3], change_sigma[4], change_sigma[5]);
  out << Fmt("        rotation    %+.4f %+.4f %+.4f deg", change.rotation_deg[0],
             change.rotation_deg[1], change.rotation_deg[2])
      << Fmt(" (1 sigma %.4f %.4f %.4f)\n", change_sigma[0], change_sigma[1], change_sigma[2]);
  out << Fmt("robot position sigma used: %.3f mm; sphere centre %.3f %.3f %.3f mm\n",
             robot_sigma_mm, sphere_center[0], sphere_center[1], sphere_center[2]);
  out << "pose   r/R    side  offset mm  sigma\n";
  for (const VerifySample& s : samples) {
    char line[256];
    if (s.used) {
      std::snprintf(line, sizeof(line), "%-6s %.3f  %c%s  %8.3f  %5.1f\n", s.id.c_str(), s.r_over_R,
                    s.side > 0 ? '+' : '-', s.side_inferred ? "   " : " * ", s.offset_mm,
                    s.offset_sigma);
    } else {
      std::snprintf(line, sizeof(line), "%-6s not used: %s\n", s.id.c_str(), s.reason.c_str());
    }
    out << line;
  }
  return out.str();
}

}  // namespace spherecal
