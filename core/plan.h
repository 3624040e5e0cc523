// Guided acquisition (issue 18, `spherecal plan`): flange poses that make the calibration
// accurate. Every candidate pose is observed through the sensor model (the laser fan cast at
// the sphere: the arc must be in the field of view, at a usable r/R) and scored by the
// covariance of the hand-eye from the sphere-centre observations (arc fit noise propagated
// through eq. 5) under the robot's error model (RobotErrorModel, the simulator's: per pose, an
// offset per flange orientation, and an error smooth over the workspace that all poses share).
// The plan keeps pure-translation groups, so that the paper's method still runs on it, and adds
// single poses at other orientations greedily, each the candidate that lowers the uncertainty
// most. The 1 sigma it reports is that of the default method (which weighs the centres by its
// own, simpler model of the robot) under the error model.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/program_writer.h"
#include "core/simulator.h"

namespace spherecal {

// What the plan knows of the cell, in mm. The sensor axes are those of a session with profile
// axes y, z: the laser plane is the sensor's x = 0, the fan opens in y about +z.
struct PlanCell {
  Eigen::Vector3d sphere_center = Eigen::Vector3d::Zero();  // Base frame.
  double sphere_radius_mm = 0.0;
  Eigen::Isometry3d flange_from_sensor = Eigen::Isometry3d::Identity();  // Approximate.
  Eigen::Isometry3d start = Eigen::Isometry3d::Identity();  // base_from_flange seeing the sphere.
  SensorModel sensor;  // Fan half angle and depth range. Default SensorModel().
};

struct PlanOptions {
  int samples = 30;            // Poses in the plan. Default 30.
  double max_tilt_deg = 40.0;  // Largest tilt of the flange from the start orientation. Default 40.
  // Profile width the sensor measures at the sphere's distance, mm; 0: from the fan angle.
  // Default 0.
  double fov_width_mm = 0.0;
  // Distances along the laser rays the sensor measures, mm; nullopt: the sensor model's.
  std::optional<std::array<double, 2>> depth;
  // Flange positions allowed (base frame, mm); nullopt: anywhere. Default none.
  std::optional<Eigen::AlignedBox3d> box;
  int candidates = 10000;  // Random candidate poses for the single-pose part. Default 10^4.
  unsigned seed = 1;       // Of the candidates. Default 1.
  int groups = 3;          // Pure-translation groups (the paper's method needs 2). Default 3.
  // The error model the plan is scored and predicted with: point noise (mm) and the robot's
  // error (second moments: per pose, per flange orientation and smooth over the workspace).
  // Defaults: the simulator's, 0.02 mm and SimulatedRobotError(SimulatorOptions()).
  double sensor_noise_mm = 0.02;
  RobotErrorModel robot;

  bool IsValid(std::string* error) const;
};

struct Plan {
  std::vector<PlannedPose> poses;  // In program order: the groups first, then the singles.
  std::vector<double> r_over_R;    // Expected r / R of each pose.
  // Predicted 1 sigma of the hand-eye: rotation deg about the flange axes, translation mm.
  Eigen::Matrix<double, 6, 1> predicted_std = Eigen::Matrix<double, 6, 1>::Zero();
  // The same for the paper's plan with as many poses (three orientations, each swept across
  // the sphere) from the same start.
  Eigen::Matrix<double, 6, 1> paper_plan_std = Eigen::Matrix<double, 6, 1>::Zero();
  int feasible_candidates = 0;  // Candidates whose arc the sensor sees.
};

// The simulated paper cell (core/simulator.h): its sphere, its start pose, and the true
// hand-eye as the approximate one.
PlanCell SimulatedPlanCell();

// The expected arc of `base_from_flange`: r / R, or nullopt when the sensor would not see a
// usable arc (the plane misses the sphere, too few points in the fan and the depth range, an
// arc of less than 60 deg, r/R outside [0.3, 0.97]).
std::optional<double> ExpectedRatio(const PlanCell& cell, const PlanOptions& options,
                                    const Eigen::Isometry3d& base_from_flange);

// Predicted 1 sigma of the hand-eye (rotation deg, translation mm) calibrated from `poses` by
// the default method (eiv at CalibrationOptions' robot accuracy, which weighs the centres by its
// own model of the robot) when the errors are those of `options` (a group shares the robot's
// per-orientation offset; the smooth error is shared by all poses). Infinite where the poses do
// not determine it.
Eigen::Matrix<double, 6, 1> PredictStd(const PlanCell& cell, const PlanOptions& options,
                                       const std::vector<PlannedPose>& poses);

// The paper's plan with `samples` poses from the cell's start: three orientations (the start,
// and the start turned by 22 and 25 deg about two axes), each swept across the sphere.
std::vector<PlannedPose> PaperPlan(const PlanCell& cell, const PlanOptions& options, int samples);

// The plan. Throws InputError on invalid options, CalibrationError (with what to change) when
// the start does not see the sphere or the limits leave fewer feasible poses than asked for.
Plan MakePlan(const PlanCell& cell, const PlanOptions& options);

}  // namespace spherecal
