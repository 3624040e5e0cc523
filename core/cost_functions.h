// The Ceres cost functions of the refining solvers (hand_eye.cc): each with its maths above a
// templated operator(), a static Create() and its measurements copied in (a cost function
// outlives nothing it points to). Residuals are whitened by a square-root information matrix
// L (L^T L = Sigma^-1). Their Jacobians are checked against numeric differentiation
// (cost_functions_test.cc).
#pragma once

#include <utility>
#include <vector>

#include <ceres/autodiff_cost_function.h>
#include <ceres/dynamic_autodiff_cost_function.h>
#include <ceres/rotation.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/hand_eye.h"

namespace spherecal {

// One sphere-centre observation in the errors-in-variables model (README), whitened:
//   p_i(R) = u_i + s_i PlaneDepth(R, r_i) e_n            (METHOD.md eq. 5, sensor frame)
//   x_i = R_m,i (Exp(w) R0 p_i(R) + T_t) + T_m,i + b_g + J_g d_i - c,     r_i = L_i x_i,
// w the rotation correction about the flange axes (rad), T_t the hand-eye translation (mm),
// c the sphere centre (mm), R the radius (mm, constant unless estimated), and the robot's
// pose-dependent error at the sample's orientation to first order: an offset b_g plus a
// gradient J_g (row-major 3x3) times d_i = T_m,i - mean of the group's T_m;
// group[0..2] = b_g, group[3..11] = J_g. L_i is fixed at the linearisation point.
// Parameter blocks: w (3), T_t (3), c (3), R (1), group (12); 3 residuals.
class EivCenterCost {
 public:
  EivCenterCost(const CenterObservation& o, const Eigen::Matrix3d& r0,
                const Eigen::Matrix3d& sqrt_information, const Eigen::Vector3d& d)
      : circle_center_(o.circle_center),
        circle_radius_(o.circle_radius),
        side_(o.side),
        normal_axis_(o.normal_axis),
        base_from_flange_(o.base_from_flange),
        r0_(r0),
        l_(sqrt_information),
        d_(d) {}

  template <typename T>
  bool operator()(const T* w, const T* tt, const T* c, const T* radius, const T* group,
                  T* residual) const {
    Eigen::Matrix<T, 3, 1> p = circle_center_.cast<T>();
    p[normal_axis_] += T(static_cast<double>(side_)) * PlaneDepth(radius[0], T(circle_radius_));
    const Eigen::Matrix<T, 3, 1> v = r0_.cast<T>() * p;
    Eigen::Matrix<T, 3, 1> rv;
    ceres::AngleAxisRotatePoint(w, v.data(), rv.data());
    const Eigen::Matrix<T, 3, 1> t(tt[0], tt[1], tt[2]);
    const Eigen::Matrix<T, 3, 1> cc(c[0], c[1], c[2]);
    Eigen::Matrix<T, 3, 1> e(group[0], group[1], group[2]);
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) e[r] += group[3 + 3 * r + k] * d_[k];
    }
    const Eigen::Matrix<T, 3, 1> x = base_from_flange_.linear().cast<T>() * (rv + t) +
                                     base_from_flange_.translation().cast<T>() + e - cc;
    Eigen::Map<Eigen::Matrix<T, 3, 1>> out(residual);
    out = l_.cast<T>() * x;
    return true;
  }

  static ceres::CostFunction* Create(const CenterObservation& o, const Eigen::Matrix3d& r0,
                                     const Eigen::Matrix3d& sqrt_information,
                                     const Eigen::Vector3d& d) {
    return new ceres::AutoDiffCostFunction<EivCenterCost, 3, 3, 3, 3, 1, 12>(
        new EivCenterCost(o, r0, sqrt_information, d));
  }

 private:
  Eigen::Vector3d circle_center_;
  double circle_radius_;
  int side_;
  int normal_axis_;
  Eigen::Isometry3d base_from_flange_;
  Eigen::Matrix3d r0_, l_;
  Eigen::Vector3d d_;
};

// The prior on one orientation's robot error (EivCenterCost's group block), whitened:
//   r = [b_g / sigma_offset, J_g / sigma_gradient]  (12 residuals, 1 block of 12).
class GroupErrorPrior {
 public:
  GroupErrorPrior(double sigma_offset_mm, double sigma_gradient)
      : inv_offset_(1.0 / sigma_offset_mm), inv_gradient_(1.0 / sigma_gradient) {}

  template <typename T>
  bool operator()(const T* group, T* residual) const {
    for (int k = 0; k < 3; ++k) residual[k] = group[k] * inv_offset_;
    for (int k = 3; k < 12; ++k) residual[k] = group[k] * inv_gradient_;
    return true;
  }

  static ceres::CostFunction* Create(double sigma_offset_mm, double sigma_gradient) {
    return new ceres::AutoDiffCostFunction<GroupErrorPrior, 12, 12>(
        new GroupErrorPrior(sigma_offset_mm, sigma_gradient));
  }

 private:
  double inv_offset_, inv_gradient_;
};

// A prior on the hand-eye and the sphere centre (verify: the reference they are checked
// against), whitened:
//   r = L [w; T_t - T_ref; c - c_ref],
// w the rotation correction about the flange axes from the reference rotation (rad), T_t the
// translation (mm), c the sphere centre (mm), L the square-root information of the prior's 9x9
// covariance. Parameter blocks: w (3), T_t (3), c (3); 9 residuals.
class ReferencePriorCost {
 public:
  ReferencePriorCost(const Eigen::Vector3d& reference_translation,
                     const Eigen::Vector3d& reference_centre,
                     const Eigen::Matrix<double, 9, 9>& sqrt_information)
      : t_ref_(reference_translation), c_ref_(reference_centre), l_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* w, const T* tt, const T* c, T* residual) const {
    Eigen::Matrix<T, 9, 1> d;
    for (int k = 0; k < 3; ++k) {
      d[k] = w[k];
      d[3 + k] = tt[k] - T(t_ref_[k]);
      d[6 + k] = c[k] - T(c_ref_[k]);
    }
    Eigen::Map<Eigen::Matrix<T, 9, 1>> out(residual);
    out = l_.cast<T>() * d;
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& reference_translation,
                                     const Eigen::Vector3d& reference_centre,
                                     const Eigen::Matrix<double, 9, 9>& sqrt_information) {
    return new ceres::AutoDiffCostFunction<ReferencePriorCost, 9, 3, 3, 3>(
        new ReferencePriorCost(reference_translation, reference_centre, sqrt_information));
  }

 private:
  Eigen::Vector3d t_ref_, c_ref_;
  Eigen::Matrix<double, 9, 9> l_;
};

// One profile point in the point-level fit (METHOD.md section 6), in mm:
//   e_ij = ||R_m,i (Exp(w) R0 q_ij + T_t) + T_m,i - c|| - R,
// with R0 q_ij given as one vector (the point in the flange orientation of the start). The
// norm is taken of |x|^2 + 1e-18 mm^2, finite in its derivative at x = 0.
// Parameter blocks: w (3), T_t (3), c (3), R (1); 1 residual.
class PointCost {
 public:
  PointCost(const Eigen::Isometry3d& base_from_flange, const Eigen::Vector3d& r0_q)
      : base_from_flange_(base_from_flange), r0q_(r0_q) {}

  template <typename T>
  bool operator()(const T* w, const T* tt, const T* c, const T* radius, T* residual) const {
    using std::sqrt;
    const Eigen::Matrix<T, 3, 1> v = r0q_.cast<T>();
    Eigen::Matrix<T, 3, 1> rv;
    ceres::AngleAxisRotatePoint(w, v.data(), rv.data());
    const Eigen::Matrix<T, 3, 1> t(tt[0], tt[1], tt[2]);
    const Eigen::Matrix<T, 3, 1> x = base_from_flange_.linear().cast<T>() * (rv + t) +
                                     base_from_flange_.translation().cast<T>() -
                                     Eigen::Matrix<T, 3, 1>(c[0], c[1], c[2]);
    residual[0] = sqrt(x.squaredNorm() + T(1e-18)) - radius[0];
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Isometry3d& base_from_flange,
                                     const Eigen::Vector3d& r0_q) {
    return new ceres::AutoDiffCostFunction<PointCost, 1, 3, 3, 3, 1>(
        new PointCost(base_from_flange, r0_q));
  }

 private:
  Eigen::Isometry3d base_from_flange_;
  Eigen::Vector3d r0q_;
};

// The geometric distances of n points to a sphere (FitSphere, core/base_cloud.h), one
// residual each:
//   e_k = ||x_k - c|| - R,
// x_k the points (mm, fixed), c the sphere centre (mm) and R its radius (mm). The norm is taken
// of |x_k - c|^2 + 1e-18 mm^2, finite in its derivative at x_k = c. All points in one residual
// block: a block per point cost ~4x the time in Ceres' bookkeeping (~9000 points a fit).
// Parameter block: (c, R) (4); n residuals (a DynamicAutoDiffCostFunction).
class SphereDistanceCost {
 public:
  explicit SphereDistanceCost(std::vector<Eigen::Vector3d> points) : points_(std::move(points)) {}

  template <typename T>
  bool operator()(T const* const* params, T* residuals) const {
    using std::sqrt;
    const T* p = params[0];
    const Eigen::Matrix<T, 3, 1> c(p[0], p[1], p[2]);
    for (size_t k = 0; k < points_.size(); ++k) {
      const Eigen::Matrix<T, 3, 1> d = points_[k].cast<T>() - c;
      residuals[k] = sqrt(d.squaredNorm() + T(1e-18)) - p[3];
    }
    return true;
  }

  static ceres::CostFunction* Create(std::vector<Eigen::Vector3d> points) {
    const int n = static_cast<int>(points.size());
    auto* f = new ceres::DynamicAutoDiffCostFunction<SphereDistanceCost, 4>(
        new SphereDistanceCost(std::move(points)));
    f->AddParameterBlock(4);
    f->SetNumResiduals(n);
    return f;
  }

 private:
  std::vector<Eigen::Vector3d> points_;
};

}  // namespace spherecal
