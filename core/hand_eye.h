// Hand-eye solvers (METHOD.md sections 3-7). Each takes sphere-centre observations (one per
// sample, from the arc fits) or raw laser points and returns flange_from_sensor and the sphere
// centre in the base frame.
#pragma once

#include <atomic>
#include <string>
#include <vector>

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/methods.h"

namespace spherecal {

// METHOD.md eq. 5: the distance from a laser plane cutting a circle of radius r to the centre
// of a sphere of radius R, sqrt(R^2 - r^2); 0 where the plane would pass outside the sphere
// (r >= R, and within 1e-12 mm^2 of it, where the square root's derivative is unbounded).
// Templated for Ceres' Jets.
template <typename T>
T PlaneDepth(const T& sphere_radius, const T& circle_radius) {
  using std::sqrt;
  const T h2 = sphere_radius * sphere_radius - circle_radius * circle_radius;
  return h2 > T(1e-12) ? T(sqrt(h2)) : T(0.0);
}

// One sample as the solvers see it.
struct CenterObservation {
  Eigen::Isometry3d base_from_flange = Eigen::Isometry3d::Identity();  // Commanded pose, mm.
  Eigen::Vector3d circle_center = Eigen::Vector3d::Zero();  // Arc centre in the sensor frame
                                                            // (normal coordinate 0), mm.
  double circle_radius = 0.0;                               // r, mm.
  int side = 1;                                             // Sign s of METHOD.md section 2.
  int normal_axis = 0;                                      // Sensor axis normal to the plane.
  // Covariance of the arc fit (in-plane centre u, v and r), mm^2; u, v along the two in-plane
  // sensor axes in increasing axis order.
  Eigen::Matrix3d circle_covariance = Eigen::Matrix3d::Identity() * 1e-4;
  int group = -1;  // Translation group index, -1 if the sample is alone at its orientation.
  // The sample's (ordinary or robust) points in the sensor frame, mm; only for the point fit.
  std::vector<Eigen::Vector3d> points;

  // Sphere centre in the sensor frame for a sphere of radius R (METHOD.md eq. 5):
  // circle centre + s * PlaneDepth(R, r) along the normal.
  Eigen::Vector3d SensorCenter(double sphere_radius) const;
  // Covariance of SensorCenter from the arc fit's (u, v, r) covariance, mm^2 (bounded where
  // r -> R, see hand_eye.cc).
  Eigen::Matrix3d SensorCenterCovariance(double sphere_radius) const;
};

// The cross-product matrix [v]x (Skew(v) * u = v x u).
Eigen::Matrix3d Skew(const Eigen::Vector3d& v);
// The rotation of rotation vector w (angle |w| about w / |w|).
Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& w);

struct HandEyeSolution {
  Eigen::Isometry3d flange_from_sensor = Eigen::Isometry3d::Identity();
  Eigen::Vector3d sphere_center = Eigen::Vector3d::Zero();  // Base frame, mm.
  double sphere_radius = 0.0;                               // mm.
  // Covariance of [rotation vector about the flange axes (rad, 3), translation (mm, 3), sphere
  // centre (mm, 3), radius (mm, 1 if estimated)]. Empty when not computed.
  Eigen::MatrixXd covariance;
  double condition_number = 0.0;  // Of the translation stage's linear system (paper method).
  double variance_factor = 1.0;   // A-posteriori variance factor the covariance was scaled by.
  int iterations = 0;
  std::vector<std::string> warnings;
};

// Davenport/Horn: the rotation R minimising sum_k ||R a_k - b_k||^2 (unit quaternion,
// eigenvector of the largest eigenvalue of the symmetric 4x4 matrix). If `mirror_better` is
// given it is set when an improper orthogonal matrix (det -1) would fit markedly better: the
// data are mirrored (wrong sides or axis order).
Eigen::Matrix3d HornRotation(const std::vector<Eigen::Vector3d>& a,
                             const std::vector<Eigen::Vector3d>& b, bool* mirror_better = nullptr);

// The largest eigenvalue of Davenport's matrix of S = sum b_k a_k^T: max over rotations R of
// sum b_k^T R a_k (used for O(1) residual updates while searching sign patterns).
double DavenportMaxEigenvalue(const Eigen::Matrix3d& s);

// Translation and sphere centre for a known rotation, by least squares over all samples at
// once: R_m,i T_t - c = -(R_m,i R_t p_i + T_m,i) (METHOD.md section 4), solved by a
// column-pivoting QR. Sets condition_number (ratio of extreme singular values).
void SolveTranslationAndCenter(const std::vector<CenterObservation>& obs,
                               const std::vector<double>& weights, double sphere_radius,
                               HandEyeSolution* solution);

// The paper's two-stage method: rotation from the difference vectors of every translation
// group (Horn), translation and centre by least squares; the small orientation drift inside a
// group is carried by iterating the two stages. Samples with weight 0 are ignored.
// Throws CalibrationError when the groups cannot determine the rotation.
HandEyeSolution SolvePaper(const std::vector<CenterObservation>& obs,
                           const std::vector<double>& weights, double sphere_radius);

// Closed-form start for arbitrary poses (METHOD.md section 7): R_m,i M p_i + R_m,i T_t - c =
// -T_m,i, linear in (M, T_t, c); M projected onto SO(3), then T_t and c solved again.
HandEyeSolution SolveClosedForm(const std::vector<CenterObservation>& obs,
                                const std::vector<double>& weights, double sphere_radius);

// Sum of squared residuals of the closed form's linear system (a consistency measure for a
// sign pattern: zero for noise-free data with the right signs); infinity if rank-deficient.
double ClosedFormResidual(const std::vector<CenterObservation>& obs,
                          const std::vector<double>& weights, double sphere_radius);

// How one Ceres refinement runs and when it counts as converged; SolveEiv, SolvePointFit and
// Verify's change estimate run their problems through one routine with these
// (core/refine.h).
struct RefineOptions {
  // Ceres iterations allowed per solve; a solve that has not converged by then throws
  // CalibrationError (its residual would be a guess). Default 50.
  int max_iterations = 50;
  double function_tolerance = 1e-12;   // Ceres' relative cost change to stop. Default 1e-12.
  double parameter_tolerance = 1e-12;  // Ceres' relative step size to stop. Default 1e-12.
  double gradient_tolerance = 1e-14;   // Ceres' max-norm of the gradient to stop. Default 1e-14.
  // When set, another thread may store true to stop the solve at the next Ceres iteration;
  // the solve then throws SolveCancelled. Default none.
  const std::atomic<bool>* cancel = nullptr;
  // When set, incremented at every Ceres iteration (progress for a UI). Default none.
  std::atomic<int>* iterations = nullptr;

  // True if every field is in range; otherwise false with *error naming the field.
  bool IsValid(std::string* error) const;
};

struct EivOptions {
  double robot_position_sigma_mm = 0.05;      // Prior robot position error, mm. Default 0.05.
  double robot_orientation_sigma_deg = 0.01;  // Prior robot orientation error, deg. Default 0.01.
  bool estimate_radius = false;               // Also estimate R. Default false.
  bool estimate_variance = true;  // Scale the robot error so chi^2/dof = 1. Default true.
  // Robust loss on the whitened centre residuals. Default huber.
  RobustLoss loss = RobustLoss::kHuber;
  double loss_scale = 3.0;   // Where the loss starts to down-weight, sigmas. Default 3.
  int outer_iterations = 3;  // Re-linearisations of the weights. Default 3.
  // The robot's error at one flange orientation is modelled to first order, as an offset b_g
  // plus a gradient J_g over the group's positions, with priors tied to the estimated per-pose
  // position sigma: sigma_b = offset_prior_factor * sigma, sigma_J = gradient_prior_factor *
  // sigma / gradient_length_mm. The factors were chosen by the coverage study (README): with
  // them the true errors fall inside +-1 sigma in 60-76% of cases in every noise regime.
  double offset_prior_factor = 2.0;    // Default 2.
  double gradient_prior_factor = 2.0;  // Default 2.
  double gradient_length_mm = 100.0;   // Default 100 mm.
  // The covariance comes from Ceres' dense SVD up to this many parameters (9 or 10 plus 12 per
  // orientation), beyond from the Schur complement over the robot-error blocks: equal to 1e-6
  // at full rank (EivCovarianceTest), O(n) where the SVD is O(n^3) (10^4 samples: 9 minutes;
  // the sample session's 30: 13 M instructions, a tenth of the whole calibrate). Default 0:
  // always the Schur complement.
  int dense_covariance_max_parameters = 0;
  // How each re-linearisation's Ceres solve runs and stops. Default: RefineOptions' defaults
  // (50 iterations, tolerances 1e-12 / 1e-12 / 1e-14).
  RefineOptions refine;
};

// The default method: errors-in-variables weighted least squares on the sphere-centre
// observations. Each observation's covariance is the arc fit's, propagated through eq. 5
// (large where r -> R), plus the robot's per-pose error (position, and orientation acting on
// the lever arm), scaled so that chi^2/dof = 1; a random offset and gradient per flange
// orientation model the robot's pose-dependent error. Solved with Ceres (dense Schur) from
// `start`; the covariance is Ceres' and includes the robot error. variance_factor is the
// estimated per-pose position sigma over its prior.
HandEyeSolution SolveEiv(const std::vector<CenterObservation>& obs,
                         const std::vector<double>& weights, double sphere_radius,
                         const HandEyeSolution& start, const EivOptions& options);

struct PointFitOptions {
  double point_sigma_mm = 0.02;  // Assumed point noise for the covariance scale. Default 0.02.
  bool estimate_radius = false;  // Also estimate R. Default false.
  // Robust loss on the point residuals. Default cauchy.
  RobustLoss loss = RobustLoss::kCauchy;
  double loss_scale_mm = 0.1;  // Where the loss starts to down-weight, mm. Default 0.1.
  // How each of the two passes' Ceres solve runs and stops: 100 iterations, tolerances
  // 1e-14 / 1e-14 / 1e-16 (the point residuals are many and small). Default those.
  RefineOptions refine = {100, 1e-14, 1e-14, 1e-16, nullptr, nullptr};
};

// Joint refinement over raw points (METHOD.md section 6): minimises sum rho(e_ij^2),
// e_ij = ||R_m,i (R_t q_ij + T_t) + T_m,i - c|| - R, over rotation, translation, centre (and R).
HandEyeSolution SolvePointFit(const std::vector<CenterObservation>& obs,
                              const std::vector<double>& weights, double sphere_radius,
                              const HandEyeSolution& start, const PointFitOptions& options);

}  // namespace spherecal
