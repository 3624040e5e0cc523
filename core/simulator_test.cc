#include "core/simulator.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/session_io.h"

namespace spherecal {
namespace {
namespace fs = std::filesystem;

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

fs::path TempDir(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("spherecal_sim_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

SimulatorOptions NoiseFree() {
  SimulatorOptions o;
  o.noise_free = true;
  return o;
}

// Every noise-free point mapped through the truth lies on the sphere, for every axis choice.
TEST(SimulatorTest, NoiseFreePointsLieOnTheSphere) {
  for (const auto& axes : std::vector<std::array<int, 2>>{{1, 2}, {2, 1}, {0, 2}, {2, 0}, {0, 1}}) {
    SimulatorOptions o = NoiseFree();
    o.profile_axes = axes;
    const SimulatedSession s = Simulate(o);
    ASSERT_EQ(s.session.samples.size(), 30u);
    for (size_t i = 0; i < s.session.samples.size(); ++i) {
      const Sample& smp = s.session.samples[i];
      ASSERT_GT(smp.profile.size(), 50u) << smp.id;
      const Eigen::Isometry3d base_from_sensor =
          s.truth.actual_base_from_flange[i] * s.truth.flange_from_sensor;
      // Noise-free: the session's (commanded) pose is the actual one.
      EXPECT_TRUE(smp.base_from_flange.isApprox(s.truth.actual_base_from_flange[i], 1e-12));
      for (const auto& uv : smp.profile) {
        const Eigen::Vector3d x = base_from_sensor * s.session.SensorPoint(uv);
        EXPECT_NEAR((x - s.truth.sphere_center).norm(), s.truth.sphere_radius_mm, 1e-9);
      }
    }
  }
}

// The visible arc is the near side: the surface normal at every point faces the sensor.
TEST(SimulatorTest, ProfilesShowTheNearSide) {
  const SimulatedSession s = Simulate(NoiseFree());
  for (size_t i = 0; i < s.session.samples.size(); ++i) {
    const Eigen::Isometry3d base_from_sensor =
        s.truth.actual_base_from_flange[i] * s.truth.flange_from_sensor;
    const Eigen::Vector3d origin = base_from_sensor.translation();
    for (const auto& uv : s.session.samples[i].profile) {
      const Eigen::Vector3d x = base_from_sensor * s.session.SensorPoint(uv);
      EXPECT_LT((x - s.truth.sphere_center).dot(x - origin), 0.0);
    }
  }
}

// The sweep crosses the sphere from edge to edge: r/R from about 0.3 to 1 in every group, and
// the true side changes sign once per group.
TEST(SimulatorTest, SweepsCrossTheSphere) {
  const SimulatedSession s = Simulate(NoiseFree());
  for (int g = 0; g < 3; ++g) {
    EXPECT_EQ(s.truth.sides[10 * g], -s.truth.sides[10 * g + 9]);
    int changes = 0;
    for (int k = 1; k < 10; ++k)
      changes += s.truth.sides[10 * g + k] != s.truth.sides[10 * g + k - 1];
    EXPECT_EQ(changes, 1);
  }
}

TEST(SimulatorTest, SameSeedSameBytesOtherSeedOtherBytes) {
  SimulatorOptions o;
  o.outlier_fraction = 0.02;
  o.background = true;
  const fs::path a = TempDir("a"), b = TempDir("b"), c = TempDir("c");
  for (const auto& [dir, seed] : {std::pair{a, 7u}, std::pair{b, 7u}, std::pair{c, 8u}}) {
    o.seed = seed;
    const SimulatedSession s = Simulate(o);
    WriteSession(s.session, dir, false, {{"truth.json", s.truth.ToJson(o.units)}});
  }
  for (const auto& f : {"session.json", "truth.json", "profiles/x03.csv", "profiles/z10.csv"}) {
    EXPECT_EQ(Slurp(a / f), Slurp(b / f)) << f;
  }
  EXPECT_NE(Slurp(a / "profiles/x03.csv"), Slurp(c / "profiles/x03.csv"));
  for (const auto& d : {a, b, c}) fs::remove_all(d);
}

// What is written reads back to the same session, and truth.json says the same as the truth.
TEST(SimulatorTest, WrittenSessionReadsBackWithTruth) {
  for (const std::string units : {"mm", "m"}) {
    SimulatorOptions o = NoiseFree();
    o.units = units;
    o.convention = PoseConvention::kXyzRotvec;
    o.profile_axes = {2, 0};
    const SimulatedSession s = Simulate(o);
    const fs::path dir = TempDir("rb" + units);
    WriteSession(s.session, dir, false, {{"truth.json", s.truth.ToJson(units)}});
    const Session back = ReadSession(dir);
    ASSERT_EQ(back.samples.size(), s.session.samples.size());
    EXPECT_EQ(back.units, units);
    EXPECT_NEAR(back.sphere_radius_mm, 34.75, 1e-12);
    const double scale = units == "m" ? 1e-3 : 1.0;
    const nlohmann::json truth = nlohmann::json::parse(Slurp(dir / "truth.json"));
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r)
      for (int k = 0; k < 4; ++k) m(r, k) = truth["hand_eye"][r][k].get<double>();
    Eigen::Isometry3d he(m);
    he.translation() /= scale;
    EXPECT_TRUE(he.isApprox(s.truth.flange_from_sensor, 1e-12));
    EXPECT_NEAR(truth["sphere_center"][0].get<double>() / scale, s.truth.sphere_center.x(), 1e-9);
    for (size_t i = 0; i < back.samples.size(); ++i) {
      const Eigen::Isometry3d base_from_sensor = back.samples[i].base_from_flange * he;
      for (const auto& uv : back.samples[i].profile) {
        const Eigen::Vector3d x = base_from_sensor * back.SensorPoint(uv);
        EXPECT_NEAR((x - s.truth.sphere_center).norm(), 34.75, 1e-9);
      }
    }
    fs::remove_all(dir);
  }
}

TEST(SimulatorTest, NoiseMovesPointsOffTheSphereByAboutSigma) {
  SimulatorOptions o;
  o.sensor_noise_mm = 0.05;
  o.robot_repeatability_mm = 0;
  o.robot_error_mm = 0;
  o.robot_orientation_error_deg = 0;
  const SimulatedSession s = Simulate(o);
  double sum = 0;
  int n = 0;
  for (size_t i = 0; i < s.session.samples.size(); ++i) {
    const Eigen::Isometry3d bs = s.truth.actual_base_from_flange[i] * s.truth.flange_from_sensor;
    // The plane cuts the sphere in a circle of radius r; an in-plane radial error d moves the
    // point off the sphere by d r / R, so scale back by R / r.
    const Eigen::Vector3d c = bs.inverse() * s.truth.sphere_center;
    const double r = std::sqrt(34.75 * 34.75 - c.x() * c.x());
    for (const auto& uv : s.session.samples[i].profile) {
      const double e = ((bs * s.session.SensorPoint(uv)) - s.truth.sphere_center).norm() - 34.75;
      sum += e * e * (34.75 / r) * (34.75 / r);
      ++n;
    }
  }
  // Radial component of isotropic 2D noise in the plane: sigma.
  EXPECT_NEAR(std::sqrt(sum / n), 0.05, 0.005);
}

// The robot's errors the simulator makes have RobotErrorModel's second moments (what a planner
// predicts with): per pose, per flange orientation (group a's two poses share it) and smooth in
// position (the x error varies with y: positions 300 mm apart in y anti-correlate it).
TEST(SimulatorTest, RobotErrorsHaveTheModelsSecondMoments) {
  const Eigen::Isometry3d start = SimulatedStartPose();
  const Eigen::Vector3d moves[] = {{0, 0, 0}, {0, 300, 0}, {0, 0, 200}, {250, 0, 0}};
  const char* groups[] = {"a", "a", "b", "c"};
  SimulatorOptions o;
  o.preset = "given";
  for (int k = 0; k < 4; ++k) {
    Eigen::Isometry3d p = start;
    p.translation() += moves[k];
    o.given_poses.push_back(p);
    o.given_ids.push_back("p" + std::to_string(k));
    o.given_groups.push_back(groups[k]);
  }
  const RobotErrorModel model = SimulatedRobotError(o);
  EXPECT_EQ(SimulatedRobotError(SimulatorOptions()).smooth_mm, RobotErrorModel().smooth_mm);
  EXPECT_EQ(SimulatedRobotError(SimulatorOptions()).offset_mm, RobotErrorModel().offset_mm);
  EXPECT_EQ(SimulatedRobotError(SimulatorOptions()).repeatability_mm,
            RobotErrorModel().repeatability_mm);
  EXPECT_EQ(SimulatedRobotError(NoiseFree()).smooth_mm, 0.0);
  const int seeds = 20000;
  Eigen::Matrix<double, 12, 12> position = Eigen::Matrix<double, 12, 12>::Zero();
  Eigen::Matrix3d orientation = Eigen::Matrix3d::Zero();
  for (int seed = 0; seed < seeds; ++seed) {
    o.seed = 5001 + static_cast<unsigned>(seed);
    const SimulatedSession s = Simulate(o, SensorModel{8, 14.0, 120.0, 420.0});
    Eigen::Matrix<double, 12, 1> e;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Isometry3d& actual = s.truth.actual_base_from_flange[k];
      e.segment<3>(3 * k) = actual.translation() - o.given_poses[k].translation();
      const Eigen::AngleAxisd turn(o.given_poses[k].linear().transpose() * actual.linear());
      const Eigen::Vector3d w = turn.angle() * turn.axis() / kDegToRad;
      orientation += w * w.transpose();
    }
    position += e * e.transpose();
  }
  position /= seeds;
  orientation /= 4.0 * seeds;
  const double smooth = 0.5 * model.smooth_mm * model.smooth_mm;
  // 20000 seeds: an entry's sampling error is about 1% of smooth_mm^2 / 2.
  for (int a = 0; a < 4; ++a) {
    for (int b = 0; b < 4; ++b) {
      Eigen::Matrix3d want =
          model.SmoothCovariance(o.given_poses[a].translation(), o.given_poses[b].translation());
      if (std::string(groups[a]) == groups[b]) {
        want += Eigen::Matrix3d::Identity() * (model.offset_mm * model.offset_mm / 3.0);
      }
      if (a == b) want += Eigen::Matrix3d::Identity() * std::pow(model.repeatability_mm, 2);
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
          EXPECT_NEAR(position(3 * a + r, 3 * b + c), want(r, c), 0.06 * smooth)
              << "poses " << a << ", " << b << " components " << r << ", " << c;
        }
      }
    }
  }
  // The signature of the smooth error: the x error 300 mm apart in y anti-correlated.
  EXPECT_LT(position(0, 3), -0.6 * smooth);  // With the offset they share: -0.79.
  EXPECT_LT(model.SmoothCovariance(moves[0], moves[1])(0, 0), -0.9 * smooth);
  EXPECT_NEAR(model.SmoothCovariance(moves[0], moves[1])(1, 1), smooth, 1e-12);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(orientation(r, c), r == c ? std::pow(model.orientation_deg, 2) : 0.0,
                  0.1 * std::pow(model.orientation_deg, 2));
    }
  }
}

TEST(SimulatorTest, BackgroundAddsTablePointsAndExtraOrientationsAddSamples) {
  SimulatorOptions o = NoiseFree();
  o.background = true;
  o.extra_orientations = 4;
  const SimulatedSession s = Simulate(o);
  EXPECT_EQ(s.session.samples.size(), 34u);
  const SimulatedSession plain = Simulate(NoiseFree());
  size_t with = 0, without = 0;
  for (size_t i = 0; i < 30; ++i) {
    with += s.session.samples[i].profile.size();
    without += plain.session.samples[i].profile.size();
  }
  EXPECT_GT(with, without + 1000);
}

TEST(SimulatorTest, InvalidOptionsAreRejected) {
  SimulatorOptions o;
  o.outlier_fraction = 0.9;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("outliers"), std::string::npos);
  o = SimulatorOptions();
  o.preset = "nope";
  EXPECT_FALSE(o.IsValid(&error));
}

}  // namespace
}  // namespace spherecal
