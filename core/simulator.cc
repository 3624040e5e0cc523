#include "core/simulator.h"

#include <cmath>
#include <map>
#include <optional>
#include <random>

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace spherecal {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// The paper's cell (Cao, Hao, Yang 2020): KUKA KR20 with an SLP-2000, sphere R = 34.75 mm.
const Eigen::Vector3d kPaperSphereCenter(1253.6, -12.5, 599.7);
constexpr double kPaperSphereRadius = 34.75;
constexpr double kStandoffMm = 260.0;  // Distance from the sensor to the sphere centre along z.
constexpr double kTableBelowCenterMm = 60.0;  // The table plane lies this far below the centre.

Eigen::Matrix3d Rot(const Eigen::Vector3d& axis, double angle_deg) {
  return Eigen::AngleAxisd(angle_deg * kDeg, axis.normalized()).toRotationMatrix();
}

// Maps canonical sensor coordinates (laser-plane normal = x, profile columns y, z) to the
// session's sensor axes: x -> normal axis, y -> profile_axes[0], z -> profile_axes[1]; the
// normal is negated when that permutation is odd, so the map stays a rotation.
Eigen::Matrix3d SessionFromCanonical(const std::array<int, 2>& axes) {
  const int normal = 3 - axes[0] - axes[1];
  Eigen::Matrix3d p = Eigen::Matrix3d::Zero();
  p(normal, 0) = 1.0;
  p(axes[0], 1) = 1.0;
  p(axes[1], 2) = 1.0;
  if (p.determinant() < 0) p.col(0) *= -1.0;
  return p;
}

// Nominal sensor orientation (canonical axes) in the base frame: looking down (-z_B), laser
// plane normal near +x_B, tilted so that no axis is aligned with the base.
Eigen::Matrix3d NominalSensorOrientation() {
  return (Eigen::Matrix3d() << 1, 0, 0, 0, -1, 0, 0, 0, -1).finished() *
         Rot(Eigen::Vector3d::UnitX(), 8.0) * Rot(Eigen::Vector3d::UnitY(), -12.0);
}

struct Hit {
  bool ok = false;
  double t = 0.0;
  bool on_sphere = false;
};

// The nearest intersection of the ray o + t d (t > 0, |d| = 1) with the sphere and, if
// `background`, the table plane z = table_z. This keeps only the visible side of the sphere.
Hit CastRay(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& c,
            double radius, bool background, double table_z) {
  Hit hit;
  const Eigen::Vector3d oc = o - c;
  const double b = oc.dot(d);
  const double disc = b * b - (oc.squaredNorm() - radius * radius);
  if (disc >= 0.0) {
    const double t = -b - std::sqrt(disc);
    if (t > 0.0) hit = {true, t, true};
  }
  if (background && std::abs(d.z()) > 1e-9) {
    const double t = (table_z - o.z()) / d.z();
    // The table is hidden where the sphere (or its stem, ignored here) is in front.
    if (t > 0.0 && (!hit.ok || t < hit.t)) hit = {true, t, false};
  }
  return hit;
}

}  // namespace

bool SimulatorOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (preset != "paper" && preset != "near-centre" && preset != "verify" && preset != "given") {
    return fail("preset: '" + preset +
                "' is unknown; expected 'paper', 'near-centre', 'verify' or 'given'");
  }
  if (preset == "given" && (given_poses.empty() || given_ids.size() != given_poses.size() ||
                            given_groups.size() != given_poses.size())) {
    return fail("given poses: expected one or more, each with an id and a group");
  }
  if (!(std::abs(radius_error) <= 0.5 && std::abs(profile_scale_error) <= 0.5)) {
    return fail("radius and profile scale errors: expected fractions in [-0.5, 0.5]");
  }
  if (!(bump_mm >= 0 && bump_mm <= 100 && bump_deg >= 0 && bump_deg <= 45)) {
    return fail("bump: expected 0 to 100 mm and 0 to 45 deg");
  }
  if (!(move_mm >= 0 && move_mm <= 100 && move_deg >= 0 && move_deg <= 45)) {
    return fail("move: expected 0 to 100 mm and 0 to 45 deg");
  }
  if (preset == "verify" && extra_orientations < 1) {
    return fail("extra-orientations: the verify preset has only these poses; expected 1 or more");
  }
  if (units != "mm" && units != "m") return fail("units: expected 'mm' or 'm'");
  if (profile_axes[0] == profile_axes[1] || profile_axes[0] < 0 || profile_axes[0] > 2 ||
      profile_axes[1] < 0 || profile_axes[1] > 2) {
    return fail("profile-axes: expected two different axes of x, y, z");
  }
  const double values[] = {sensor_noise_mm, robot_repeatability_mm, robot_error_mm,
                           robot_orientation_error_deg};
  for (double v : values) {
    if (!(v >= 0.0) || !std::isfinite(v) || v > 100.0) {
      return fail("noise levels: expected finite numbers in [0, 100]");
    }
  }
  if (!(outlier_fraction >= 0.0 && outlier_fraction <= 0.5)) {
    return fail("outliers: expected a fraction in [0, 0.5]");
  }
  if (extra_orientations < 0 || extra_orientations > 100000) {
    return fail("extra-orientations: expected 0 to 100000");
  }
  if (steps_per_group < 2 || steps_per_group > 10000) {
    return fail("steps per group: expected 2 to 10000");
  }
  return true;
}

RobotErrorModel SimulatedRobotError(const SimulatorOptions& o) {
  const double noise = o.noise_free ? 0.0 : 1.0;
  RobotErrorModel m;
  m.repeatability_mm = o.robot_repeatability_mm * noise;
  m.orientation_deg = o.robot_orientation_error_deg * noise;
  m.offset_mm = 0.5 * o.robot_error_mm * noise;
  m.smooth_mm = o.robot_error_mm * noise;
  return m;
}

Eigen::Matrix3d RobotErrorModel::SmoothCovariance(const Eigen::Vector3d& a,
                                                  const Eigen::Vector3d& b) const {
  // E over the wavelength (uniform) by the midpoint rule: 32 nodes, within 2e-4 smooth_mm^2 / 2
  // of the integral for positions up to 1 m apart.
  constexpr int kNodes = 32;
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (int k = 0; k < 3; ++k) {
    const double delta = a[smooth_axis[k]] - b[smooth_axis[k]];
    double sum = 0.0;
    for (int n = 0; n < kNodes; ++n) {
      const double lambda =
          wavelength_mm[0] + (wavelength_mm[1] - wavelength_mm[0]) * (n + 0.5) / kNodes;
      sum += std::cos(2.0 * kPi * delta / lambda);
    }
    c(k, k) = 0.5 * smooth_mm * smooth_mm * sum / kNodes;
  }
  return c;
}

Eigen::Vector3d SimulatedSphereCenter() { return kPaperSphereCenter; }
double SimulatedSphereRadius() { return kPaperSphereRadius; }

Eigen::Isometry3d SimulatedStartPose() {
  Eigen::Isometry3d base_from_sensor = Eigen::Isometry3d::Identity();
  base_from_sensor.linear() = NominalSensorOrientation();
  base_from_sensor.translation() =
      kPaperSphereCenter - base_from_sensor.linear() * Eigen::Vector3d(0, 0, kStandoffMm);
  return base_from_sensor * PaperHandEye().inverse();
}

Eigen::Isometry3d PaperHandEye() {
  Eigen::Matrix3d r;
  r << 0.732825, 0.667160, 0.133661,   //
      -0.671510, 0.740821, -0.016061,  //
      -0.109734, -0.077985, 0.990897;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(r).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(2.371154, -0.824173, 107.518322);
  return t;
}

std::string SimulationTruth::ToJson(const std::string& units) const {
  const double s = units == "m" ? 1e-3 : 1.0;
  nlohmann::json m = nlohmann::json::array();
  for (int i = 0; i < 4; ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (int j = 0; j < 4; ++j) {
      row.push_back(j == 3 && i < 3 ? flange_from_sensor(i, j) * s : flange_from_sensor(i, j));
    }
    m.push_back(row);
  }
  nlohmann::json root = {
      {"units", units},
      {"hand_eye", m},
      {"sphere_center", {sphere_center.x() * s, sphere_center.y() * s, sphere_center.z() * s}},
      {"sphere_radius", sphere_radius_mm * s},
      {"sides", sides},
  };
  return root.dump(2) + "\n";
}

SimulatedSession Simulate(const SimulatorOptions& o, const SensorModel& sensor) {
  std::string error;
  if (!o.IsValid(&error)) throw InputError("simulate: " + error);
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double noise = o.noise_free ? 0.0 : 1.0;
  // Three normal draws in a fixed order (argument evaluation order is unspecified).
  auto gauss3 = [&]() {
    const double x = gauss(rng);
    const double y = gauss(rng);
    const double z = gauss(rng);
    return Eigen::Vector3d(x, y, z);
  };

  SimulatedSession out;
  Session& session = out.session;
  SimulationTruth& truth = out.truth;
  session.name = "simulated paper cell (seed " + std::to_string(o.seed) + ")";
  session.units = o.units;
  session.sphere_radius_mm = kPaperSphereRadius * (1.0 + o.radius_error);
  session.convention = o.convention;
  session.profile_axes = o.profile_axes;

  const double radius = kPaperSphereRadius;
  const Eigen::Vector3d center = kPaperSphereCenter;
  const Eigen::Isometry3d flange_from_sensor_canonical = PaperHandEye();
  const Eigen::Matrix3d session_from_canonical = SessionFromCanonical(o.profile_axes);
  truth.flange_from_sensor = flange_from_sensor_canonical;
  truth.flange_from_sensor.linear() =
      flange_from_sensor_canonical.linear() * session_from_canonical.transpose();
  truth.sphere_center = center;
  truth.sphere_radius_mm = radius;
  const double table_z = center.z() - kTableBelowCenterMm;

  // Nominal sensor orientation (canonical axes) in the base frame: looking down (-z_B), laser
  // plane normal near +x_B, tilted so that no axis is aligned with the base.
  const Eigen::Matrix3d nominal = NominalSensorOrientation();

  // The robot's error (RobotErrorModel). Smooth pose-dependent error: a sinusoid in position
  // per axis, wavelength ~0.6 m.
  const RobotErrorModel robot = SimulatedRobotError(o);
  const double lambda0 = robot.wavelength_mm[0];
  const double lambda_span = robot.wavelength_mm[1] - robot.wavelength_mm[0];
  Eigen::Vector3d phase, wave;
  for (int k = 0; k < 3; ++k) {
    phase[k] = 2.0 * kPi * uniform(rng);
    wave[k] = 2.0 * kPi / (lambda0 + lambda_span * uniform(rng));
  }
  auto smooth_error = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d {
    Eigen::Vector3d e;
    for (int k = 0; k < 3; ++k) {
      e[k] = robot.smooth_mm * std::sin(wave[k] * p[robot.smooth_axis[k]] + phase[k]);
    }
    return e;
  };
  auto random_unit = [&]() { return gauss3().normalized(); };

  struct Planned {
    std::string id, group;
    // Canonical sensor axes.
    Eigen::Matrix3d base_from_sensor_rot = Eigen::Matrix3d::Identity();
    // Designed sphere centre in the canonical sensor frame.
    Eigen::Vector3d center_in_sensor = Eigen::Vector3d::Zero();
    int orientation = 0;                         // Index of the flange orientation.
    std::optional<Eigen::Isometry3d> commanded;  // Given: the commanded flange pose.
  };
  std::vector<Planned> plan;
  // Three orientations that differ by wrist rotations of 20-25 deg about two non-parallel
  // axes; each translated in a sweep that moves the laser plane across the sphere from edge to
  // edge along a direction with an in-plane component that differs per group, so that the
  // difference vectors of the three groups are not collinear in the flange frame.
  const bool near_centre = o.preset == "near-centre";
  const char* names[] = {"x", "y", "z"};
  const Eigen::Matrix3d orientation[] = {
      nominal,
      nominal * Rot(Eigen::Vector3d(1, 0.2, 0), 22.0),
      nominal * Rot(Eigen::Vector3d(0.1, 1, 0.3), -25.0),
  };
  const Eigen::Vector3d sweep[] = {{1.0, 0.25, 0.1}, {1.0, -0.2, 0.3}, {1.0, 0.1, -0.3}};
  const int steps = o.steps_per_group;
  int orientations = 0;
  const bool verify = o.preset == "verify" || o.preset == "given";  // No swept groups.
  for (int g = 0; g < (verify ? 0 : near_centre ? 1 : 3); ++g, ++orientations) {
    for (int j = 0; j < steps; ++j) {
      // near-centre: |x| <= 0.14 R keeps r/R >= 0.99.
      const double reach = near_centre ? 0.14 : 0.95;
      const double px = radius * reach * (-1.0 + 2.0 * j / (steps - 1));
      Planned p;
      char id[32];
      std::snprintf(id, sizeof(id), "%s%02d", names[g], j + 1);
      p.id = id;
      p.group = names[g];
      p.base_from_sensor_rot = orientation[g];
      p.center_in_sensor = Eigen::Vector3d(0, 3.0 * g - 3.0, kStandoffMm) + sweep[g] * px;
      p.orientation = g;
      plan.push_back(p);
    }
  }
  const int singles = near_centre ? 9 : 0;
  for (int e = 0; e < singles; ++e, ++orientations) {
    // A single pose at its own orientation, the plane 0.05-0.4 R from the centre, either side.
    Planned p;
    char id[32];
    std::snprintf(id, sizeof(id), "p%02d", e + 1);
    p.id = id;
    p.group = id;
    p.base_from_sensor_rot = nominal * Rot(random_unit(), 15.0 + 15.0 * uniform(rng));
    const double offset = radius * (0.05 + 0.35 * uniform(rng)) * (uniform(rng) < 0.5 ? -1 : 1);
    p.center_in_sensor = Eigen::Vector3d(offset, -10.0 + 20.0 * uniform(rng),
                                         kStandoffMm - 20.0 + 40.0 * uniform(rng));
    p.orientation = orientations;
    plan.push_back(p);
  }
  for (int e = 0; e < o.extra_orientations; ++e, ++orientations) {
    Planned p;
    char id[32];
    std::snprintf(id, sizeof(id), "e%02d", e + 1);
    p.id = id;
    p.group = id;
    p.base_from_sensor_rot = nominal * Rot(random_unit(), verify ? 30.0 + 30.0 * uniform(rng)
                                                                 : 10.0 + 20.0 * uniform(rng));
    p.center_in_sensor =
        Eigen::Vector3d(radius * (-0.8 + 1.6 * uniform(rng)), -10.0 + 20.0 * uniform(rng),
                        kStandoffMm - 20.0 + 40.0 * uniform(rng));
    p.orientation = orientations;
    plan.push_back(p);
  }
  if (o.preset == "given") {
    std::map<std::string, int> group_index;
    for (size_t k = 0; k < o.given_poses.size(); ++k) {
      Planned p;
      p.id = o.given_ids[k];
      p.group = o.given_groups[k];
      auto [it, inserted] = group_index.emplace(p.group, orientations);
      if (inserted) ++orientations;
      p.orientation = it->second;
      p.commanded = o.given_poses[k];
      plan.push_back(p);
    }
  }
  std::vector<Eigen::Vector3d> orientation_offset(orientations);
  for (auto& v : orientation_offset) v = random_unit() * robot.offset_mm;
  // The bumped hand-eye of the second half of the samples (drawn only when asked for, so that
  // sessions without a bump keep their bytes).
  Eigen::Isometry3d bump = Eigen::Isometry3d::Identity();
  if (o.bump_mm > 0 || o.bump_deg > 0) {
    const Eigen::Vector3d t = random_unit() * o.bump_mm;
    const Eigen::Vector3d axis = random_unit();
    bump.linear() = Rot(axis, o.bump_deg);
    bump.translation() = t;
  }

  // The hand-eye moved for every sample (drawn only when asked for, like the bump).
  Eigen::Isometry3d moved = Eigen::Isometry3d::Identity();
  if (o.move_mm > 0 || o.move_deg > 0) {
    const Eigen::Vector3d t = random_unit() * o.move_mm;
    const Eigen::Vector3d axis = random_unit();
    moved.linear() = Rot(axis, o.move_deg);
    moved.translation() = t;
    truth.flange_from_sensor = flange_from_sensor_canonical * moved;
    truth.flange_from_sensor.linear() =
        truth.flange_from_sensor.linear() * session_from_canonical.transpose();
  }

  // The program is written for the hand-eye before any move.
  const Eigen::Isometry3d sensor_from_flange = flange_from_sensor_canonical.inverse();
  for (size_t k = 0; k < plan.size(); ++k) {
    const Planned& p = plan[k];
    // After the bump the sensor sits elsewhere on the flange than the program assumed.
    const Eigen::Isometry3d actual_flange_from_sensor =
        2 * k >= plan.size() ? flange_from_sensor_canonical * moved * bump
                             : flange_from_sensor_canonical * moved;
    // Commanded pose: the sensor placed so that it sees the sphere centre at center_in_sensor.
    Eigen::Isometry3d base_from_sensor = Eigen::Isometry3d::Identity();
    base_from_sensor.linear() = p.base_from_sensor_rot;
    base_from_sensor.translation() = center - p.base_from_sensor_rot * p.center_in_sensor;
    const Eigen::Isometry3d commanded =
        p.commanded ? *p.commanded : base_from_sensor * sensor_from_flange;

    // Actual pose: the commanded one plus the robot's errors.
    Eigen::Isometry3d actual = commanded;
    const Eigen::Vector3d smooth = smooth_error(commanded.translation());
    const Eigen::Vector3d repeat = gauss3() * robot.repeatability_mm;
    const Eigen::Vector3d position_error = smooth + orientation_offset[p.orientation] + repeat;
    actual.translation() = commanded.translation() + position_error;
    const Eigen::Vector3d dtheta = gauss3() * (robot.orientation_deg * kDeg);
    if (dtheta.norm() > 0) {
      actual.linear() = actual.linear() *
                        Eigen::AngleAxisd(dtheta.norm(), dtheta.normalized()).toRotationMatrix();
    }
    const Eigen::Isometry3d actual_sensor = actual * actual_flange_from_sensor;

    Sample sample;
    sample.id = p.id;
    sample.group = p.group;
    sample.profile_path = "profiles/" + p.id + ".csv";
    const Eigen::Vector3d c_sensor = actual_sensor.inverse() * center;
    const int side_canonical = c_sensor.x() >= 0 ? 1 : -1;
    // The side in session axes: the canonical normal may be negated (SessionFromCanonical).
    const int side = side_canonical * (session_from_canonical.col(0).sum() > 0 ? 1 : -1);
    if (o.record_side) sample.side = side;

    const Eigen::Vector3d origin = actual_sensor.translation();
    for (int i = 0; i < sensor.columns; ++i) {
      const double theta =
          (-sensor.half_angle_deg + 2.0 * sensor.half_angle_deg * i / (sensor.columns - 1)) * kDeg;
      const Eigen::Vector3d dir_sensor(0.0, std::sin(theta), std::cos(theta));
      const Eigen::Vector3d dir = actual_sensor.linear() * dir_sensor;
      const Hit hit = CastRay(origin, dir, center, radius, o.background, table_z);
      double t = hit.t;
      bool keep = hit.ok;
      if (!o.noise_free && o.outlier_fraction > 0.0 && uniform(rng) < o.outlier_fraction) {
        // A spurious return (reflection, dust) anywhere along the ray within range.
        t = sensor.min_range_mm + (sensor.max_range_mm - sensor.min_range_mm) * uniform(rng);
        keep = true;
      }
      if (!keep || t < sensor.min_range_mm || t > sensor.max_range_mm) continue;
      Eigen::Vector2d uv(dir_sensor.y() * t, dir_sensor.z() * t);
      uv *= 1.0 + o.profile_scale_error;
      const double nu = gauss(rng);
      const double nv = gauss(rng);
      uv += Eigen::Vector2d(nu, nv) * (o.sensor_noise_mm * noise);
      if (!o.noise_free) {
        // The sensor reports 0.1 um steps; this also keeps the files small.
        uv = (uv * 1e4).array().round() / 1e4;
      }
      sample.profile.push_back(uv);
    }
    sample.base_from_flange = commanded;
    sample.pose_values = ValuesFromPose(o.convention, commanded, session.LengthToMm());
    // What a reader of session.json will see: the pose parsed back from its numbers.
    std::string parse_error;
    if (!PoseFromValues(o.convention, sample.pose_values, session.LengthToMm(),
                        &sample.base_from_flange, &parse_error)) {
      throw std::logic_error("simulator: pose does not read back: " + parse_error);
    }
    truth.actual_base_from_flange.push_back(actual);
    truth.sides.push_back(side);
    session.samples.push_back(std::move(sample));
  }
  return out;
}

}  // namespace spherecal
