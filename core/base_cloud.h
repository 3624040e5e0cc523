// The hand-eye's effect on the data (issue 19): the arc points of every used profile mapped into
// the robot base frame with a hand-eye, x = base_from_flange * flange_from_sensor * q, and the
// sphere those points give. With the right hand-eye every profile lands on one sphere of the
// certified radius; a hand-eye that is off moves each flange orientation's profiles by a
// different vector and smears the cloud (its RMS grows), and a sensor scale error gives a
// sphere of the wrong radius.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/arc_fit.h"
#include "core/calibration.h"
#include "core/session.h"

namespace spherecal {

// A sphere fitted to points by least squares of their geometric distances,
// min over (c, R) of sum_k (||x_k - c|| - R)^2: an algebraic linear least-squares start
// (||x||^2 = 2 c.x + R^2 - ||c||^2) refined by Ceres.
struct SphereFit {
  bool ok = false;     // False: too few points, or the fit failed; `reason` says why.
  std::string reason;  // Empty if ok.
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // mm, the points' frame.
  double radius_mm = 0.0;
  // RMS of the geometric residuals ||x_k - c|| - R, mm.
  double rms_mm = 0.0;
  // 1 sigma of the centre (per axis) and of the radius, mm: the largest of
  //  - the least-squares sigma, sigma^2 (J^T J)^-1 with sigma^2 = sum e^2 / (n - 4);
  //  - the cluster-robust sigma with the points' profiles as clusters,
  //    (J^T J)^-1 (sum_g s_g s_g^T) (J^T J)^-1 G / (G - 1), s_g the sum of J_k^T e_k over the
  //    points of profile g (a profile's points share its pose's robot error, so they are not
  //    independent; not computed with fewer than 5 profiles);
  //  - the robot's error: every profile moved rigidly by an independent position error of
  //    cluster_shift_sigma_mm per axis, (J^T J)^-1 (sum_g A_g A_g^T) (J^T J)^-1 sigma_p^2,
  //    A_g = sum over g's points of J_k n_k^T, n_k the sphere's normal at x_k (0: none).
  // An error the robot shares between neighbouring poses (smooth in position, or an offset
  // per orientation) is in none of them.
  Eigen::Vector3d center_sigma_mm = Eigen::Vector3d::Zero();
  double radius_sigma_mm = 0.0;
  int points = 0;    // Points fitted.
  int clusters = 0;  // Distinct profiles among them.
};

// Fits a sphere to `points` (at least 5, not on one plane). `cluster[k]` names the profile of
// points[k] (any integers; empty: every point its own); cluster_shift_sigma_mm is the robot's
// position error per profile (SphereFit's sigma; 0: none). Never throws: a failed fit returns
// ok == false with a reason.
SphereFit FitSphere(const std::vector<Eigen::Vector3d>& points,
                    const std::vector<int>& cluster = {}, double cluster_shift_sigma_mm = 0.0);

struct BaseCloudOptions {
  // Points kept at most: beyond it every k-th arc point of each profile is kept (the smallest k
  // that keeps no more), for a session of thousands of profiles. Default 200000.
  int max_points = 200000;
  // The robot's position error per pose, 1 sigma per axis, mm (SphereFit's sigma; 0: none).
  // Default 0.05 (Decisions::robot_accuracy_mm's default).
  double robot_position_sigma_mm = 0.05;
};

// The base-frame cloud of one hand-eye.
struct BaseCloud {
  std::vector<Eigen::Vector3d> points;  // Base frame, mm; the used profiles in session order.
  std::vector<int> sample;              // Session index of each point's sample.
  // Signed distance of each point to the sphere fitted to the cloud, ||x - c|| - R, mm:
  // positive outside it. Empty when the fit failed.
  std::vector<double> signed_distance_mm;
  SphereFit fit;   // Of `points`, clustered by sample, at the options' robot error.
  int stride = 1;  // Every stride-th arc point was kept (BaseCloudOptions::max_points).
};

// The arc inliers (arcs[i].inliers) of every sample i with used[i], mapped to the base frame by
// session.samples[i].base_from_flange * flange_from_sensor, and the sphere they give.
// `arcs` and `used` are in session order. Throws InputError when their sizes differ from the
// session's or max_points < 1.
BaseCloud ComputeBaseCloud(const Session& session, const std::vector<ArcFit>& arcs,
                           const std::vector<bool>& used,
                           const Eigen::Isometry3d& flange_from_sensor,
                           const BaseCloudOptions& options = BaseCloudOptions());

// The same for a result of `session`: its used samples (SampleStatus::kUsed), their arcs, and
// its hand-eye (result.solution.flange_from_sensor). Throws InputError when the result has
// another number of samples.
BaseCloud ComputeBaseCloud(const Session& session, const CalibrationResult& result,
                           const BaseCloudOptions& options = BaseCloudOptions());

}  // namespace spherecal
