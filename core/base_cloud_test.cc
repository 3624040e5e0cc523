// The base-frame cloud against the simulator's truth: with the true hand-eye it gives the
// simulated radius within its sigma; a hand-eye 1 mm off and a sensor scale error change its
// RMS and radius by the amounts computed by hand for a cell whose symmetry fixes the fitted
// centre.
#include "core/base_cloud.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/simulator.h"

namespace spherecal {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Points on a sphere of centre c and radius r, spread over a cap of half-angle `cap_deg` about
// +z, with noise of `noise_mm` along the normal.
std::vector<Eigen::Vector3d> SpherePoints(const Eigen::Vector3d& c, double r, double cap_deg, int n,
                                          double noise_mm, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Eigen::Vector3d> out;
  const double zmin = std::cos(cap_deg * kPi / 180.0);
  for (int k = 0; k < n; ++k) {
    const double z = zmin + (1.0 - zmin) * u(rng);
    const double phi = 2 * kPi * u(rng);
    const double s = std::sqrt(1 - z * z);
    const Eigen::Vector3d dir(s * std::cos(phi), s * std::sin(phi), z);
    out.push_back(c + (r + noise_mm * g(rng)) * dir);
  }
  return out;
}

TEST(BaseCloudTest, FitSphereRecoversAKnownSphere) {
  const Eigen::Vector3d c(1253.6, -12.5, 599.7);
  const SphereFit exact = FitSphere(SpherePoints(c, 34.75, 80, 500, 0.0, 1));
  ASSERT_TRUE(exact.ok) << exact.reason;
  EXPECT_NEAR((exact.center - c).norm(), 0.0, 1e-9);
  EXPECT_NEAR(exact.radius_mm, 34.75, 1e-9);
  EXPECT_LT(exact.rms_mm, 1e-9);
  EXPECT_EQ(exact.points, 500);
  EXPECT_EQ(exact.clusters, 500);
  // With 0.02 mm of independent noise: the RMS is the noise and the sigma is the spread of the
  // radius over many draws.
  std::vector<double> radii;
  double sigma = 0.0;
  for (unsigned seed = 1; seed <= 200; ++seed) {
    const SphereFit f = FitSphere(SpherePoints(c, 34.75, 60, 400, 0.02, seed));
    ASSERT_TRUE(f.ok) << f.reason;
    EXPECT_NEAR(f.rms_mm, 0.02, 0.003);
    radii.push_back(f.radius_mm);
    sigma += f.radius_sigma_mm / 200;
  }
  double mean = 0, var = 0;
  for (double r : radii) mean += r / radii.size();
  for (double r : radii) var += (r - mean) * (r - mean) / (radii.size() - 1);
  EXPECT_NEAR(mean, 34.75, 3 * std::sqrt(var / radii.size()));
  EXPECT_NEAR(std::sqrt(var), sigma, 0.15 * sigma);
}

TEST(BaseCloudTest, FitSphereSaysWhyItFails) {
  EXPECT_FALSE(FitSphere({}).ok);
  EXPECT_NE(FitSphere({{0, 0, 0}, {1, 0, 0}}).reason.find("2 points"), std::string::npos);
  std::vector<Eigen::Vector3d> plane;
  for (int k = 0; k < 50; ++k)
    plane.emplace_back(std::cos(k * 0.1) * 20, std::sin(k * 0.3) * 20, 5);
  const SphereFit f = FitSphere(plane);
  EXPECT_FALSE(f.ok);
  EXPECT_NE(f.reason.find("one plane"), std::string::npos) << f.reason;
}

// The arcs and "used" flags of a result, for a cloud at another hand-eye.
void ArcsOf(const CalibrationResult& r, std::vector<ArcFit>* arcs, std::vector<bool>* used) {
  for (const SampleResult& x : r.samples) {
    arcs->push_back(x.arc);
    used->push_back(x.status == SampleStatus::kUsed);
  }
}

// The paper's cell with the default noise (sensor 0.02 mm, robot 0.08 mm pose-dependent,
// 0.015 mm repeatability): the cloud at the true hand-eye gives the simulated radius within its
// sigma, as often as a 1 sigma should (67% of 40 seeds measured; seed 11 is the worst, 3.6
// sigma low, the robot's error shared by a group's poses being in no sigma).
TEST(BaseCloudTest, TrueHandEyeGivesTheSimulatedRadiusWithinItsSigmaOverSeeds) {
  int within1 = 0, within2 = 0;
  const int seeds = 40;
  for (int seed = 1; seed <= seeds; ++seed) {
    SimulatorOptions o;
    o.seed = static_cast<unsigned>(seed);
    const SimulatedSession s = Simulate(o);
    const CalibrationResult r = Calibrate(s.session, CalibrationOptions());
    std::vector<ArcFit> arcs;
    std::vector<bool> used;
    ArcsOf(r, &arcs, &used);
    const BaseCloud cloud = ComputeBaseCloud(s.session, arcs, used, s.truth.flange_from_sensor);
    ASSERT_TRUE(cloud.fit.ok) << cloud.fit.reason;
    EXPECT_EQ(cloud.fit.clusters, r.used);
    EXPECT_GT(cloud.fit.radius_sigma_mm, 0.005);
    EXPECT_LT(cloud.fit.radius_sigma_mm, 0.05);
    // The RMS is the sensor noise and the robot's per-pose error, a few hundredths of a mm.
    EXPECT_GT(cloud.fit.rms_mm, 0.02);
    EXPECT_LT(cloud.fit.rms_mm, 0.09);
    const double z = (cloud.fit.radius_mm - s.truth.sphere_radius_mm) / cloud.fit.radius_sigma_mm;
    EXPECT_LT(std::abs(z), 4.0) << "seed " << seed;
    within1 += std::abs(z) < 1 ? 1 : 0;
    within2 += std::abs(z) < 2 ? 1 : 0;
  }
  // 68% and 95% for a true 1 sigma; 40 seeds: 1 sigma within [0.55, 0.85], 2 sigma >= 0.85.
  EXPECT_GE(within1, 22);
  EXPECT_LE(within1, 34);
  EXPECT_GE(within2, 34);
}

// A cell whose symmetry fixes the fitted centre at the true one: four poses, the sensor 260 mm
// from the sphere centre looking at it horizontally from the four sides, the laser plane
// vertical; noise free. The profiles are then symmetric under a quarter turn about the
// vertical through the centre and under the mirror in the horizontal plane through it, and so
// is the cloud at a hand-eye moved along the sensor's z (each profile moved by d along its own
// view direction) or at a profile scale error (each moved away from its sensor): the fit's
// centre stays at c, its radius is the mean of the points' distances to c and its RMS their
// spread. In the sensor frame c is (0, 0, D), D = 260 mm, and a point q = (0, y, z) of the
// sphere lies at sqrt(R^2 + d^2 + 2 d (z - D)) from it when moved by d along z.
SimulatedSession SymmetricCell(double profile_scale_error) {
  SimulatorOptions o;
  o.preset = "given";
  o.noise_free = true;
  o.convention = PoseConvention::kMatrix;
  o.profile_scale_error = profile_scale_error;
  const Eigen::Vector3d c = SimulatedSphereCenter();
  for (int k = 0; k < 4; ++k) {
    const double a = k * kPi / 2;
    const Eigen::Vector3d view(std::cos(a), std::sin(a), 0.0);  // Sensor z, towards c.
    const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();        // Sensor y: the plane vertical.
    Eigen::Isometry3d base_from_sensor = Eigen::Isometry3d::Identity();
    base_from_sensor.linear().col(0) = up.cross(view);
    base_from_sensor.linear().col(1) = up;
    base_from_sensor.linear().col(2) = view;
    base_from_sensor.translation() = c - 260.0 * view;
    o.given_poses.push_back(base_from_sensor * PaperHandEye().inverse());
    o.given_ids.push_back("s" + std::to_string(k));
    o.given_groups.push_back("g" + std::to_string(k));
  }
  return Simulate(o);
}

// Mean and spread (RMS about the mean) of the distances of a cell's profile points to the
// sphere centre (0, 0, D) in the sensor frame, each point first moved by d along z.
std::pair<double, double> DistancesByHand(const Session& session, double d) {
  const double kD = 260.0;
  std::vector<double> rho;
  for (const Sample& s : session.samples) {
    for (const Eigen::Vector2d& q : s.profile) {
      rho.push_back(std::hypot(q.x(), q.y() + d - kD));
    }
  }
  double mean = 0.0, spread = 0.0;
  for (double v : rho) mean += v / rho.size();
  for (double v : rho) spread += (v - mean) * (v - mean) / rho.size();
  return {mean, std::sqrt(spread)};
}

BaseCloud CloudOfCell(const SimulatedSession& s, const Eigen::Isometry3d& flange_from_sensor) {
  const std::vector<ArcFit> arcs = FitArcs(s.session, ArcFitOptions());
  for (const ArcFit& a : arcs) {
    EXPECT_TRUE(a.ok) << a.reason;
    EXPECT_EQ(a.arc_points, a.points);  // Every point is on the arc: the whole profile counts.
  }
  return ComputeBaseCloud(s.session, arcs, std::vector<bool>(arcs.size(), true),
                          flange_from_sensor);
}

TEST(BaseCloudTest, AHandEyeOneMillimetreOffGrowsTheRmsByTheAmountComputedByHand) {
  const SimulatedSession s = SymmetricCell(0.0);
  const double radius = s.truth.sphere_radius_mm;
  const BaseCloud truth = CloudOfCell(s, s.truth.flange_from_sensor);
  ASSERT_TRUE(truth.fit.ok) << truth.fit.reason;
  EXPECT_EQ(truth.fit.clusters, 4);
  EXPECT_GT(truth.fit.points, 4 * 400);  // ~412 of the 752 columns hit the sphere.
  EXPECT_NEAR(truth.fit.radius_mm, radius, 1e-6);
  EXPECT_NEAR((truth.fit.center - s.truth.sphere_center).norm(), 0.0, 1e-6);
  EXPECT_LT(truth.fit.rms_mm, 1e-6);
  for (double e : truth.signed_distance_mm) ASSERT_LT(std::abs(e), 1e-6);

  // The sensor 1 mm further along its z on the flange than it is.
  const double d = 1.0;
  Eigen::Isometry3d off = s.truth.flange_from_sensor * Eigen::Translation3d(0, 0, d);
  const BaseCloud moved = CloudOfCell(s, off);
  ASSERT_TRUE(moved.fit.ok) << moved.fit.reason;
  const auto [mean, spread] = DistancesByHand(s.session, d);
  EXPECT_NEAR((moved.fit.center - s.truth.sphere_center).norm(), 0.0, 1e-6);
  EXPECT_NEAR(moved.fit.radius_mm, mean, 1e-6);
  EXPECT_NEAR(moved.fit.rms_mm, spread, 1e-6);
  // To first order the spread is d times that of the normal's z component (z - D) / R over the
  // arc (the cosine of its angle from the view, 0.12 to 1): 0.19 mm, where the true hand-eye
  // has none.
  std::vector<double> nz;
  for (const Sample& x : s.session.samples) {
    for (const Eigen::Vector2d& q : x.profile) nz.push_back((q.y() - 260.0) / radius);
  }
  double nz_mean = 0.0, nz_var = 0.0;
  for (double v : nz) nz_mean += v / nz.size();
  for (double v : nz) nz_var += (v - nz_mean) * (v - nz_mean) / nz.size();
  EXPECT_NEAR(moved.fit.rms_mm, d * std::sqrt(nz_var), 0.01);
  EXPECT_GT(moved.fit.rms_mm, 0.15);
  EXPECT_LT(moved.fit.radius_mm, radius - 0.5);  // The arcs move into the sphere: mean -d cos.
  // The signed distances are the points' own: the profile's centre (facing the sensor head-on)
  // moved deepest into the sphere.
  ASSERT_EQ(moved.signed_distance_mm.size(), moved.points.size());
  const auto deepest =
      std::min_element(moved.signed_distance_mm.begin(), moved.signed_distance_mm.end());
  EXPECT_NEAR(*deepest, (radius - d) - moved.fit.radius_mm, 1e-3);
}

TEST(BaseCloudTest, ASensorScaleErrorGivesTheWrongRadiusComputedByHand) {
  // Profiles 1% too large (about the sensor's origin): at the true hand-eye every arc is 1%
  // larger and 2.6 mm further from its sensor.
  const SimulatedSession s = SymmetricCell(0.01);
  const BaseCloud cloud = CloudOfCell(s, s.truth.flange_from_sensor);
  ASSERT_TRUE(cloud.fit.ok) << cloud.fit.reason;
  const auto [mean, spread] = DistancesByHand(s.session, 0.0);
  EXPECT_NEAR((cloud.fit.center - s.truth.sphere_center).norm(), 0.0, 1e-6);
  EXPECT_NEAR(cloud.fit.radius_mm, mean, 1e-6);
  EXPECT_NEAR(cloud.fit.rms_mm, spread, 1e-6);
  EXPECT_LT(cloud.fit.radius_mm, s.truth.sphere_radius_mm - 1.0);

  // In the paper's cell with the default noise, at the hand-eye solved from the scaled
  // profiles (what the window shows): the cloud's radius is off in the sign of the error, by
  // more than 2 sigma in every seed (3 on average), where without the error it is within 4
  // sigma (above), and the cloud's RMS more than doubles.
  double z_sum = 0.0;
  for (double scale : {0.01, -0.01}) {
    for (unsigned seed = 1; seed <= 6; ++seed) {
      SimulatorOptions o;
      o.seed = seed;
      o.profile_scale_error = scale;
      const SimulatedSession p = Simulate(o);
      const CalibrationResult r = Calibrate(p.session, CalibrationOptions());
      const BaseCloud c = ComputeBaseCloud(p.session, r);
      ASSERT_TRUE(c.fit.ok) << c.fit.reason;
      const double z = (c.fit.radius_mm - p.truth.sphere_radius_mm) / c.fit.radius_sigma_mm;
      const double sign = scale > 0 ? 1.0 : -1.0;
      // Measured: 0.076 to 0.107 mm off, 2.4 to 4.2 sigma; the RMS 0.077 to 0.090 mm where the
      // same seed without the error gives 0.029 to 0.044 mm.
      EXPECT_GT(sign * (c.fit.radius_mm - p.truth.sphere_radius_mm), 0.07) << seed;
      EXPECT_GT(sign * z, 2.0) << "scale " << scale << " seed " << seed;
      z_sum += sign * z;
      o.profile_scale_error = 0.0;
      const SimulatedSession clean = Simulate(o);
      const BaseCloud c0 =
          ComputeBaseCloud(clean.session, Calibrate(clean.session, CalibrationOptions()));
      EXPECT_GT(c.fit.rms_mm, 1.5 * c0.fit.rms_mm) << "scale " << scale << " seed " << seed;
    }
  }
  EXPECT_GT(z_sum / 12, 3.0);
}

TEST(BaseCloudTest, UsesTheResultsHandEyeAndUsedSamplesAndKeepsAtMostMaxPoints) {
  SimulatorOptions o;
  o.seed = 3;
  const SimulatedSession s = Simulate(o);
  CalibrationOptions co;
  co.operator_rejected = {s.session.samples[0].id};
  const CalibrationResult r = Calibrate(s.session, co);
  const BaseCloud cloud = ComputeBaseCloud(s.session, r);
  std::vector<ArcFit> arcs;
  std::vector<bool> used;
  ArcsOf(r, &arcs, &used);
  const BaseCloud same = ComputeBaseCloud(s.session, arcs, used, r.solution.flange_from_sensor);
  ASSERT_TRUE(cloud.fit.ok);
  EXPECT_EQ(cloud.points.size(), same.points.size());
  EXPECT_DOUBLE_EQ(cloud.fit.radius_mm, same.fit.radius_mm);
  size_t inliers = 0;
  for (const SampleResult& x : r.samples) {
    if (x.status == SampleStatus::kUsed) inliers += x.arc.inliers.size();
  }
  EXPECT_EQ(cloud.points.size(), inliers);
  EXPECT_EQ(cloud.stride, 1);
  for (int i : cloud.sample) EXPECT_NE(i, 0);  // Rejected by the operator: not in the cloud.
  // A point is its sample's arc inlier mapped by base_from_flange * flange_from_sensor.
  const int i = cloud.sample.front();
  const Sample& first = s.session.samples[i];
  const Eigen::Vector3d expected =
      first.base_from_flange * r.solution.flange_from_sensor *
      s.session.SensorPoint(first.profile[r.samples[i].arc.inliers[0]]);
  EXPECT_NEAR((cloud.points.front() - expected).norm(), 0.0, 1e-9);

  BaseCloudOptions few;
  few.max_points = 1000;
  const BaseCloud thin = ComputeBaseCloud(s.session, r, few);
  EXPECT_EQ(thin.stride, static_cast<int>((inliers + 999) / 1000));
  EXPECT_LE(thin.points.size(), 1000u);
  EXPECT_GT(thin.points.size(), 1000u / 2);
  EXPECT_NEAR(thin.fit.radius_mm, cloud.fit.radius_mm, 3 * thin.fit.radius_sigma_mm);
  // At most max_points whatever it is: ceil(inliers / stride) of them, counted across the
  // profiles (a stride restarted at each profile kept up to one point more per profile).
  for (const size_t cap : {inliers - 1, inliers / 2 + 1, inliers / 3, size_t{97}}) {
    few.max_points = static_cast<int>(cap);
    const BaseCloud c = ComputeBaseCloud(s.session, r, few);
    const size_t stride = (inliers + cap - 1) / cap;
    EXPECT_LE(c.points.size(), cap) << "max_points " << cap;
    EXPECT_EQ(c.points.size(), (inliers + stride - 1) / stride) << "max_points " << cap;
  }

  EXPECT_THROW(ComputeBaseCloud(s.session, arcs, {}, r.solution.flange_from_sensor), InputError);
  few.max_points = 0;
  EXPECT_THROW(ComputeBaseCloud(s.session, r, few), InputError);
}

}  // namespace
}  // namespace spherecal
