// Is a hand-eye still right? (issue 18, `spherecal verify`.) A few poses measured now, at any
// orientations, are checked against a reference hand-eye (an old result.json, or a tool frame
// typed as the controller shows it): under it, every pose's sphere centre is the one centre up
// to the arc fit's, the robot's and the reference's own uncertainty. A chi^2 test of that says
// "still valid" or not; a solve that starts from the reference (its covariance plus a broad
// prior on how far a sensor may move) estimates the change with its 1 sigma.
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "core/arc_fit.h"
#include "core/pose.h"
#include "core/session.h"
#include "core/session_io.h"
#include "core/signs.h"

namespace spherecal {

// The hand-eye to check.
struct ReferenceHandEye {
  Eigen::Isometry3d flange_from_sensor = Eigen::Isometry3d::Identity();  // Translation mm.
  // Where the reference's calibration found the sphere (base frame, mm), if it says.
  bool has_sphere = false;
  Eigen::Vector3d sphere_center = Eigen::Vector3d::Zero();
  // Covariance of [rotation vector about the flange axes (rad, 3), translation (mm, 3), sphere
  // centre (mm, 3)] of the reference's own error, with the correlations of its calibration
  // where the file has them; zero: taken as exact.
  Eigen::Matrix<double, 9, 9> covariance = Eigen::Matrix<double, 9, 9>::Zero();
  // The robot's per-pose position sigma the reference's calibration found, mm; 0: unknown.
  double robot_sigma_mm = 0.0;
  std::string source;  // For messages: "old.json (eiv)", "--tcp".
};

// Reads a result.json (FORMAT.md) as a reference: hand_eye.matrix, sphere.center, their
// covariance where the file has one ("covariance", written since issue 18), else their std
// (uncorrelated), the robot sigma of its diagnostics. Throws InputError naming the file and field
// on a malformed file, another format, or a pose convention or units other than the session's (a
// result of another cell's set-up: give the hand-eye with --tcp instead).
ReferenceHandEye ReadReferenceResult(const std::filesystem::path& path, const Session& session,
                                     const SessionReadOptions& limits = SessionReadOptions());
// The same from parsed JSON; `display_name` names the file in messages.
ReferenceHandEye ReferenceFromJson(const nlohmann::json& root, const Session& session,
                                   const std::string& display_name);

// The hand-eye of a result.json, checked: format spherecal-result/1, units mm or m, a rigid
// hand_eye.matrix within 10 km (converted to mm), and the pose convention and profile axes it
// names (empty / nullopt when the file has none). Throws InputError naming the file and field.
struct ResultHandEye {
  Eigen::Isometry3d flange_from_sensor = Eigen::Isometry3d::Identity();  // mm.
  std::string units;                                                     // "mm" or "m".
  std::string convention;                          // The result's pose_convention, if any.
  std::optional<std::array<int, 2>> profile_axes;  // The session's profile axes, if written.
};
ResultHandEye ReadResultHandEye(const nlohmann::json& root, const std::string& display_name);

// A reference typed as the controller shows the tool frame: six (or the convention's count of)
// values in `convention` and `units` ("mm" or "m"), with an optional 1 sigma (translation mm
// per axis, rotation deg per axis; 0, 0: exact). Throws InputError naming --tcp.
ReferenceHandEye ReferenceFromValues(const std::vector<double>& values, PoseConvention convention,
                                     const std::string& units, double sigma_mm = 0.0,
                                     double sigma_deg = 0.0);

struct VerifyOptions {
  // The robot's per-pose error: position mm, orientation deg; the reference's robot sigma is
  // used where it is larger. Defaults 0.05 mm, 0.01 deg (those of calibrate).
  double robot_accuracy_mm = 0.05;
  double robot_accuracy_deg = 0.01;
  // Probability that a hand-eye that has not moved is called moved (the chi^2 test's level).
  // Default 0.01.
  double false_alarm = 0.01;
  // The move the poses must be able to see: "still valid" is said only when a move of this
  // translation (in a random direction) and this rotation (about a random axis) would fail the
  // test with at least probability `power`; otherwise the verdict is "inconclusive". Defaults
  // 0.5 mm, 0.1 deg, 0.9.
  double resolution_mm = 0.5;
  double resolution_deg = 0.1;
  double power = 0.9;
  // How far a sensor may plausibly have moved (1 sigma per axis): the broad prior of the
  // change estimate, which keeps directions the poses do not determine at the reference.
  // Defaults 5 mm, 2 deg.
  double change_prior_mm = 5.0;
  double change_prior_deg = 2.0;
  // The sphere may have been moved since the reference's calibration: its centre is then
  // free (the test loses the power the known centre gives: more poses are needed before
  // "still valid" can be said). Always so when the reference has no sphere (--tcp). Default
  // false: the sphere stands where the calibration found it.
  bool sphere_moved = false;
  std::set<std::string> rejected;             // Sample ids left out. Default none.
  std::map<std::string, int> side_overrides;  // Sides by id (+1 / -1). Default none.
  ArcFitOptions arc;                          // Arc fitting. Defaults of ArcFitOptions.
  // The change estimate's Ceres solve (a small problem held by its priors: it converges in a
  // few tens of iterations). Default RefineOptions' defaults with 100 iterations.
  RefineOptions refine = {100, 1e-12, 1e-12, 1e-14, nullptr, nullptr};

  // True if every field is in range; otherwise false and *error names the field.
  bool IsValid(std::string* error) const;
};

enum class VerifyLevel { kStillValid, kMoved, kInconclusive };

// "still valid", "moved" or "inconclusive".
std::string VerifyLevelName(VerifyLevel level);

struct VerifySample {
  std::string id;
  bool used = false;
  std::string reason;          // Why not used; empty when used.
  double r_over_R = 0.0;       // Against the session's radius.
  int side = 0;                // +1 / -1; 0 without an arc.
  bool side_inferred = false;  // Chosen by verify (not session.json's or the operator's).
  // Under the reference: the sphere centre in the base frame (mm), its distance from the
  // common centre (mm) and that distance in its 1 sigma (Mahalanobis).
  Eigen::Vector3d center_base = Eigen::Vector3d::Zero();
  double offset_mm = 0.0;
  double offset_sigma = 0.0;
};

struct VerifyResult {
  VerifyLevel level = VerifyLevel::kInconclusive;
  std::string headline;              // One line: "still valid: ...", "moved by ...: recalibrate".
  std::vector<std::string> reasons;  // Details, worst first.
  int used = 0;
  bool sphere_free = false;  // The centre was estimated (sphere_moved, or none in the reference).
  // The test: chi^2 of the centres under the reference (with its covariance), its degrees of
  // freedom (3 per used pose, less 3 when the centre is free) and the limit at the false-alarm
  // level.
  double chi2 = 0.0;
  double dof = 0.0;
  double limit = 0.0;
  // The probability that these poses see a move of the resolution's size in a random direction
  // (the test's power); below VerifyOptions::power the verdict is "inconclusive".
  double power = 0.0;
  double resolution_mm = 0.0, resolution_deg = 0.0;  // The move `power` is of (the options').
  // The chi^2 excess m^T S m a move m of the hand-eye (rotation rad about the flange axes,
  // translation mm) adds: S, the information of a move with the reference's error and (when
  // free) the centre eliminated.
  Eigen::Matrix<double, 6, 6> move_information = Eigen::Matrix<double, 6, 6>::Zero();
  // chi^2 left after the estimated change (dof - 6); large: no move of the hand-eye explains
  // the centres (the robot, the sphere or a sample is at fault).
  double chi2_after_change = 0.0;
  double robot_sigma_mm = 0.0;  // The per-pose position sigma the test used, mm.
  double scatter_rms_mm = 0.0;  // RMS distance of the centres from the common one, mm.
  Eigen::Vector3d sphere_center = Eigen::Vector3d::Zero();  // Common centre, base frame, mm.
  // The estimate now, and its change from the reference (rotation deg about the flange axes,
  // translation mm; HandEyeMove::sigmas in change_sigma).
  Eigen::Isometry3d flange_from_sensor = Eigen::Isometry3d::Identity();
  HandEyeMove change;
  // 1 sigma of the change: of these poses alone (rotation deg, translation mm), and with the
  // reference's own (what the change is compared with a true move in).
  Eigen::Matrix<double, 6, 1> change_sigma_poses = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> change_sigma = Eigen::Matrix<double, 6, 1>::Zero();
  std::vector<VerifySample> samples;  // In session order.

  // The headline, the test, the change and the worst samples, for a terminal.
  std::string BriefReport() const;
};

// Checks `reference` with the session's poses. Throws CalibrationError (with what to change)
// when fewer than 3 poses have an arc that fits, InputError on invalid options.
VerifyResult Verify(const Session& session, const ReferenceHandEye& reference,
                    const VerifyOptions& options = VerifyOptions());

}  // namespace spherecal
