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
