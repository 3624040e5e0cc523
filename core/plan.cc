#include "core/plan.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "core/arc_fit.h"
#include "core/calibration.h"
#include "core/error.h"
#include "core/hand_eye.h"

namespace spherecal {
namespace {

// The parameters the model is scored over: hand-eye rotation (rad) and translation (mm), the
// sphere centre (mm), and the coefficients of the robot's smooth error (RobotErrorModel) in a
// basis: per wavelength of a 3-point Gauss-Legendre rule over its range, per component k, the
// cosine and sine of 2 pi p[smooth_axis[k]] / lambda (mm). With prior variances
// smooth_mm^2 / 2 times the rule's weights the basis has the model's covariance between any two
// positions (within 1e-3 smooth_mm^2 / 2 up to 1 m apart).
constexpr int kHandEyeParams = 9;
constexpr int kWaves = 3;
constexpr int kParams = kHandEyeParams + 6 * kWaves;
using InformationMatrix = Eigen::Matrix<double, kParams, kParams>;
using Jacobian = Eigen::Matrix<double, 3, kParams>;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix9d = Eigen::Matrix<double, kHandEyeParams, kHandEyeParams>;
constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr int kRays = 96;  // Rays cast per candidate (the sensor's columns are scaled to).

// The rule's wavelengths (mm) and weights (summing to 1).
std::array<std::pair<double, double>, kWaves> Waves(const RobotErrorModel& robot) {
  const double mid = 0.5 * (robot.wavelength_mm[0] + robot.wavelength_mm[1]);
  const double half = 0.5 * (robot.wavelength_mm[1] - robot.wavelength_mm[0]);
  const double x = std::sqrt(0.6);
  return {{{mid - half * x, 5.0 / 18.0}, {mid, 8.0 / 18.0}, {mid + half * x, 5.0 / 18.0}}};
}

Eigen::Matrix3d Rot(const Eigen::Vector3d& axis, double deg) {
  return Eigen::AngleAxisd(deg * kDeg, axis.normalized()).toRotationMatrix();
}

// What the sensor sees of the sphere from base_from_flange: the observation the solvers would
// get (circle centre and radius in the sensor frame, their covariance from the points on the
// arc), or nullopt. `usable` (the plan's poses): an arc the sensor fits well (kRays rays, the
// sensor's columns scaled to; ExpectedRatio's limits). Otherwise (the prediction for any poses,
// e.g. the paper plan's edge-to-edge sweeps): every arc the arc fit accepts (ArcFitOptions'
// fewest points, span and r/R), cast with every column of the sensor as the simulator does.
std::optional<CenterObservation> Observe(const PlanCell& cell, const PlanOptions& o,
                                         const Eigen::Isometry3d& base_from_flange,
                                         bool usable = true) {
  const double radius = cell.sphere_radius_mm;
  const Eigen::Isometry3d base_from_sensor = base_from_flange * cell.flange_from_sensor;
  const Eigen::Vector3d q = base_from_sensor.inverse() * cell.sphere_center;
  const double h = q.x();
  if (std::abs(h) >= radius) return std::nullopt;
  const double r = std::sqrt(radius * radius - h * h);
  const ArcFitOptions fit;
  if (usable ? (r / radius < 0.3 || r / radius > 0.97) : r / radius < fit.min_r_over_R) {
    return std::nullopt;
  }
  const int rays = usable ? kRays : cell.sensor.columns;
  const double lo = o.depth ? (*o.depth)[0] : cell.sensor.min_range_mm;
  const double hi = o.depth ? (*o.depth)[1] : cell.sensor.max_range_mm;
  double half = cell.sensor.half_angle_deg * kDeg;
  if (o.fov_width_mm > 0) {
    // The width is the profile's at the start's distance to the sphere: the fan's angle.
    const double z0 =
        (cell.start * cell.flange_from_sensor).inverse().operator*(cell.sphere_center).z();
    if (z0 > 0) half = std::atan(0.5 * o.fov_width_mm / z0);
  }
  const Eigen::Vector2d c(q.y(), q.z());
  Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
  int hits = 0;
  double a_min = INFINITY, a_max = -INFINITY;
  for (int k = 0; k < rays; ++k) {
    const double theta = -half + 2.0 * half * k / (rays - 1);
    const Eigen::Vector2d d(std::sin(theta), std::cos(theta));
    // The ray t d (t > 0) against the circle |p - c| = r in the plane.
    const double b = -d.dot(c);
    const double disc = b * b - (c.squaredNorm() - r * r);
    if (disc < 0) continue;
    const double t = -b - std::sqrt(disc);
    if (t < lo || t > hi) continue;
    const Eigen::Vector2d p = t * d;
    const Eigen::Vector2d u = (p - c) / r;
    const Eigen::Vector3d j(-u.x(), -u.y(), -1.0);
    jtj += j * j.transpose();
    const double a = std::atan2(u.y(), u.x());
    a_min = std::min(a_min, a);
    a_max = std::max(a_max, a);
    ++hits;
  }
  if (usable ? hits < kRays / 4 || (a_max - a_min) < 60.0 * kDeg
             : hits < fit.min_arc_points || (a_max - a_min) < fit.min_arc_span_deg * kDeg) {
    return std::nullopt;
  }
  CenterObservation obs;
  obs.base_from_flange = base_from_flange;
  obs.normal_axis = 0;
  obs.circle_center = Eigen::Vector3d(0.0, q.y(), q.z());
  obs.circle_radius = r;
  obs.side = h >= 0 ? 1 : -1;
  // The sensor's columns on the arc, as many as the rays in proportion.
  const double columns = static_cast<double>(cell.sensor.columns) / rays;
  obs.circle_covariance = (jtj * columns).inverse() * (o.sensor_noise_mm * o.sensor_noise_mm);
  if (!obs.circle_covariance.allFinite()) return std::nullopt;
  return obs;
}

// One observation in the model, at the cell's hand-eye: the Jacobian of x_i - c in the
// parameters, and the parts of the centre's covariance that are its own.
struct Term {
  Jacobian j;
  Eigen::Matrix3d sensor;    // The arc fit's, propagated through eq. 5 (base frame).
  Eigen::Matrix3d lever;     // R_m [l]x [l]x^T R_m^T, l the centre's lever in the flange frame.
  Eigen::Vector3d position;  // The flange's (base frame).

  // The centre's own covariance with a per-pose robot error of `position_mm` (1 sigma per axis)
  // and `orientation_rad` (about each flange axis, acting on the lever).
  Eigen::Matrix3d Own(double position_mm, double orientation_rad) const {
    return sensor + Eigen::Matrix3d::Identity() * (position_mm * position_mm) +
           lever * (orientation_rad * orientation_rad);
  }
  Eigen::Matrix3d Own(const PlanOptions& o) const {
    return Own(o.robot.repeatability_mm, o.robot.orientation_deg * kDeg);
  }
};

Term MakeTerm(const PlanCell& cell, const PlanOptions& o, const CenterObservation& obs) {
  const double radius = cell.sphere_radius_mm;
  const Eigen::Matrix3d& rm = obs.base_from_flange.linear();
  const Eigen::Matrix3d& r0 = cell.flange_from_sensor.linear();
  const Eigen::Vector3d rp = r0 * obs.SensorCenter(radius);
  const Eigen::Vector3d lever = rp + cell.flange_from_sensor.translation();
  Term t;
  t.j.setZero();
  t.j.leftCols<3>() = -rm * Skew(rp);
  t.j.middleCols<3>(3) = rm;
  t.j.middleCols<3>(6) = -Eigen::Matrix3d::Identity();
  t.position = obs.base_from_flange.translation();
  // The robot's smooth error at the flange position (relative to the start's: the basis is
  // the same for any origin, this keeps its phases small).
  const auto waves = Waves(o.robot);
  for (int q = 0; q < kWaves; ++q) {
    const double w = 2.0 * 3.14159265358979323846 / waves[q].first;
    for (int k = 0; k < 3; ++k) {
      const int axis = o.robot.smooth_axis[k];
      const double x = w * (t.position[axis] - cell.start.translation()[axis]);
      t.j(k, kHandEyeParams + 6 * q + 2 * k) = std::cos(x);
      t.j(k, kHandEyeParams + 6 * q + 2 * k + 1) = std::sin(x);
    }
  }
  t.sensor = rm * r0 * obs.SensorCenterCovariance(radius) * r0.transpose() * rm.transpose();
  t.lever = rm * Skew(lever) * Skew(lever).transpose() * rm.transpose();
  return t;
}

// The robot's offset per flange orientation: variance per axis (a random direction).
double OffsetVariance(const PlanOptions& o) { return o.robot.offset_mm * o.robot.offset_mm / 3.0; }

// The information of one group of observations (sharing the robot's offset at their
// orientation).
InformationMatrix GroupInformation(const PlanCell& cell, const PlanOptions& o,
                                   const std::vector<CenterObservation>& group) {
  const int k = static_cast<int>(group.size());
  Eigen::MatrixXd j(3 * k, kParams);
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(3 * k, 3 * k);
  const double offset = OffsetVariance(o);
  for (int a = 0; a < k; ++a) {
    const Term t = MakeTerm(cell, o, group[a]);
    j.middleRows<3>(3 * a) = t.j;
    cov.block<3, 3>(3 * a, 3 * a) += t.Own(o);
    for (int b = 0; b < k; ++b) {
      cov.block<3, 3>(3 * a, 3 * b) += Eigen::Matrix3d::Identity() * offset;
    }
  }
  return j.transpose() * cov.ldlt().solve(j);
}

// The prior variances of the smooth error's coefficients (mm^2; at least 1e-12, so that the
// information stays invertible without one).
Eigen::Matrix<double, 6 * kWaves, 1> SmoothPrior(const PlanOptions& o) {
  Eigen::Matrix<double, 6 * kWaves, 1> v;
  const auto waves = Waves(o.robot);
  for (int q = 0; q < kWaves; ++q) {
    v.segment<6>(6 * q).setConstant(
        std::max(1e-12, 0.5 * o.robot.smooth_mm * o.robot.smooth_mm * waves[q].second));
  }
  return v;
}

// The priors of the model: the smooth error's coefficients and, so that the information is
// invertible from the start, 1 rad, 1 m and 1 m on the rest (no information in effect).
InformationMatrix PriorInformation(const PlanOptions& o) {
  InformationMatrix p = InformationMatrix::Zero();
  for (int k = 0; k < 3; ++k) p(k, k) = 1.0;
  for (int k = 3; k < kHandEyeParams; ++k) p(k, k) = 1e-6;
  p.bottomRightCorner<6 * kWaves, 6 * kWaves>().diagonal() = SmoothPrior(o).cwiseInverse();
  return p;
}

// The weights of the scalar minimised: the translation variances plus the rotation variances
// as displacements at 600 mm (mm^2; a tool or a measurement that far from the flange: chosen on
// the simulator, where it gave the best plan of 250, 400 and 600 mm).
Eigen::Matrix<double, kParams, 1> ObjectiveWeights() {
  Eigen::Matrix<double, kParams, 1> d = Eigen::Matrix<double, kParams, 1>::Zero();
  for (int k = 0; k < 3; ++k) d[k] = 600.0 * 600.0;
  for (int k = 3; k < 6; ++k) d[k] = 1.0;
  return d;
}

Vector6d StdOfCovariance(const Matrix9d& cov) {
  Vector6d s;
  for (int k = 0; k < 3; ++k) {
    s[k] = std::sqrt(std::max(0.0, cov(k, k))) / kDeg;
    s[3 + k] = std::sqrt(std::max(0.0, cov(3 + k, 3 + k)));
  }
  return s;
}

// The covariance of [w, T, c] that the default method gives from the observations `terms`
// (group[i]: the translation group of i, -1 alone) when their errors are the model's. The
// method (SolveEiv) weighs the centres by its own model: each its arc fit's covariance plus a
// per-pose robot error sigma (and sigma times its deg-to-mm ratio on the lever), an offset
// (prior 2 sigma) and a gradient (2 sigma per 100 mm) per flange orientation, sigma scaled so
// that chi^2 / dof = 1. To first order its estimate is K y, y the centres; K from those
// weights, so that its covariance is K Sigma K^T with Sigma the model's (the sandwich): per
// pose, the offset shared per orientation, the smooth error shared by all. Sigma is taken
// where the expected chi^2 / dof is 1 after the method's variance steps. Per orientation with
// S_i the method's per-pose covariance, G_i = [I, I (x) d_i^T] its offset and gradient and
// C = P^-1 + sum G^T S^-1 G: the weighted Jacobian L_i = S_i^-1 (J_i - G_i C^-1 sum G^T S^-1 J),
// H = sum J^T L, K_i = H^-1 L_i^T; all in O(poses).
std::optional<Matrix9d> MethodCovariance(const PlanOptions& o, const std::vector<Term>& terms,
                                         const std::vector<int>& group) {
  const size_t n = terms.size();
  if (3 * n <= static_cast<size_t>(kHandEyeParams)) return std::nullopt;
  using Matrix12d = Eigen::Matrix<double, 12, 12>;
  using Matrix3x12 = Eigen::Matrix<double, 3, 12>;
  using Matrix3x9 = Eigen::Matrix<double, 3, kHandEyeParams>;
  using Smooth = Eigen::Matrix<double, 3, 6 * kWaves>;
  const CalibrationOptions method;
  const EivOptions eiv;
  const double rot_per_pos = method.robot_accuracy_deg * kDeg / method.robot_accuracy_mm;
  const double offset = OffsetVariance(o);
  const Eigen::Matrix<double, 6 * kWaves, 1> smooth_prior = SmoothPrior(o);
  // The orientations: translation groups, and each lone pose.
  std::map<long, std::vector<size_t>> orientations;
  for (size_t i = 0; i < n; ++i) {
    orientations[group[i] >= 0 ? group[i] : -1 - static_cast<long>(i)].push_back(i);
  }
  std::vector<Matrix3x12> g(n);
  for (const auto& [key, members] : orientations) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (size_t i : members) mean += terms[i].position;
    mean /= static_cast<double>(members.size());
    for (size_t i : members) {
      const Eigen::Vector3d d = terms[i].position - mean;
      g[i].setZero();
      g[i].leftCols<3>().setIdentity();
      for (int r = 0; r < 3; ++r) g[i].block<1, 3>(r, 3 + 3 * r) = d.transpose();
    }
  }
  double sigma = method.robot_accuracy_mm;
  Matrix9d cov;
  for (int step = 0;; ++step) {
    const double sigma_offset = std::max(eiv.offset_prior_factor * sigma, 1e-6);
    const double sigma_gradient =
        std::max(eiv.gradient_prior_factor * sigma / eiv.gradient_length_mm, 1e-9);
    std::vector<Eigen::Matrix3d> s_inv(n);
    std::vector<Matrix3x9> l(n);
    double share = 0.0, trace_w_sigma = 0.0;
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Matrix3d s = terms[i].Own(sigma, rot_per_pos * sigma);
      s_inv[i] = s.inverse();
      share += (s - terms[i].sensor).trace() / s.trace();
      trace_w_sigma += (s_inv[i] * terms[i].Own(o)).trace();
    }
    Matrix9d h = Matrix9d::Zero();
    Eigen::Matrix<double, 6 * kWaves, kHandEyeParams> smooth_l =
        Eigen::Matrix<double, 6 * kWaves, kHandEyeParams>::Zero();
    Eigen::Matrix<double, 6 * kWaves, 6 * kWaves> smooth_w =
        Eigen::Matrix<double, 6 * kWaves, 6 * kWaves>::Zero();
    Matrix9d middle = Matrix9d::Zero();
    for (const auto& [key, members] : orientations) {
      Matrix12d c = Matrix12d::Zero();
      c.diagonal().head<3>().setConstant(1.0 / (sigma_offset * sigma_offset));
      c.diagonal().tail<9>().setConstant(1.0 / (sigma_gradient * sigma_gradient));
      Eigen::Matrix<double, 12, kHandEyeParams> gj =
          Eigen::Matrix<double, 12, kHandEyeParams>::Zero();
      Eigen::Matrix<double, 12, 3> gs = Eigen::Matrix<double, 12, 3>::Zero();
      Eigen::Matrix<double, 12, 6 * kWaves> gb = Eigen::Matrix<double, 12, 6 * kWaves>::Zero();
      Eigen::Matrix3d s_sum = Eigen::Matrix3d::Zero();
      Matrix12d gdg = Matrix12d::Zero();
      for (size_t i : members) {
        const Eigen::Matrix<double, 12, 3> gt_s = g[i].transpose() * s_inv[i];
        const Smooth b = terms[i].j.rightCols<6 * kWaves>();
        c += gt_s * g[i];
        gj += gt_s * terms[i].j.leftCols<kHandEyeParams>();
        gs += gt_s;
        gb += gt_s * b;
        s_sum += s_inv[i];
        gdg += gt_s * terms[i].Own(o) * gt_s.transpose();
        smooth_w += b.transpose() * s_inv[i] * b;
      }
      const Eigen::LDLT<Matrix12d> c_inv(c);
      const Eigen::Matrix<double, 12, kHandEyeParams> cgj = c_inv.solve(gj);
      Matrix3x9 l_sum = Matrix3x9::Zero();
      for (size_t i : members) {
        l[i] = s_inv[i] * (terms[i].j.leftCols<kHandEyeParams>() - g[i] * cgj);
        h += terms[i].j.leftCols<kHandEyeParams>().transpose() * l[i];
        middle += l[i].transpose() * terms[i].Own(o) * l[i];
        smooth_l += terms[i].j.rightCols<6 * kWaves>().transpose() * l[i];
        l_sum += l[i];
      }
      middle += l_sum.transpose() * l_sum * offset;
      // tr(W Sigma) over this orientation: per pose, the offset's and the smooth error's.
      trace_w_sigma -= c_inv.solve(gdg).trace();
      trace_w_sigma += offset * (s_sum.trace() - (gs.transpose() * c_inv.solve(gs)).trace());
      smooth_w -= gb.transpose() * c_inv.solve(gb);
    }
    middle += smooth_l.transpose() * smooth_prior.asDiagonal() * smooth_l;
    trace_w_sigma += (smooth_prior.asDiagonal() * smooth_w).trace();
    h = 0.5 * (h + h.transpose());
    const Eigen::FullPivLU<Matrix9d> lu(h);
    if (!lu.isInvertible()) return std::nullopt;
    const Matrix9d h_inv = lu.inverse();
    cov = h_inv * middle * h_inv;
    if (step == eiv.outer_iterations || !eiv.estimate_variance) break;
    // The method's variance step (SolveEiv), at the expected chi^2 = tr(W Sigma) -
    // tr(H^-1 L^T Sigma L).
    const double dof = 3.0 * static_cast<double>(n) - kHandEyeParams;
    const double ratio = (trace_w_sigma - (h_inv * middle).trace()) / dof;
    share = std::clamp(share / static_cast<double>(n), 0.05, 1.0);
    const double scale = std::clamp(1.0 + (ratio - 1.0) / share, 0.01, 100.0);
    sigma = std::clamp(sigma * std::sqrt(scale), 1e-4, 10.0);
  }
  return 0.5 * (cov + cov.transpose());
}

// The flange pose whose sensor, turned by `turn` (base frame, about the sphere) from the
// start's orientation, sees the sphere centre at `in_sensor`.
Eigen::Isometry3d PoseSeeing(const PlanCell& cell, const Eigen::Matrix3d& turn,
                             const Eigen::Vector3d& in_sensor) {
  const Eigen::Isometry3d start_sensor = cell.start * cell.flange_from_sensor;
  Eigen::Isometry3d base_from_sensor = Eigen::Isometry3d::Identity();
  base_from_sensor.linear() = turn * start_sensor.linear();
  base_from_sensor.translation() = cell.sphere_center - base_from_sensor.linear() * in_sensor;
  return base_from_sensor * cell.flange_from_sensor.inverse();
}

bool Allowed(const PlanCell& cell, const PlanOptions& o, const Eigen::Isometry3d& pose) {
  const double tilt =
      Eigen::AngleAxisd(cell.start.linear().transpose() * pose.linear()).angle() / kDeg;
  if (tilt > o.max_tilt_deg + 1e-9) return false;
  if (o.box && !o.box->contains(pose.translation())) return false;
  return true;
}

// A sweep of `count` poses at orientation `turn`: the sphere centre moved in the sensor frame
// from `centre` - 0.95 R `direction` to `centre` + 0.95 R `direction` (the direction's x, the
// plane's normal, carries the plane across the sphere; its in-plane part differs per group so
// that the groups' difference vectors are not parallel, as the paper's method needs).
// With `usable` the plane stays 0.3-0.85 R from the centre, on alternating sides (r/R 0.53 to
// 0.95: the arcs the sensor fits well), instead of edge to edge as the paper sweeps.
std::vector<PlannedPose> Sweep(const PlanCell& cell, const Eigen::Matrix3d& turn, int count,
                               const std::string& group, const Eigen::Vector3d& centre,
                               const Eigen::Vector3d& direction, bool usable = false) {
  std::vector<PlannedPose> poses;
  const int pairs = std::max(1, (count + 1) / 2 - 1);
  for (int k = 0; k < count; ++k) {
    const double px =
        usable ? cell.sphere_radius_mm * (0.3 + 0.55 * (k / 2) / static_cast<double>(pairs)) *
                     (k % 2 ? -1.0 : 1.0)
               : cell.sphere_radius_mm * 0.95 * (-1.0 + 2.0 * k / std::max(1, count - 1));
    char id[32];
    std::snprintf(id, sizeof(id), "%s%02d", group.c_str(), k + 1);
    poses.push_back({id, group, PoseSeeing(cell, turn, centre + direction * px)});
  }
  return poses;
}

// The sweep directions of the groups (sensor frame), as the simulator's paper cell has them.
Eigen::Vector3d SweepDirection(int g) {
  const Eigen::Vector3d d[] = {{1.0, 0.25, 0.1}, {1.0, -0.2, 0.3}, {1.0, 0.1, -0.3}};
  return d[g % 3];
}

double StartStandoff(const PlanCell& cell, double* y) {
  const Eigen::Vector3d q = (cell.start * cell.flange_from_sensor).inverse() * cell.sphere_center;
  *y = q.y();
  return q.z();
}

}  // namespace

bool PlanOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (samples < 6 || samples > 10000) return fail("samples: expected 6 to 10000");
  if (!(max_tilt_deg > 0 && max_tilt_deg <= 90)) return fail("max-tilt: expected 0 < deg <= 90");
  if (!(fov_width_mm >= 0 && std::isfinite(fov_width_mm))) {
    return fail("fov-width: expected a width in mm");
  }
  if (depth && !((*depth)[0] > 0 && (*depth)[1] > (*depth)[0] && std::isfinite((*depth)[1]))) {
    return fail("depth: expected 0 < MIN < MAX (mm)");
  }
  if (candidates < 100 || candidates > 1000000) return fail("candidates: expected 100 to 10^6");
  if (groups < 2 || groups > 10) return fail("groups: expected 2 to 10");
  const double sigmas[] = {robot.repeatability_mm, robot.orientation_deg, robot.offset_mm,
                           robot.smooth_mm};
  if (!(sensor_noise_mm > 0 && std::isfinite(sensor_noise_mm)) ||
      std::any_of(std::begin(sigmas), std::end(sigmas),
                  [](double v) { return !(v >= 0 && std::isfinite(v)); })) {
    return fail("noise model: expected a positive point noise and robot sigmas >= 0");
  }
  if (!(robot.wavelength_mm[0] > 0 && robot.wavelength_mm[1] >= robot.wavelength_mm[0] &&
        std::isfinite(robot.wavelength_mm[1])) ||
      std::any_of(robot.smooth_axis.begin(), robot.smooth_axis.end(),
                  [](int a) { return a < 0 || a > 2; })) {
    return fail("noise model: expected wavelengths 0 < MIN <= MAX and axes 0 to 2");
  }
  return true;
}

PlanCell SimulatedPlanCell() {
  PlanCell cell;
  cell.sphere_center = SimulatedSphereCenter();
  cell.sphere_radius_mm = SimulatedSphereRadius();
  cell.flange_from_sensor = PaperHandEye();
  cell.start = SimulatedStartPose();
  return cell;
}

std::optional<double> ExpectedRatio(const PlanCell& cell, const PlanOptions& options,
                                    const Eigen::Isometry3d& base_from_flange) {
  const auto obs = Observe(cell, options, base_from_flange);
  if (!obs) return std::nullopt;
  return obs->circle_radius / cell.sphere_radius_mm;
}

Eigen::Matrix<double, 6, 1> PredictStd(const PlanCell& cell, const PlanOptions& options,
                                       const std::vector<PlannedPose>& poses) {
  std::vector<Term> terms;
  std::vector<std::string> names;
  std::map<std::string, int> count;
  for (const PlannedPose& p : poses) {
    const auto obs = Observe(cell, options, p.base_from_flange, false);
    if (!obs) continue;
    terms.push_back(MakeTerm(cell, options, *obs));
    names.push_back(p.group);
    if (!p.group.empty()) ++count[p.group];
  }
  // A translation group is one of 2 or more poses seen (as Calibrate groups them).
  std::map<std::string, int> index;
  std::vector<int> group(names.size(), -1);
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i].empty() || count[names[i]] < 2) continue;
    group[i] = index.emplace(names[i], static_cast<int>(index.size())).first->second;
  }
  const auto cov = MethodCovariance(options, terms, group);
  if (!cov) return Vector6d::Constant(INFINITY);
  return StdOfCovariance(*cov);
}

std::vector<PlannedPose> PaperPlan(const PlanCell& cell, const PlanOptions& options, int samples) {
  (void)options;
  double y = 0.0;
  const double standoff = StartStandoff(cell, &y);
  const Eigen::Matrix3d s = (cell.start * cell.flange_from_sensor).linear();
  // The simulator's paper cell: turns of 22 and -25 deg about axes fixed in the sensor frame.
  const Eigen::Matrix3d turns[] = {Eigen::Matrix3d::Identity(),
                                   s * Rot(Eigen::Vector3d(1, 0.2, 0), 22.0) * s.transpose(),
                                   s * Rot(Eigen::Vector3d(0.1, 1, 0.3), -25.0) * s.transpose()};
  const char* names[] = {"x", "y", "z"};
  std::vector<PlannedPose> poses;
  for (int g = 0; g < 3; ++g) {
    const int count = samples / 3 + (g < samples % 3 ? 1 : 0);
    for (PlannedPose& p :
         Sweep(cell, turns[g], count, names[g], Eigen::Vector3d(0, y + 3.0 * g - 3.0, standoff),
               SweepDirection(g))) {
      poses.push_back(p);
    }
  }
  return poses;
}

Plan MakePlan(const PlanCell& cell, const PlanOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw InputError("plan: " + error);
  {
    // The start must see the sphere (at any r/R: it is where the sweeps are centred).
    const Eigen::Vector3d q = (cell.start * cell.flange_from_sensor).inverse() * cell.sphere_center;
    if (std::abs(q.x()) >= cell.sphere_radius_mm || q.z() <= 0) {
      throw CalibrationError(
          "plan: from the start pose the laser plane misses the sphere (its centre is at "
          "sensor x " +
          std::to_string(q.x()) + " mm, z " + std::to_string(q.z()) +
          " mm): give a --start at which the sensor sees the sphere, and check --hand-eye");
    }
  }
  Plan plan;
  double y = 0.0;
  const double standoff = StartStandoff(cell, &y);
  const Eigen::Matrix3d s = (cell.start * cell.flange_from_sensor).linear();
  // The groups: the start's orientation, then turns of 0.6 x the largest tilt about the
  // sensor's y and x axes (and more, about axes between, for more groups).
  const int per_group = std::max(3, o.samples / 15);
  InformationMatrix info = PriorInformation(o);
  const char* names = "abcdefghij";
  for (int g = 0; g < o.groups && static_cast<int>(plan.poses.size()) + per_group <= o.samples;
       ++g) {
    const double angle = g == 0 ? 0.0 : 0.6 * o.max_tilt_deg;
    const double phi = (g - 1) * 3.14159265358979323846 / std::max(1, o.groups - 1);
    const Eigen::Vector3d axis_sensor(std::sin(phi), std::cos(phi), 0.0);
    const Eigen::Matrix3d turn = g == 0
                                     ? Eigen::Matrix3d::Identity()
                                     : Eigen::Matrix3d(s * Rot(axis_sensor, angle) * s.transpose());
    std::vector<PlannedPose> sweep =
        Sweep(cell, turn, per_group, std::string(1, names[g]),
              Eigen::Vector3d(0, y + 3.0 * g - 3.0, standoff), SweepDirection(g), true);
    std::vector<CenterObservation> obs;
    std::vector<PlannedPose> kept;
    for (const PlannedPose& p : sweep) {
      const auto ob = Observe(cell, o, p.base_from_flange);
      if (ob && Allowed(cell, o, p.base_from_flange)) {
        obs.push_back(*ob);
        kept.push_back(p);
      }
    }
    if (kept.size() < 3) continue;  // This orientation cannot be swept within the limits.
    info += GroupInformation(cell, o, obs);
    for (const PlannedPose& p : kept) {
      plan.poses.push_back(p);
      plan.r_over_R.push_back(*ExpectedRatio(cell, o, p.base_from_flange));
    }
  }
  {
    std::set<std::string> names;
    for (const PlannedPose& p : plan.poses) names.insert(p.group);
    if (names.size() < 2) {
      throw CalibrationError(
          "plan: the limits leave " + std::to_string(names.size()) +
          " translation group(s) (the paper's method needs 2): allow a larger --max-tilt or "
          "--box, or start where the sensor sees the sphere from its middle distance");
    }
  }
  // The singles: random orientations within the tilt limit, the sphere anywhere in the fan.
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  struct Candidate {
    PlannedPose pose;
    double ratio;
    Jacobian j;           // Of its centre in the parameters.
    Eigen::Matrix3d cov;  // Its centre's covariance, with the offset of its orientation.
  };
  std::vector<Candidate> candidates;
  const double lo = o.depth ? (*o.depth)[0] : cell.sensor.min_range_mm;
  const double hi = o.depth ? (*o.depth)[1] : cell.sensor.max_range_mm;
  const double z_lo = lo + cell.sphere_radius_mm,
               z_hi = std::max(z_lo, hi - 0.2 * cell.sphere_radius_mm);
  const double half = o.fov_width_mm > 0 ? std::atan(0.5 * o.fov_width_mm / standoff)
                                         : cell.sensor.half_angle_deg * kDeg;
  for (int k = 0; k < o.candidates; ++k) {
    const Eigen::Vector3d axis(gauss(rng), gauss(rng), gauss(rng));
    const double angle = o.max_tilt_deg * std::sqrt(uniform(rng));
    // Anywhere in the depth range and across the fan: poses that see the sphere at other
    // distances and off the fan's centre separate the hand-eye's rotation from its translation
    // (at one standoff a turn about the sphere barely shows).
    const double z = z_lo + (z_hi - z_lo) * uniform(rng);
    const double y_reach = std::max(0.0, z * std::tan(half) - cell.sphere_radius_mm);
    const Eigen::Vector3d in_sensor(cell.sphere_radius_mm * (-0.9 + 1.8 * uniform(rng)),
                                    y_reach * (2.0 * uniform(rng) - 1.0), z);
    const Eigen::Isometry3d pose = PoseSeeing(cell, Rot(axis, angle), in_sensor);
    if (!Allowed(cell, o, pose)) continue;
    const auto ob = Observe(cell, o, pose);
    if (!ob) continue;
    Candidate cand{
        {"", "", pose}, ob->circle_radius / cell.sphere_radius_mm, Jacobian(), Eigen::Matrix3d()};
    const Term t = MakeTerm(cell, o, *ob);
    cand.j = t.j;
    cand.cov = t.Own(o) + Eigen::Matrix3d::Identity() * OffsetVariance(o);
    candidates.push_back(cand);
  }
  plan.feasible_candidates = static_cast<int>(candidates.size());
  const int singles = o.samples - static_cast<int>(plan.poses.size());
  if (static_cast<int>(candidates.size()) < singles) {
    throw CalibrationError(
        "plan: only " + std::to_string(candidates.size()) + " of " + std::to_string(o.candidates) +
        " candidate poses see the sphere within the limits, " + std::to_string(singles) +
        " are needed: allow a larger --max-tilt, a larger --box or --depth, "
        "or ask for fewer --samples");
  }
  // Greedy: each round the candidate that lowers the weighted trace of the covariance most. With
  // P = H^-1 and a candidate's J (3 rows), W^-1 (its covariance): the trace falls by
  // tr(S^-1 M D M^T), M = J P, S = W^-1 + M J^T (Woodbury), without inverting H + J^T W J.
  const Eigen::Matrix<double, kParams, 1> weights = ObjectiveWeights();
  std::vector<bool> taken(candidates.size(), false);
  for (int n = 0; n < singles; ++n) {
    const InformationMatrix p = info.ldlt().solve(InformationMatrix::Identity());
    double best = -INFINITY;
    int pick = -1;
    for (size_t c = 0; c < candidates.size(); ++c) {
      if (taken[c]) continue;
      const Jacobian m = candidates[c].j * p;
      const Eigen::Matrix3d sm = candidates[c].cov + m * candidates[c].j.transpose();
      const Eigen::Matrix3d q = m * weights.asDiagonal() * m.transpose();
      const double v = sm.ldlt().solve(q).trace();
      if (v > best) {
        best = v;
        pick = static_cast<int>(c);
      }
    }
    if (pick < 0) break;
    taken[pick] = true;
    info += candidates[pick].j.transpose() * candidates[pick].cov.inverse() * candidates[pick].j;
    PlannedPose pose = candidates[pick].pose;
    char id[32];
    std::snprintf(id, sizeof(id), "s%02d", n + 1);
    pose.id = id;
    pose.group = id;  // Alone at its orientation.
    plan.poses.push_back(pose);
    plan.r_over_R.push_back(candidates[pick].ratio);
  }
  plan.predicted_std = PredictStd(cell, o, plan.poses);
  plan.paper_plan_std = PredictStd(cell, o, PaperPlan(cell, o, o.samples));
  return plan;
}

}  // namespace spherecal
