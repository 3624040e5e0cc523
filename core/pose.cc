// Robot pose conventions of METHOD.md section 8.
#include "core/pose.h"

#include <cmath>
#include <cstdio>

#include <Eigen/SVD>

namespace spherecal {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
constexpr double kRadToDeg = 180.0 / kPi;

// Below this value of |cos(middle angle)| an Euler triple is treated as gimbal-locked. The
// rotation error of forcing the last angle to 0 there is of the order of this value, far below
// the 1e-9 that the round trip must keep; it is far above the rounding noise (~1e-16) of a
// rotation built from an angle of exactly +-90 degrees.
constexpr double kGimbalLockCos = 1e-12;

struct ConventionInfo {
  PoseConvention convention;
  const char* name;
  std::vector<std::string> value_names;
};

// The table of METHOD.md section 8, in its order.
const std::vector<ConventionInfo>& Infos() {
  static const std::vector<ConventionInfo> infos = {
      {PoseConvention::kMatrix,
       "matrix",
       {"m00", "m01", "m02", "m03", "m10", "m11", "m12", "m13", "m20", "m21", "m22", "m23", "m30",
        "m31", "m32", "m33"}},
      {PoseConvention::kXyzQuatWxyz, "xyz_quat_wxyz", {"x", "y", "z", "qw", "qx", "qy", "qz"}},
      {PoseConvention::kXyzRotvec, "xyz_rotvec", {"x", "y", "z", "rx", "ry", "rz"}},
      {PoseConvention::kKukaXyzabc, "kuka_xyzabc", {"x", "y", "z", "A", "B", "C"}},
      {PoseConvention::kFanucXyzwpr, "fanuc_xyzwpr", {"x", "y", "z", "W", "P", "R"}},
      {PoseConvention::kStaubliXyzrxryrz, "staubli_xyzrxryrz", {"x", "y", "z", "rx", "ry", "rz"}},
  };
  return infos;
}

const ConventionInfo& Info(PoseConvention convention) {
  for (const ConventionInfo& info : Infos()) {
    if (info.convention == convention) {
      return info;
    }
  }
  return Infos().front();  // Unreachable for valid enum values.
}

void SetError(std::string* error, const std::string& message) {
  if (error != nullptr) {
    *error = message;
  }
}

std::string Format(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

// Maps an angle in degrees into (-180, 180].
double WrapDegrees(double degrees) {
  double wrapped = std::remainder(degrees, 360.0);  // In [-180, 180].
  if (wrapped <= -180.0) {
    wrapped += 360.0;
  }
  return wrapped;
}

Eigen::Matrix3d AxisRotation(int axis, double radians) {
  return Eigen::AngleAxisd(radians, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}

// R = R_i(a0) R_j(a1) R_k(a2) for the axes (i, j, k), angles in degrees.
Eigen::Matrix3d EulerToMatrix(int i, int j, int k, double a0, double a1, double a2) {
  return AxisRotation(i, a0 * kDegToRad) * AxisRotation(j, a1 * kDegToRad) *
         AxisRotation(k, a2 * kDegToRad);
}

// Decomposes R = R_i(a0) R_j(a1) R_k(a2) (Tait-Bryan: i, j, k distinct) into degrees with a0, a2
// in (-180, 180] and a1 in [-90, 90]. At gimbal lock (|cos a1| < kGimbalLockCos) a0 takes the
// whole rotation about the degenerate axis and a2 = 0.
//
// Robustness: a0 is chosen first; a1 and a2 are then read from M = R_i(-a0) R = R_j(a1) R_k(a2),
// whose relevant entries are all of order 1. So whatever a0 is (even one taken from tiny,
// noisy entries just off the singularity), the triple reproduces R to rounding accuracy; only
// the split between a0 and a2 becomes ill-conditioned near the lock, which is inherent.
//
// With s = +1 for cyclic (i, j, k) (e.g. x y z) and -1 otherwise (e.g. z y x):
//   column k of R  = R_i(a0) (s sin a1 e_i + cos a1 e_k)  -> a0 from R(j,k), R(k,k);
//   at lock (cos a1 = 0, a2 = 0) column j of R = R_i(a0) e_j -> a0 from R(j,j), R(k,j);
//   M(i,k) = s sin a1, M(k,k) = cos a1 cos(...) -> a1; row j of M = (s sin a2 at i, cos a2 at j).
Eigen::Vector3d MatrixToEuler(const Eigen::Matrix3d& r, int i, int j, int k) {
  const double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
  const double cos_middle = std::hypot(r(j, k), r(k, k));
  const bool locked = cos_middle < kGimbalLockCos;
  const double a0 = locked ? std::atan2(s * r(k, j), r(j, j)) : std::atan2(-s * r(j, k), r(k, k));
  const Eigen::Matrix3d m = AxisRotation(i, -a0) * r;
  // Away from the lock M(j,k) = 0 by the choice of a0, so column k of M is
  // (s sin a1 at i, cos a1 at k) and hypot(M(j,k), M(k,k)) = cos a1 >= 0 keeps a1 in [-90, 90].
  const double a1 = std::atan2(s * m(i, k), std::hypot(m(j, k), m(k, k)));
  const double a2 = locked ? 0.0 : std::atan2(s * m(j, i), m(j, j));
  return Eigen::Vector3d(WrapDegrees(a0 * kRadToDeg), a1 * kRadToDeg, WrapDegrees(a2 * kRadToDeg));
}

// Builds the rotation of a convention from its angle/rotation numbers (values[3..]).
// Returns false with *error for a non-unit quaternion.
bool RotationFromValues(PoseConvention convention, const std::vector<double>& v,
                        const PoseParseOptions& options, Eigen::Matrix3d* rotation,
                        std::string* error) {
  switch (convention) {
    case PoseConvention::kMatrix:
      break;  // Handled by the caller.
    case PoseConvention::kXyzQuatWxyz: {
      Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
      const double norm = q.norm();
      if (!(std::abs(norm - 1.0) <= options.quaternion_norm_tolerance)) {
        SetError(error, "quaternion norm " + Format("%.4f", norm) +
                            " differs from 1 by more than " +
                            Format("%g", options.quaternion_norm_tolerance));
        return false;
      }
      q.normalize();
      *rotation = q.toRotationMatrix();
      return true;
    }
    case PoseConvention::kXyzRotvec: {
      const Eigen::Vector3d rotvec(v[3], v[4], v[5]);
      const double angle = rotvec.norm();
      *rotation = angle > 0.0 ? Eigen::AngleAxisd(angle, rotvec / angle).toRotationMatrix()
                              : Eigen::Matrix3d::Identity();
      return true;
    }
    case PoseConvention::kKukaXyzabc:  // Rz(A) Ry(B) Rx(C), values A B C.
      *rotation = EulerToMatrix(2, 1, 0, v[3], v[4], v[5]);
      return true;
    case PoseConvention::kFanucXyzwpr:  // Rz(R) Ry(P) Rx(W), values W P R.
      *rotation = EulerToMatrix(2, 1, 0, v[5], v[4], v[3]);
      return true;
    case PoseConvention::kStaubliXyzrxryrz:  // Rx(rx) Ry(ry) Rz(rz).
      *rotation = EulerToMatrix(0, 1, 2, v[3], v[4], v[5]);
      return true;
  }
  return true;
}

// Parses the 16 numbers of a row-major 4x4 matrix, repairing small deviations from SE(3).
bool MatrixFromValues(const std::vector<double>& v, double length_to_mm,
                      const PoseParseOptions& options, Eigen::Isometry3d* pose,
                      std::string* error) {
  const Eigen::Matrix4d m =
      Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(v.data());
  const double tol = options.orthonormal_tolerance;
  const double last_row_deviation =
      (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff();
  if (!(last_row_deviation <= tol)) {
    SetError(error, "last row " + Format("%g", m(3, 0)) + " " + Format("%g", m(3, 1)) + " " +
                        Format("%g", m(3, 2)) + " " + Format("%g", m(3, 3)) +
                        " is not 0 0 0 1 (within " + Format("%g", tol) + ")");
    return false;
  }
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  const double deviation = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(deviation <= tol)) {
    SetError(error, "rotation is not orthonormal: max |R^T R - I| = " + Format("%.3g", deviation) +
                        " exceeds " + Format("%g", tol));
    return false;
  }
  const double det = r.determinant();
  if (!(det > 0.0)) {
    SetError(error,
             "rotation has determinant " + Format("%.4f", det) + " (a reflection); expected +1");
    return false;
  }
  // The nearest rotation in the Frobenius norm is U V^T from R = U S V^T. det(R) > 0 and R
  // close to orthonormal make det(U V^T) = +1; the check guards against rounding anyway.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d u = svd.matrixU();
  if ((u * svd.matrixV().transpose()).determinant() < 0.0) {
    u.col(2) = -u.col(2);
  }
  Eigen::Isometry3d result = Eigen::Isometry3d::Identity();
  result.linear() = u * svd.matrixV().transpose();
  result.translation() = m.topRightCorner<3, 1>() * length_to_mm;
  *pose = result;
  return true;
}

}  // namespace

const std::vector<PoseConvention>& AllPoseConventions() {
  static const std::vector<PoseConvention> all = [] {
    std::vector<PoseConvention> conventions;
    for (const ConventionInfo& info : Infos()) {
      conventions.push_back(info.convention);
    }
    return conventions;
  }();
  return all;
}

std::string PoseConventionName(PoseConvention convention) { return Info(convention).name; }

std::optional<PoseConvention> ParsePoseConvention(std::string_view name) {
  for (const ConventionInfo& info : Infos()) {
    if (name == info.name) {
      return info.convention;
    }
  }
  return std::nullopt;
}

std::vector<std::string> PoseValueNames(PoseConvention convention) {
  return Info(convention).value_names;
}

std::vector<std::string> PoseValueUnits(PoseConvention convention, const std::string& length_unit) {
  switch (convention) {
    case PoseConvention::kMatrix: {
      std::vector<std::string> units(16, "");
      units[3] = units[7] = units[11] = length_unit;  // The translation column.
      return units;
    }
    case PoseConvention::kXyzQuatWxyz:
      return {length_unit, length_unit, length_unit, "", "", "", ""};
    case PoseConvention::kXyzRotvec:
      return {length_unit, length_unit, length_unit, "rad", "rad", "rad"};
    case PoseConvention::kKukaXyzabc:
    case PoseConvention::kFanucXyzwpr:
    case PoseConvention::kStaubliXyzrxryrz:
      return {length_unit, length_unit, length_unit, "deg", "deg", "deg"};
  }
  return {};
}

int PoseValueDecimals(const std::string& unit) {
  if (unit == "m") return 7;
  if (unit == "mm" || unit == "deg") return 4;
  return 6;
}

int PoseValueCount(PoseConvention convention) {
  return static_cast<int>(Info(convention).value_names.size());
}

bool PoseFromValues(PoseConvention convention, const std::vector<double>& values,
                    double length_to_mm, Eigen::Isometry3d* pose, std::string* error,
                    const PoseParseOptions& options) {
  const ConventionInfo& info = Info(convention);
  const size_t count = info.value_names.size();
  if (values.size() != count) {
    std::string names;
    if (convention == PoseConvention::kMatrix) {
      names = "row-major 4x4";
    } else {
      for (const std::string& name : info.value_names) {
        names += (names.empty() ? "" : " ") + name;
      }
    }
    SetError(error, "expected " + std::to_string(count) + " numbers (" + names + ") for " +
                        info.name + ", got " + std::to_string(values.size()));
    return false;
  }
  for (size_t i = 0; i < count; ++i) {
    if (!std::isfinite(values[i])) {
      SetError(error, "value " + std::to_string(i) + " (" + info.value_names[i] +
                          ") is not a finite number");
      return false;
    }
  }
  if (!std::isfinite(length_to_mm) || !(length_to_mm > 0.0)) {
    SetError(error, "length unit factor " + Format("%g", length_to_mm) + " is not positive");
    return false;
  }
  if (convention == PoseConvention::kMatrix) {
    return MatrixFromValues(values, length_to_mm, options, pose, error);
  }
  Eigen::Matrix3d rotation;
  if (!RotationFromValues(convention, values, options, &rotation, error)) {
    return false;
  }
  Eigen::Isometry3d result = Eigen::Isometry3d::Identity();
  result.linear() = rotation;
  result.translation() = Eigen::Vector3d(values[0], values[1], values[2]) * length_to_mm;
  *pose = result;
  return true;
}

std::vector<double> ValuesFromPose(PoseConvention convention, const Eigen::Isometry3d& pose,
                                   double length_to_mm) {
  const Eigen::Vector3d t = pose.translation() / length_to_mm;
  const Eigen::Matrix3d r = pose.linear();
  std::vector<double> values = {t.x(), t.y(), t.z()};
  switch (convention) {
    case PoseConvention::kMatrix:
      values = {r(0, 0), r(0, 1), r(0, 2), t.x(), r(1, 0), r(1, 1), r(1, 2), t.y(),
                r(2, 0), r(2, 1), r(2, 2), t.z(), 0.0,     0.0,     0.0,     1.0};
      break;
    case PoseConvention::kXyzQuatWxyz: {
      // Eigen's matrix-to-quaternion conversion (Shepperd's method) is stable for all angles.
      Eigen::Quaterniond q(r);
      q.normalize();
      if (q.w() < 0.0) {
        q.coeffs() = -q.coeffs();  // q and -q are the same rotation.
      }
      values.insert(values.end(), {q.w(), q.x(), q.y(), q.z()});
      break;
    }
    case PoseConvention::kXyzRotvec: {
      // Via the quaternion: Eigen's AngleAxis(quaternion) gives angle = 2 atan2(|v|, |w|) in
      // [0, pi], accurate near 0 (no acos of a value near 1) and near pi (no division by sin).
      const Eigen::AngleAxisd aa(Eigen::Quaterniond(r).normalized());
      const Eigen::Vector3d rotvec = aa.axis() * aa.angle();
      values.insert(values.end(), {rotvec.x(), rotvec.y(), rotvec.z()});
      break;
    }
    case PoseConvention::kKukaXyzabc: {  // Rz(A) Ry(B) Rx(C) -> A B C.
      const Eigen::Vector3d abc = MatrixToEuler(r, 2, 1, 0);
      values.insert(values.end(), {abc[0], abc[1], abc[2]});
      break;
    }
    case PoseConvention::kFanucXyzwpr: {
      // R = Rz(R) Ry(P) Rx(W); W, the first number, takes the rotation at lock. Decompose
      // R^T = Rx(-W) Ry(-P) Rz(-R), whose first factor is W's.
      const Eigen::Vector3d e = MatrixToEuler(r.transpose(), 0, 1, 2);
      values.insert(values.end(), {WrapDegrees(-e[0]), -e[1], WrapDegrees(-e[2])});
      break;
    }
    case PoseConvention::kStaubliXyzrxryrz: {  // Rx(rx) Ry(ry) Rz(rz).
      const Eigen::Vector3d e = MatrixToEuler(r, 0, 1, 2);
      values.insert(values.end(), {e[0], e[1], e[2]});
      break;
    }
  }
  return values;
}

}  // namespace spherecal
