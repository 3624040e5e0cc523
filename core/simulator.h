// A synthetic measuring cell (COLMAP-style synthetic data generator): a robot carrying a
// line-laser scanner measures a calibration sphere. Used by tests, benchmarks and to make the
// bundled sample session; the ground truth comes with every session.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/session.h"

namespace spherecal {

struct SimulatorOptions {
  // "paper" (the paper's cell: three orientations, each swept across the sphere) or
  // "near-centre" (a real cell's program: one orientation swept within r/R >= 0.99 of the
  // centre plus nine single poses at other orientations with the plane 0.05-0.4 R from the
  // centre; with steps_per_group 6 and robot_error_mm 0.5 it is issue 15's FANUC cell) or
  // "verify" (a check of a hand-eye: only the extra_orientations single poses, tilted 30-60
  // deg from the nominal orientation about random axes) or "given" (the commanded flange poses
  // below, e.g. a plan's). Default "paper".
  std::string preset = "paper";
  unsigned int seed = 1;    // Random seed; the same seed gives the same bytes. Default 1.
  bool noise_free = false;  // Zero every noise term below. Default false.
  PoseConvention convention = PoseConvention::kKukaXyzabc;  // Of session.json. Default KUKA.
  std::string units = "mm";                                 // "mm" or "m". Default "mm".
  std::array<int, 2> profile_axes = {1, 2};  // Sensor axes of the profile columns. Default y,z.
  double sensor_noise_mm = 0.02;             // Point noise sigma in the plane, mm. Default 0.02.
  double robot_repeatability_mm = 0.015;     // Per-pose random position sigma, mm. Default 0.015.
  // Amplitude of the pose-dependent position error (smooth in position, plus an offset per
  // flange orientation), mm. Default 0.08.
  double robot_error_mm = 0.08;
  double robot_orientation_error_deg = 0.005;  // Per-pose orientation sigma, deg. Default 0.005.
  double outlier_fraction = 0.0;  // Fraction of points replaced by spurious ones. Default 0.
  bool background = false;        // Also measure the table plane under the sphere. Default false.
  int extra_orientations = 0;     // Extra single samples at random orientations. Default 0.
  int steps_per_group = 10;       // Translation steps per orientation. Default 10 (paper).
  bool record_side = false;       // Write each sample's true side into session.json. Default false.
  // Faults a real cell can have, for testing the verdict (0: none).
  double radius_error = 0.0;  // session.json's radius is the true one times (1 + this). Default 0.
  double profile_scale_error = 0.0;  // Profiles are scaled by (1 + this). Default 0.
  // The sensor is bumped on the flange after the first half of the samples (in session order):
  // by this translation in a random direction, mm, and this rotation about a random axis, deg.
  double bump_mm = 0.0;   // Default 0.
  double bump_deg = 0.0;  // Default 0.
  // The sensor sits moved on the flange for every sample (a crash, a re-mount): by this
  // translation in a random direction, mm, and this rotation about a random axis, deg; the
  // truth is the moved hand-eye. Default 0, 0.
  double move_mm = 0.0;
  double move_deg = 0.0;
  // The "given" preset's commanded flange poses (base_from_flange, mm), their ids and groups
  // (one group: one flange orientation, sharing the robot's per-orientation offset). Default
  // none.
  std::vector<Eigen::Isometry3d> given_poses;
  std::vector<std::string> given_ids, given_groups;

  bool IsValid(std::string* error) const;
};

// Ground truth of a simulated session, in the session's sensor axes, in mm.
struct SimulationTruth {
  Eigen::Isometry3d flange_from_sensor = Eigen::Isometry3d::Identity();
  Eigen::Vector3d sphere_center = Eigen::Vector3d::Zero();  // In the base frame, mm.
  double sphere_radius_mm = 0.0;
  std::vector<Eigen::Isometry3d> actual_base_from_flange;  // Per sample, the perturbed pose.
  std::vector<int> sides;                                  // Per sample, the true sign s.

  // truth.json text (FORMAT.md), lengths in `units`.
  std::string ToJson(const std::string& units) const;
};

struct SimulatedSession {
  Session session;
  SimulationTruth truth;
};

// The laser sensor's geometry used by the simulator and the views (field of view).
struct SensorModel {
  int columns = 752;             // Points per profile (SLP-2000). Default 752.
  double half_angle_deg = 14.0;  // Half opening angle of the laser fan, deg. Default 14.
  double min_range_mm = 120.0;   // Nearest measurable distance along a ray, mm. Default 120.
  double max_range_mm = 420.0;   // Farthest measurable distance along a ray, mm. Default 420.
};

// The simulator's robot error, by its second moments (what a planner predicts with; mm, deg):
// at every pose an independent position error (repeatability, 1 sigma per base axis) and
// orientation error (1 sigma about each flange axis); an offset per flange orientation (shared
// by the poses of a translation group: offset_mm in a random direction); and an error smooth in
// position, component k = smooth_mm sin(2 pi p[smooth_axis[k]] / lambda_k + phi_k) of the
// commanded flange position p (base frame), lambda_k uniform in wavelength_mm, phi_k uniform.
struct RobotErrorModel {
  double repeatability_mm = 0.015;  // Default 0.015 (SimulatorOptions).
  double orientation_deg = 0.005;   // Default 0.005 (SimulatorOptions).
  double offset_mm = 0.04;          // Length of the offset per orientation. Default 0.04.
  double smooth_mm = 0.08;          // Amplitude of the smooth error. Default 0.08.
  std::array<double, 2> wavelength_mm = {500.0, 700.0};  // Default 500 to 700 mm.
  std::array<int, 3> smooth_axis = {1, 2, 0};  // The x error varies with y, y with z, z with x.

  // Covariance of the smooth error at flange positions a and b (base frame, mm^2): diagonal,
  // smooth_mm^2 / 2 E[cos(2 pi (a - b)[smooth_axis[k]] / lambda)] on component k.
  Eigen::Matrix3d SmoothCovariance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
};

// The robot error Simulate(options) makes (none when noise_free).
RobotErrorModel SimulatedRobotError(const SimulatorOptions& options);

// Simulates a session. Throws InputError if the options are invalid.
SimulatedSession Simulate(const SimulatorOptions& options,
                          const SensorModel& sensor = SensorModel());

// The simulated cell's sphere (base frame, mm; radius mm) and the flange pose of the paper's
// first orientation with the sensor seeing the sphere centre 260 mm ahead (a plan's start).
Eigen::Vector3d SimulatedSphereCenter();
double SimulatedSphereRadius();
Eigen::Isometry3d SimulatedStartPose();

// The paper's printed hand-eye result, orthonormalised (flange_from_sensor, canonical sensor
// axes: laser plane x = 0).
Eigen::Isometry3d PaperHandEye();

}  // namespace spherecal
