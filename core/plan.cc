#include "core/plan.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "core/error.h"
#include "core/hand_eye.h"

namespace spherecal {
namespace {

// The parameters the model is scored over: hand-eye rotation (rad) and translation (mm), the
// sphere centre (mm) and the robot's error gradient over the workspace (9, mm per mm).
constexpr int kParams = 18;
using Matrix9d = Eigen::Matrix<double, kParams, kParams>;
using Jacobian = Eigen::Matrix<double, 3, kParams>;
using Vector6d = Eigen::Matrix<double, 6, 1>;
constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr int kRays = 96;  // Rays cast per candidate (the sensor's columns are scaled to).

Eigen::Matrix3d Rot(const Eigen::Vector3d& axis, double deg) {
  return Eigen::AngleAxisd(deg * kDeg, axis.normalized()).toRotationMatrix();
}

// What the sensor sees of the sphere from base_from_flange: the observation the solvers would
// get (circle centre and radius in the sensor frame, their covariance from the points on the
// arc), or nullopt.
std::optional<CenterObservation> Observe(const PlanCell& cell, const PlanOptions& o,
                                         const Eigen::Isometry3d& base_from_flange) {
  const double radius = cell.sphere_radius_mm;
  const Eigen::Isometry3d base_from_sensor = base_from_flange * cell.flange_from_sensor;
  const Eigen::Vector3d q = base_from_sensor.inverse() * cell.sphere_center;
  const double h = q.x();
  if (std::abs(h) >= radius) return std::nullopt;
  const double r = std::sqrt(radius * radius - h * h);
  if (r / radius < 0.3 || r / radius > 0.97) return std::nullopt;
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
  for (int k = 0; k < kRays; ++k) {
    const double theta = -half + 2.0 * half * k / (kRays - 1);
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
  if (hits < kRays / 4 || (a_max - a_min) < 60.0 * kDeg) return std::nullopt;
  CenterObservation obs;
  obs.base_from_flange = base_from_flange;
  obs.normal_axis = 0;
  obs.circle_center = Eigen::Vector3d(0.0, q.y(), q.z());
  obs.circle_radius = r;
  obs.side = h >= 0 ? 1 : -1;
  // The sensor's columns on the arc, as many as the rays in proportion.
  const double columns = static_cast<double>(cell.sensor.columns) / kRays;
  obs.circle_covariance = (jtj * columns).inverse() * (o.sensor_noise_mm * o.sensor_noise_mm);
  if (!obs.circle_covariance.allFinite()) return std::nullopt;
  return obs;
}

// One observation's Jacobian of x_i - c in [w (rad), T (mm), c (mm)] and its covariance (the
// arc fit's, propagated, plus the robot's per-pose error), at the cell's hand-eye.
void Term(const PlanCell& cell, const PlanOptions& o, const CenterObservation& obs, Jacobian* j,
          Eigen::Matrix3d* cov) {
  const double radius = cell.sphere_radius_mm;
  const Eigen::Matrix3d& rm = obs.base_from_flange.linear();
  const Eigen::Matrix3d& r0 = cell.flange_from_sensor.linear();
  const Eigen::Vector3d rp = r0 * obs.SensorCenter(radius);
  const Eigen::Vector3d lever = rp + cell.flange_from_sensor.translation();
  j->leftCols<3>() = -rm * Skew(rp);
  j->middleCols<3>(3) = rm;
  j->middleCols<3>(6) = -Eigen::Matrix3d::Identity();
  // The robot's error G d, d the flange's travel from the start (row-major G).
  const Eigen::Vector3d d = obs.base_from_flange.translation() - cell.start.translation();
  j->rightCols<9>().setZero();
  for (int r = 0; r < 3; ++r) j->block<1, 3>(r, 9 + 3 * r) = d.transpose();
  const double sp = o.robot_repeatability_mm, sr = o.robot_orientation_deg * kDeg;
  *cov = rm * r0 * obs.SensorCenterCovariance(radius) * r0.transpose() * rm.transpose() +
         Eigen::Matrix3d::Identity() * (sp * sp) +
         sr * sr * rm * Skew(lever) * Skew(lever).transpose() * rm.transpose();
}

// The information of one group of observations (sharing the robot's offset at their
// orientation, robot_offset_mm per axis).
Matrix9d GroupInformation(const PlanCell& cell, const PlanOptions& o,
                          const std::vector<CenterObservation>& group) {
  const int k = static_cast<int>(group.size());
  Eigen::MatrixXd j(3 * k, kParams);
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(3 * k, 3 * k);
  const double offset = o.robot_offset_mm;
  for (int a = 0; a < k; ++a) {
    Jacobian ja;
    Eigen::Matrix3d ca;
    Term(cell, o, group[a], &ja, &ca);
    j.middleRows<3>(3 * a) = ja;
    cov.block<3, 3>(3 * a, 3 * a) += ca;
    for (int b = 0; b < k; ++b) {
      cov.block<3, 3>(3 * a, 3 * b) += Eigen::Matrix3d::Identity() * (offset * offset);
    }
  }
  return j.transpose() * cov.ldlt().solve(j);
}

// The priors of the model: the robot's gradient (robot_gradient per component) and, so that the
// information is invertible from the start, 1 rad, 1 m and 1 m on the rest (no information in
// effect).
Matrix9d PriorInformation(const PlanOptions& o) {
  Matrix9d p = Matrix9d::Zero();
  for (int k = 0; k < 3; ++k) p(k, k) = 1.0;
  for (int k = 3; k < 9; ++k) p(k, k) = 1e-6;
  for (int k = 9; k < kParams; ++k) p(k, k) = 1.0 / (o.robot_gradient * o.robot_gradient);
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

Vector6d StdOf(const Matrix9d& information) {
  Vector6d s = Vector6d::Constant(INFINITY);
  const Eigen::FullPivLU<Matrix9d> lu(information);
  if (!lu.isInvertible()) return s;
  const Matrix9d cov = lu.inverse();
  for (int k = 0; k < 3; ++k) {
    s[k] = std::sqrt(std::max(0.0, cov(k, k))) / kDeg;
    s[3 + k] = std::sqrt(std::max(0.0, cov(3 + k, 3 + k)));
  }
  return s;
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
  if (!(sensor_noise_mm > 0 && robot_repeatability_mm > 0 && robot_orientation_deg > 0 &&
        robot_offset_mm >= 0)) {
    return fail("noise model: expected positive sigmas");
  }
  return true;
}

std::optional<double> ExpectedRatio(const PlanCell& cell, const PlanOptions& options,
                                    const Eigen::Isometry3d& base_from_flange) {
  const auto obs = Observe(cell, options, base_from_flange);
  if (!obs) return std::nullopt;
  return obs->circle_radius / cell.sphere_radius_mm;
}

Eigen::Matrix<double, 6, 1> PredictStd(const PlanCell& cell, const PlanOptions& options,
                                       const std::vector<PlannedPose>& poses) {
  std::map<std::string, std::vector<CenterObservation>> groups;
  Matrix9d info = PriorInformation(options);
  for (size_t i = 0; i < poses.size(); ++i) {
    const auto obs = Observe(cell, options, poses[i].base_from_flange);
    if (!obs) continue;
    if (poses[i].group.empty()) {
      info += GroupInformation(cell, options, {*obs});
    } else {
      groups[poses[i].group].push_back(*obs);
    }
  }
  for (const auto& [name, g] : groups) info += GroupInformation(cell, options, g);
  return StdOf(info);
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
  Matrix9d info = PriorInformation(o);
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
    Term(cell, o, *ob, &cand.j, &cand.cov);
    cand.cov += Eigen::Matrix3d::Identity() * (o.robot_offset_mm * o.robot_offset_mm);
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
    const Matrix9d p = info.ldlt().solve(Matrix9d::Identity());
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
  plan.predicted_std = StdOf(info);
  plan.paper_plan_std = PredictStd(cell, o, PaperPlan(cell, o, o.samples));
  return plan;
}

}  // namespace spherecal
