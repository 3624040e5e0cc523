// Robot pose conventions of METHOD.md section 8: parsing a controller's numbers into a rigid
// transform and formatting a transform back into a controller's numbers.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

namespace spherecal {

// How a controller writes a flange pose (or a tool frame). Translations are in the session's
// length unit; angles as listed.
enum class PoseConvention {
  kMatrix,            // "matrix": 16 numbers, row-major 4x4, as given.
  kXyzQuatWxyz,       // "xyz_quat_wxyz": x y z qw qx qy qz (ABB q1..q4), unit quaternion.
  kXyzRotvec,         // "xyz_rotvec": x y z rx ry rz, axis*angle in radians (Universal Robots).
  kKukaXyzabc,        // "kuka_xyzabc": x y z A B C degrees, R = Rz(A) Ry(B) Rx(C).
  kFanucXyzwpr,       // "fanuc_xyzwpr": x y z W P R degrees, R = Rz(R) Ry(P) Rx(W).
  kStaubliXyzrxryrz,  // "staubli_xyzrxryrz": x y z rx ry rz degrees, R = Rx(rx) Ry(ry) Rz(rz).
};

// All conventions, in the order of METHOD.md section 8.
const std::vector<PoseConvention>& AllPoseConventions();

// The file name of a convention ("kuka_xyzabc", ...).
std::string PoseConventionName(PoseConvention convention);

// Parses a file name; std::nullopt if unknown.
std::optional<PoseConvention> ParsePoseConvention(std::string_view name);

// Names of the numbers of a convention, e.g. {"x","y","z","A","B","C"}; with units in
// PoseValueUnits.
std::vector<std::string> PoseValueNames(PoseConvention convention);

// Units of each number for display: "mm" (or the given length unit), "deg", "rad", "" for
// dimensionless matrix/quaternion entries.
std::vector<std::string> PoseValueUnits(PoseConvention convention, const std::string& length_unit);

// Decimals that show a number of PoseValueUnits' `unit` to about 0.1 µm or 0.0001 degree (what
// a controller takes): "mm" 4, "m" 7, "deg" 4, "rad" and dimensionless 6.
int PoseValueDecimals(const std::string& unit);

// How many numbers a pose has in this convention (16, 7 or 6).
int PoseValueCount(PoseConvention convention);

// Tolerances used when parsing. A quaternion whose norm differs from 1 by more than
// quaternion_norm_tolerance, or a matrix rotation with ||R^T R - I||_max > orthonormal_tolerance
// or det(R) <= 0, is an error; smaller deviations are repaired (normalised / projected onto
// SO(3)). The matrix's last row must be 0 0 0 1 within orthonormal_tolerance.
struct PoseParseOptions {
  double quaternion_norm_tolerance = 1e-3;  // Default 1e-3.
  double orthonormal_tolerance = 1e-4;      // Default 1e-4.
};

// Converts a controller's numbers into target_from_source (e.g. base_from_flange).
// Translations are multiplied by length_to_mm to give millimetres. Returns false and sets
// *error (one line, no file name: the caller adds it) on a wrong count, a non-finite number,
// a non-unit quaternion or a non-orthonormal matrix (also on length_to_mm <= 0). Values are
// named 0-based, as in "value 4 (B) is not a finite number". error may be null. On failure
// *pose is left unchanged.
bool PoseFromValues(PoseConvention convention, const std::vector<double>& values,
                    double length_to_mm, Eigen::Isometry3d* pose, std::string* error,
                    const PoseParseOptions& options = PoseParseOptions());

// The inverse: the numbers of a transform (translation in mm) in a convention, translations
// divided by length_to_mm. Euler conventions return angles in (-180, 180] (the middle one in
// [-90, 90]); at gimbal lock (|cos middle| < 1e-12) the first angle in value order (A, W, rx)
// takes the whole rotation about the degenerate axis and the last (C, R, rz) is 0. Quaternions
// are returned with w >= 0; rotation vectors with angle in [0, pi].
std::vector<double> ValuesFromPose(PoseConvention convention, const Eigen::Isometry3d& pose,
                                   double length_to_mm);

}  // namespace spherecal
