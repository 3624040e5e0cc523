// Tests of the robot pose conventions (METHOD.md section 8) against hand-computed rotations.
#include "core/pose.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace spherecal {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

using Eigen::Matrix3d;
using Eigen::Vector3d;

const std::vector<PoseConvention> kEulerConventions = {
    PoseConvention::kKukaXyzabc, PoseConvention::kFanucXyzwpr, PoseConvention::kStaubliXyzrxryrz};

double MaxAbs(const Matrix3d& m) { return m.cwiseAbs().maxCoeff(); }

double RotationDistance(const Matrix3d& a, const Matrix3d& b) { return MaxAbs(a - b); }

// |a - b| for angles in degrees, modulo 360.
double AngleDistanceDeg(double a, double b) { return std::abs(std::remainder(a - b, 360.0)); }

Matrix3d Rows(double a, double b, double c, double d, double e, double f, double g, double h,
              double i) {
  Matrix3d m;
  m << a, b, c, d, e, f, g, h, i;
  return m;
}

// Rz(a) Ry(b) Rx(c), angles in degrees, written out element by element (not via Eigen).
Matrix3d HandZyx(double a_deg, double b_deg, double c_deg) {
  const double ca = std::cos(a_deg * kDeg), sa = std::sin(a_deg * kDeg);
  const double cb = std::cos(b_deg * kDeg), sb = std::sin(b_deg * kDeg);
  const double cc = std::cos(c_deg * kDeg), sc = std::sin(c_deg * kDeg);
  return Rows(ca * cb, ca * sb * sc - sa * cc, ca * sb * cc + sa * sc,  //
              sa * cb, sa * sb * sc + ca * cc, sa * sb * cc - ca * sc,  //
              -sb, cb * sc, cb * cc);
}

// Rx(a) Ry(b) Rz(c), angles in degrees, written out element by element.
Matrix3d HandXyz(double a_deg, double b_deg, double c_deg) {
  const double ca = std::cos(a_deg * kDeg), sa = std::sin(a_deg * kDeg);
  const double cb = std::cos(b_deg * kDeg), sb = std::sin(b_deg * kDeg);
  const double cc = std::cos(c_deg * kDeg), sc = std::sin(c_deg * kDeg);
  return Rows(cb * cc, -cb * sc, sb,                                     //
              ca * sc + sa * sb * cc, ca * cc - sa * sb * sc, -sa * cb,  //
              sa * sc - ca * sb * cc, sa * cc + ca * sb * sc, ca * cb);
}

// The cyclic permutation x -> y -> z -> x: +120 degrees about (1, 1, 1).
Matrix3d CyclicXyz() { return Rows(0, 0, 1, 1, 0, 0, 0, 1, 0); }

Eigen::Isometry3d Parse(PoseConvention convention, const std::vector<double>& values,
                        double length_to_mm = 1.0) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  std::string error;
  EXPECT_TRUE(PoseFromValues(convention, values, length_to_mm, &pose, &error))
      << PoseConventionName(convention) << ": " << error;
  return pose;
}

// Parses and expects failure; returns the error message.
std::string ParseError(PoseConvention convention, const std::vector<double>& values,
                       const PoseParseOptions& options = PoseParseOptions()) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Vector3d(7, 8, 9);
  std::string error;
  EXPECT_FALSE(PoseFromValues(convention, values, 1.0, &pose, &error, options))
      << PoseConventionName(convention);
  EXPECT_FALSE(error.empty());
  EXPECT_EQ(error.find('\n'), std::string::npos) << "error must be one line: " << error;
  // A failed parse leaves the output untouched.
  EXPECT_TRUE(pose.linear().isIdentity(0.0));
  EXPECT_EQ(pose.translation(), Vector3d(7, 8, 9));
  return error;
}

std::vector<double> MatrixValues(const Matrix3d& r, const Vector3d& t) {
  return {r(0, 0), r(0, 1), r(0, 2), t.x(), r(1, 0), r(1, 1), r(1, 2), t.y(),
          r(2, 0), r(2, 1), r(2, 2), t.z(), 0,       0,       0,       1};
}

Eigen::Isometry3d RandomPose(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(-2000.0, 2000.0);
  // A normalised 4D Gaussian is a uniformly distributed rotation.
  Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  q.normalize();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = q.toRotationMatrix();
  pose.translation() = Vector3d(uniform(rng), uniform(rng), uniform(rng));
  return pose;
}

// Checks that the Euler values of a convention are in range: outer angles in (-180, 180],
// middle angle in [-90, 90].
void ExpectEulerRange(PoseConvention convention, const std::vector<double>& v) {
  ASSERT_EQ(v.size(), 6u);
  for (int i : {3, 5}) {
    EXPECT_GT(v[i], -180.0) << PoseConventionName(convention);
    EXPECT_LE(v[i], 180.0) << PoseConventionName(convention);
  }
  EXPECT_GE(v[4], -90.0) << PoseConventionName(convention);
  EXPECT_LE(v[4], 90.0) << PoseConventionName(convention);
}

// ---------------------------------------------------------------------------------------------
// Names, counts, units.

TEST(PoseConventionTest, AllConventionsInMethodOrder) {
  const std::vector<PoseConvention> expected = {
      PoseConvention::kMatrix,     PoseConvention::kXyzQuatWxyz, PoseConvention::kXyzRotvec,
      PoseConvention::kKukaXyzabc, PoseConvention::kFanucXyzwpr, PoseConvention::kStaubliXyzrxryrz};
  EXPECT_EQ(AllPoseConventions(), expected);
}

TEST(PoseConventionTest, FileNames) {
  EXPECT_EQ(PoseConventionName(PoseConvention::kMatrix), "matrix");
  EXPECT_EQ(PoseConventionName(PoseConvention::kXyzQuatWxyz), "xyz_quat_wxyz");
  EXPECT_EQ(PoseConventionName(PoseConvention::kXyzRotvec), "xyz_rotvec");
  EXPECT_EQ(PoseConventionName(PoseConvention::kKukaXyzabc), "kuka_xyzabc");
  EXPECT_EQ(PoseConventionName(PoseConvention::kFanucXyzwpr), "fanuc_xyzwpr");
  EXPECT_EQ(PoseConventionName(PoseConvention::kStaubliXyzrxryrz), "staubli_xyzrxryrz");
}

TEST(PoseConventionTest, NamesRoundTrip) {
  for (PoseConvention c : AllPoseConventions()) {
    const std::optional<PoseConvention> parsed = ParsePoseConvention(PoseConventionName(c));
    ASSERT_TRUE(parsed.has_value()) << PoseConventionName(c);
    EXPECT_EQ(*parsed, c);
  }
}

TEST(PoseConventionTest, UnknownNameIsNullopt) {
  for (const char* name : {"", "kuka", "KUKA_XYZABC", "kuka_xyzabc ", " matrix", "xyz_quat_xyzw",
                           "abb", "ur", "fanuc_xyzwp", "staubli"}) {
    EXPECT_FALSE(ParsePoseConvention(name).has_value()) << "'" << name << "'";
  }
}

TEST(PoseConventionTest, ValueCounts) {
  EXPECT_EQ(PoseValueCount(PoseConvention::kMatrix), 16);
  EXPECT_EQ(PoseValueCount(PoseConvention::kXyzQuatWxyz), 7);
  EXPECT_EQ(PoseValueCount(PoseConvention::kXyzRotvec), 6);
  EXPECT_EQ(PoseValueCount(PoseConvention::kKukaXyzabc), 6);
  EXPECT_EQ(PoseValueCount(PoseConvention::kFanucXyzwpr), 6);
  EXPECT_EQ(PoseValueCount(PoseConvention::kStaubliXyzrxryrz), 6);
  for (PoseConvention c : AllPoseConventions()) {
    EXPECT_EQ(PoseValueNames(c).size(), static_cast<size_t>(PoseValueCount(c)));
    EXPECT_EQ(PoseValueUnits(c, "mm").size(), static_cast<size_t>(PoseValueCount(c)));
    EXPECT_EQ(ValuesFromPose(c, Eigen::Isometry3d::Identity(), 1.0).size(),
              static_cast<size_t>(PoseValueCount(c)));
  }
}

TEST(PoseConventionTest, ValueNames) {
  using V = std::vector<std::string>;
  EXPECT_EQ(PoseValueNames(PoseConvention::kXyzQuatWxyz),
            (V{"x", "y", "z", "qw", "qx", "qy", "qz"}));
  EXPECT_EQ(PoseValueNames(PoseConvention::kXyzRotvec), (V{"x", "y", "z", "rx", "ry", "rz"}));
  EXPECT_EQ(PoseValueNames(PoseConvention::kKukaXyzabc), (V{"x", "y", "z", "A", "B", "C"}));
  EXPECT_EQ(PoseValueNames(PoseConvention::kFanucXyzwpr), (V{"x", "y", "z", "W", "P", "R"}));
  EXPECT_EQ(PoseValueNames(PoseConvention::kStaubliXyzrxryrz),
            (V{"x", "y", "z", "rx", "ry", "rz"}));
  const V matrix = PoseValueNames(PoseConvention::kMatrix);
  ASSERT_EQ(matrix.size(), 16u);
  EXPECT_EQ(matrix[0], "m00");
  EXPECT_EQ(matrix[3], "m03");
  EXPECT_EQ(matrix[4], "m10");
  EXPECT_EQ(matrix[15], "m33");
}

// Shown to 0.1 um and 0.0001 degree: 1e-4 mm, 1e-7 m, 1e-4 deg; 1e-6 rad is 0.00006 degree, a
// quaternion's 1e-6 about 0.0001 degree.
TEST(PoseConventionTest, ValueDecimalsResolveATenthOfAMicrometre) {
  EXPECT_EQ(PoseValueDecimals("mm"), 4);
  EXPECT_EQ(PoseValueDecimals("m"), 7);
  EXPECT_EQ(PoseValueDecimals("deg"), 4);
  EXPECT_EQ(PoseValueDecimals("rad"), 6);
  EXPECT_EQ(PoseValueDecimals(""), 6);
}

TEST(PoseConventionTest, ValueUnits) {
  using V = std::vector<std::string>;
  EXPECT_EQ(PoseValueUnits(PoseConvention::kXyzQuatWxyz, "mm"),
            (V{"mm", "mm", "mm", "", "", "", ""}));
  EXPECT_EQ(PoseValueUnits(PoseConvention::kXyzRotvec, "m"),
            (V{"m", "m", "m", "rad", "rad", "rad"}));
  for (PoseConvention c : kEulerConventions) {
    EXPECT_EQ(PoseValueUnits(c, "in"), (V{"in", "in", "in", "deg", "deg", "deg"}));
  }
  const V matrix = PoseValueUnits(PoseConvention::kMatrix, "mm");
  ASSERT_EQ(matrix.size(), 16u);
  for (int i = 0; i < 16; ++i) {
    EXPECT_EQ(matrix[i], (i == 3 || i == 7 || i == 11) ? "mm" : "") << i;
  }
}

// ---------------------------------------------------------------------------------------------
// Known values, computed by hand.

TEST(PoseKnownValuesTest, KukaSingleAxes) {
  // A = 90: +90 degrees about z, x -> y, y -> -x.
  Eigen::Isometry3d pose = Parse(PoseConvention::kKukaXyzabc, {10, 20, 30, 90, 0, 0});
  EXPECT_LT(RotationDistance(pose.linear(), Rows(0, -1, 0, 1, 0, 0, 0, 0, 1)), 1e-15);
  EXPECT_LT((pose.linear() * Vector3d::UnitX() - Vector3d::UnitY()).norm(), 1e-15);
  EXPECT_EQ(pose.translation(), Vector3d(10, 20, 30));
  // B = 90: +90 about y, z -> x, x -> -z.
  pose = Parse(PoseConvention::kKukaXyzabc, {0, 0, 0, 0, 90, 0});
  EXPECT_LT(RotationDistance(pose.linear(), Rows(0, 0, 1, 0, 1, 0, -1, 0, 0)), 1e-15);
  // C = 90: +90 about x, y -> z.
  pose = Parse(PoseConvention::kKukaXyzabc, {0, 0, 0, 0, 0, 90});
  EXPECT_LT(RotationDistance(pose.linear(), Rows(1, 0, 0, 0, 0, -1, 0, 1, 0)), 1e-15);
}

TEST(PoseKnownValuesTest, KukaOrderRzRyRx) {
  // A = 90, C = 90: Rz(90) Rx(90) maps x -> y, y -> z, z -> x (the reverse order Rx(90) Rz(90)
  // would map x -> z).
  Eigen::Isometry3d pose = Parse(PoseConvention::kKukaXyzabc, {0, 0, 0, 90, 0, 90});
  EXPECT_LT(RotationDistance(pose.linear(), CyclicXyz()), 1e-15);
  // B = 90, C = 90: Ry(90) Rx(90): x -> -z, y -> x, z -> -y.
  pose = Parse(PoseConvention::kKukaXyzabc, {0, 0, 0, 0, 90, 90});
  EXPECT_LT(RotationDistance(pose.linear(), Rows(0, 1, 0, 0, 0, -1, -1, 0, 0)), 1e-15);
  // A general composite against the closed form.
  for (const Vector3d& abc :
       {Vector3d(30, -50, 120), Vector3d(-170, 10, 45), Vector3d(5, 85, -95)}) {
    pose = Parse(PoseConvention::kKukaXyzabc, {0, 0, 0, abc[0], abc[1], abc[2]});
    EXPECT_LT(RotationDistance(pose.linear(), HandZyx(abc[0], abc[1], abc[2])), 1e-15);
  }
}

TEST(PoseKnownValuesTest, FanucWprOrder) {
  // W = 90: +90 degrees about x.
  Eigen::Isometry3d pose = Parse(PoseConvention::kFanucXyzwpr, {1, 2, 3, 90, 0, 0});
  EXPECT_LT(RotationDistance(pose.linear(), Rows(1, 0, 0, 0, 0, -1, 0, 1, 0)), 1e-15);
  EXPECT_EQ(pose.translation(), Vector3d(1, 2, 3));
  // P = 90 about y, R = 90 about z.
  pose = Parse(PoseConvention::kFanucXyzwpr, {0, 0, 0, 0, 90, 0});
  EXPECT_LT(RotationDistance(pose.linear(), Rows(0, 0, 1, 0, 1, 0, -1, 0, 0)), 1e-15);
  pose = Parse(PoseConvention::kFanucXyzwpr, {0, 0, 0, 0, 0, 90});
  EXPECT_LT(RotationDistance(pose.linear(), Rows(0, -1, 0, 1, 0, 0, 0, 0, 1)), 1e-15);
  // W = 90, P = 90: Ry(90) Rx(90): x -> -z, y -> x, z -> -y.
  pose = Parse(PoseConvention::kFanucXyzwpr, {0, 0, 0, 90, 90, 0});
  EXPECT_LT(RotationDistance(pose.linear(), Rows(0, 1, 0, 0, 0, -1, -1, 0, 0)), 1e-15);
  // Rz(R) Ry(P) Rx(W) with the numbers in the order W P R.
  pose = Parse(PoseConvention::kFanucXyzwpr, {0, 0, 0, 120, -50, 30});
  EXPECT_LT(RotationDistance(pose.linear(), HandZyx(30, -50, 120)), 1e-15);
}

TEST(PoseKnownValuesTest, StaubliOrderRxRyRz) {
  // rx = 90, rz = 90: Rx(90) Rz(90) maps x -> z, y -> -x, z -> -y; differs from Rz(90) Rx(90).
  Eigen::Isometry3d pose = Parse(PoseConvention::kStaubliXyzrxryrz, {0, 0, 0, 90, 0, 90});
  EXPECT_LT(RotationDistance(pose.linear(), Rows(0, -1, 0, 0, 0, -1, 1, 0, 0)), 1e-15);
  EXPECT_GT(RotationDistance(pose.linear(), CyclicXyz()), 0.5);
  // rx = 90, ry = 90: Rx(90) Ry(90): x -> Rx(90)(-z) = y, y -> z, z -> x.
  pose = Parse(PoseConvention::kStaubliXyzrxryrz, {0, 0, 0, 90, 90, 0});
  EXPECT_LT(RotationDistance(pose.linear(), CyclicXyz()), 1e-15);
  for (const Vector3d& e : {Vector3d(30, 45, 60), Vector3d(-120, -20, 170)}) {
    pose = Parse(PoseConvention::kStaubliXyzrxryrz, {4, 5, 6, e[0], e[1], e[2]});
    EXPECT_LT(RotationDistance(pose.linear(), HandXyz(e[0], e[1], e[2])), 1e-15);
    EXPECT_EQ(pose.translation(), Vector3d(4, 5, 6));
  }
}

TEST(PoseKnownValuesTest, UrRotvec) {
  Eigen::Isometry3d pose = Parse(PoseConvention::kXyzRotvec, {0, 0, 0, 0, 0, kPi / 2});
  EXPECT_LT(RotationDistance(pose.linear(), Rows(0, -1, 0, 1, 0, 0, 0, 0, 1)), 1e-15);
  pose = Parse(PoseConvention::kXyzRotvec, {0, 0, 0, kPi, 0, 0});
  EXPECT_LT(RotationDistance(pose.linear(), Rows(1, 0, 0, 0, -1, 0, 0, 0, -1)), 1e-15);
  // 120 degrees about (1, 1, 1) / sqrt(3).
  const double k = (2 * kPi / 3) / std::sqrt(3.0);
  pose = Parse(PoseConvention::kXyzRotvec, {0, 0, 0, k, k, k});
  EXPECT_LT(RotationDistance(pose.linear(), CyclicXyz()), 1e-15);
  pose = Parse(PoseConvention::kXyzRotvec, {0, 0, 0, 0, 0, 0});
  EXPECT_TRUE(pose.linear().isIdentity(0.0));
}

TEST(PoseKnownValuesTest, AbbQuaternion) {
  const double h = std::sqrt(0.5);  // cos 45 = sin 45.
  Eigen::Isometry3d pose = Parse(PoseConvention::kXyzQuatWxyz, {1, 2, 3, h, 0, 0, h});
  EXPECT_LT(RotationDistance(pose.linear(), Rows(0, -1, 0, 1, 0, 0, 0, 0, 1)), 1e-15);
  EXPECT_EQ(pose.translation(), Vector3d(1, 2, 3));
  // The order is w x y z: (cos45, sin45, 0, 0) is +90 about x.
  pose = Parse(PoseConvention::kXyzQuatWxyz, {0, 0, 0, h, h, 0, 0});
  EXPECT_LT(RotationDistance(pose.linear(), Rows(1, 0, 0, 0, 0, -1, 0, 1, 0)), 1e-15);
  pose = Parse(PoseConvention::kXyzQuatWxyz, {0, 0, 0, 0.5, 0.5, 0.5, 0.5});
  EXPECT_LT(RotationDistance(pose.linear(), CyclicXyz()), 1e-15);
}

TEST(PoseKnownValuesTest, MatrixAsGiven) {
  const Eigen::Isometry3d pose =
      Parse(PoseConvention::kMatrix, MatrixValues(CyclicXyz(), Vector3d(10, -20, 30)));
  EXPECT_LT(RotationDistance(pose.linear(), CyclicXyz()), 1e-15);
  EXPECT_EQ(pose.translation(), Vector3d(10, -20, 30));
}

TEST(PoseKnownValuesTest, ValuesFromKnownPoses) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = CyclicXyz();  // Rz(90) Rx(90) = Rx(90) Ry(90), 120 about (1,1,1).
  pose.translation() = Vector3d(100, 200, 300);
  auto expect_near = [](const std::vector<double>& got, const std::vector<double>& want) {
    ASSERT_EQ(got.size(), want.size());
    for (size_t i = 0; i < want.size(); ++i) {
      EXPECT_NEAR(got[i], want[i], 1e-12) << i;
    }
  };
  expect_near(ValuesFromPose(PoseConvention::kKukaXyzabc, pose, 1.0), {100, 200, 300, 90, 0, 90});
  expect_near(ValuesFromPose(PoseConvention::kFanucXyzwpr, pose, 1.0), {100, 200, 300, 90, 0, 90});
  expect_near(ValuesFromPose(PoseConvention::kStaubliXyzrxryrz, pose, 1.0),
              {100, 200, 300, 90, 90, 0});
  expect_near(ValuesFromPose(PoseConvention::kXyzQuatWxyz, pose, 1.0),
              {100, 200, 300, 0.5, 0.5, 0.5, 0.5});
  const double k = (2 * kPi / 3) / std::sqrt(3.0);
  expect_near(ValuesFromPose(PoseConvention::kXyzRotvec, pose, 1.0), {100, 200, 300, k, k, k});
  expect_near(ValuesFromPose(PoseConvention::kMatrix, pose, 1.0),
              MatrixValues(CyclicXyz(), Vector3d(100, 200, 300)));
  // FANUC's numbers are W P R = C B A of KUKA: Rz(30) Ry(-50) Rx(120).
  pose.linear() = HandZyx(30, -50, 120);
  expect_near(ValuesFromPose(PoseConvention::kKukaXyzabc, pose, 1.0),
              {100, 200, 300, 30, -50, 120});
  expect_near(ValuesFromPose(PoseConvention::kFanucXyzwpr, pose, 1.0),
              {100, 200, 300, 120, -50, 30});
}

TEST(PoseKnownValuesTest, TranslationScaledByLengthUnit) {
  // UR reports metres: 1 m = 1000 mm.
  for (PoseConvention c : AllPoseConventions()) {
    std::vector<double> values = ValuesFromPose(c, Eigen::Isometry3d::Identity(), 1.0);
    const std::vector<int> t_index =
        c == PoseConvention::kMatrix ? std::vector<int>{3, 7, 11} : std::vector<int>{0, 1, 2};
    values[t_index[0]] = 0.1;
    values[t_index[1]] = -0.25;
    values[t_index[2]] = 1.5;
    const Eigen::Isometry3d pose = Parse(c, values, 1000.0);
    EXPECT_NEAR(pose.translation().x(), 100.0, 1e-12) << PoseConventionName(c);
    EXPECT_NEAR(pose.translation().y(), -250.0, 1e-12) << PoseConventionName(c);
    EXPECT_NEAR(pose.translation().z(), 1500.0, 1e-12) << PoseConventionName(c);
    const std::vector<double> back = ValuesFromPose(c, pose, 1000.0);
    EXPECT_NEAR(back[t_index[0]], 0.1, 1e-15) << PoseConventionName(c);
    EXPECT_NEAR(back[t_index[1]], -0.25, 1e-15) << PoseConventionName(c);
    EXPECT_NEAR(back[t_index[2]], 1.5, 1e-15) << PoseConventionName(c);
    // Inches.
    EXPECT_NEAR(Parse(c, values, 25.4).translation().z(), 38.1, 1e-12) << PoseConventionName(c);
  }
}

// ---------------------------------------------------------------------------------------------
// Round trips.

TEST(PoseRoundTripTest, PoseThroughValuesForRandomPoses) {
  std::mt19937 rng(20240611);
  for (double length_to_mm : {1.0, 1000.0}) {
    for (PoseConvention c : AllPoseConventions()) {
      double worst_rotation = 0, worst_translation = 0;
      for (int n = 0; n < 5000; ++n) {
        const Eigen::Isometry3d pose = RandomPose(rng);
        const std::vector<double> values = ValuesFromPose(c, pose, length_to_mm);
        ASSERT_EQ(values.size(), static_cast<size_t>(PoseValueCount(c)));
        Eigen::Isometry3d back;
        std::string error;
        ASSERT_TRUE(PoseFromValues(c, values, length_to_mm, &back, &error)) << error;
        worst_rotation = std::max(worst_rotation, RotationDistance(back.linear(), pose.linear()));
        worst_translation = std::max(
            worst_translation, (back.translation() - pose.translation()).cwiseAbs().maxCoeff());
        if (c == PoseConvention::kKukaXyzabc || c == PoseConvention::kFanucXyzwpr ||
            c == PoseConvention::kStaubliXyzrxryrz) {
          ExpectEulerRange(c, values);
        } else if (c == PoseConvention::kXyzQuatWxyz) {
          EXPECT_GE(values[3], 0.0);
        } else if (c == PoseConvention::kXyzRotvec) {
          EXPECT_LE(Vector3d(values[3], values[4], values[5]).norm(), kPi + 1e-15);
        }
      }
      EXPECT_LT(worst_rotation, 1e-13) << PoseConventionName(c) << " length_to_mm " << length_to_mm;
      EXPECT_LT(worst_translation, 1e-11) << PoseConventionName(c);
    }
  }
}

TEST(PoseRoundTripTest, EulerValuesWhereUnique) {
  // Outer angles in (-180, 180], middle angle away from +-90: the triple is unique, so the
  // values must come back as given.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> outer(-180.0, 180.0), middle(-89.9, 89.9);
  for (PoseConvention c : kEulerConventions) {
    for (int n = 0; n < 3000; ++n) {
      const std::vector<double> values = {1, -2, 3, outer(rng), middle(rng), outer(rng)};
      const std::vector<double> back = ValuesFromPose(c, Parse(c, values), 1.0);
      ASSERT_EQ(back.size(), 6u);
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(back[i], values[i], 1e-15);
      }
      for (int i = 3; i < 6; ++i) {
        EXPECT_LT(AngleDistanceDeg(back[i], values[i]), 1e-9)
            << PoseConventionName(c) << " value " << i << ": " << values[3] << " " << values[4]
            << " " << values[5];
      }
      ExpectEulerRange(c, back);
    }
  }
}

TEST(PoseRoundTripTest, EulerAngle180ComesBackAs180) {
  for (PoseConvention c : kEulerConventions) {
    const std::vector<double> back =
        ValuesFromPose(c, Parse(c, {0, 0, 0, -180, 0, 0}), 1.0);  // Same as +180.
    EXPECT_NEAR(back[3], 180.0, 1e-12) << PoseConventionName(c);
    ExpectEulerRange(c, back);
    const std::vector<double> back2 = ValuesFromPose(c, Parse(c, {0, 0, 0, 0, 0, 180}), 1.0);
    EXPECT_NEAR(back2[5], 180.0, 1e-12) << PoseConventionName(c);
    ExpectEulerRange(c, back2);
  }
}

TEST(PoseRoundTripTest, EulerValuesOutsideRangeGiveSameRotation) {
  // Any angles (middle beyond +-90, outer beyond 180) parse; formatting returns in-range
  // angles of the same rotation.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> any(-400.0, 400.0);
  for (PoseConvention c : kEulerConventions) {
    for (int n = 0; n < 2000; ++n) {
      const Eigen::Isometry3d pose = Parse(c, {0, 0, 0, any(rng), any(rng), any(rng)});
      const std::vector<double> back = ValuesFromPose(c, pose, 1.0);
      ExpectEulerRange(c, back);
      EXPECT_LT(RotationDistance(Parse(c, back).linear(), pose.linear()), 1e-13);
    }
  }
}

TEST(PoseRoundTripTest, QuaternionValuesWhereUnique) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  for (int n = 0; n < 3000; ++n) {
    Eigen::Quaterniond q(std::abs(normal(rng)) + 1e-3, normal(rng), normal(rng), normal(rng));
    q.normalize();
    const std::vector<double> values = {5, 6, 7, q.w(), q.x(), q.y(), q.z()};
    const std::vector<double> back = ValuesFromPose(
        PoseConvention::kXyzQuatWxyz, Parse(PoseConvention::kXyzQuatWxyz, values), 1.0);
    for (int i = 0; i < 7; ++i) {
      EXPECT_NEAR(back[i], values[i], 1e-14) << i;
    }
  }
}

TEST(PoseRoundTripTest, RotvecValuesWhereUnique) {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> angle(0.0, kPi - 1e-6);
  for (int n = 0; n < 3000; ++n) {
    const Vector3d v = Vector3d(normal(rng), normal(rng), normal(rng)).normalized() * angle(rng);
    const std::vector<double> values = {5, 6, 7, v.x(), v.y(), v.z()};
    const std::vector<double> back =
        ValuesFromPose(PoseConvention::kXyzRotvec, Parse(PoseConvention::kXyzRotvec, values), 1.0);
    // Near pi the axis is conditioned like 1/(pi - angle); 1e-6 from pi still gives ~1e-10.
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(back[i], values[i], 1e-9) << i;
    }
  }
}

TEST(PoseRoundTripTest, MatrixValues) {
  std::mt19937 rng(9);
  for (int n = 0; n < 1000; ++n) {
    const Eigen::Isometry3d pose = RandomPose(rng);
    const std::vector<double> values = ValuesFromPose(PoseConvention::kMatrix, pose, 1.0);
    EXPECT_EQ(values[12], 0.0);
    EXPECT_EQ(values[13], 0.0);
    EXPECT_EQ(values[14], 0.0);
    EXPECT_EQ(values[15], 1.0);
    const std::vector<double> back =
        ValuesFromPose(PoseConvention::kMatrix, Parse(PoseConvention::kMatrix, values), 1.0);
    for (int i = 0; i < 16; ++i) {
      EXPECT_NEAR(back[i], values[i], 1e-12) << i;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Gimbal lock (B = +-90 for KUKA, P = +-90 for FANUC, ry = +-90 for Staubli).

// Values with the middle angle set, for a convention.
std::vector<double> WithMiddle(double first, double middle, double last) {
  return {0, 0, 0, first, middle, last};
}

TEST(PoseGimbalLockTest, ExactLockPutsRotationInFirstAngle) {
  // Hand-derived: Rz(A) Ry(+90) Rx(C) = Rz(A - C) Ry(90), Rz(A) Ry(-90) Rx(C) = Rz(A + C) Ry(-90);
  // Rx(a) Ry(+90) Rz(c) = Rx(a + c) Ry(90), Rx(a) Ry(-90) Rz(c) = Rx(a - c) Ry(-90);
  // FANUC Rz(R) Ry(+90) Rx(W) = Ry(90) Rx(W - R), Rz(R) Ry(-90) Rx(W) = Ry(-90) Rx(W + R).
  struct Case {
    PoseConvention convention;
    double middle;
    double expected_first;
  };
  const std::vector<Case> cases = {
      {PoseConvention::kKukaXyzabc, 90, 10},       {PoseConvention::kKukaXyzabc, -90, 50},
      {PoseConvention::kStaubliXyzrxryrz, 90, 50}, {PoseConvention::kStaubliXyzrxryrz, -90, 10},
      {PoseConvention::kFanucXyzwpr, 90, 10},      {PoseConvention::kFanucXyzwpr, -90, 50},
  };
  for (const Case& k : cases) {
    // FANUC's first number is W, so for W = 30, R = 20: W - R = 10 and W + R = 50.
    const std::vector<double> values = WithMiddle(30, k.middle, 20);
    const Eigen::Isometry3d pose = Parse(k.convention, values);
    const std::vector<double> back = ValuesFromPose(k.convention, pose, 1.0);
    const std::string name =
        PoseConventionName(k.convention) + " middle " + std::to_string(k.middle);
    EXPECT_NEAR(back[3], k.expected_first, 1e-9) << name;
    EXPECT_NEAR(back[4], k.middle, 1e-9) << name;
    EXPECT_EQ(back[5], 0.0) << name;
    EXPECT_LT(RotationDistance(Parse(k.convention, back).linear(), pose.linear()), 1e-12) << name;
    // Formatting the formatted values again changes nothing.
    const std::vector<double> again = ValuesFromPose(k.convention, Parse(k.convention, back), 1.0);
    for (int i = 3; i < 6; ++i) {
      EXPECT_NEAR(again[i], back[i], 1e-9) << name << " value " << i;
    }
  }
}

TEST(PoseGimbalLockTest, KukaLockAgainstHandMatrix) {
  // B = 90, A - C = 10: Rz(10) Ry(90) = [[0, -s, c], [0, c, s], [-1, 0, 0]] with c, s of 10 deg.
  const double c = std::cos(10 * kDeg), s = std::sin(10 * kDeg);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Rows(0, -s, c, 0, c, s, -1, 0, 0);
  const std::vector<double> v = ValuesFromPose(PoseConvention::kKukaXyzabc, pose, 1.0);
  EXPECT_NEAR(v[3], 10, 1e-12);
  EXPECT_NEAR(v[4], 90, 1e-12);
  EXPECT_EQ(v[5], 0.0);
}

TEST(PoseGimbalLockTest, NeighbourhoodReproducesRotation) {
  // Exactly at, and within 1e-12 .. 1e-3 degrees of, the singularity on both sides: the
  // returned angles must reproduce the rotation to 1e-9 whatever the split between the outer
  // angles.
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> outer(-180.0, 180.0);
  const std::vector<double> offsets = {0,     1e-12, -1e-12, 1e-10, -1e-10, 1e-9,  -1e-9,
                                       1e-8,  -1e-8, 1e-7,   -1e-7, 1e-6,   -1e-6, 1e-4,
                                       -1e-4, 1e-3,  -1e-3,  0.01,  -0.01};
  for (PoseConvention c : kEulerConventions) {
    double worst = 0;
    for (double lock : {90.0, -90.0}) {
      for (double offset : offsets) {
        for (int n = 0; n < 200; ++n) {
          const Eigen::Isometry3d pose =
              Parse(c, WithMiddle(outer(rng), lock + offset, outer(rng)));
          const std::vector<double> back = ValuesFromPose(c, pose, 1.0);
          ExpectEulerRange(c, back);
          const double d = RotationDistance(Parse(c, back).linear(), pose.linear());
          worst = std::max(worst, d);
          EXPECT_LT(d, 1e-9) << PoseConventionName(c) << " middle " << lock << " + " << offset;
          EXPECT_LT(std::abs(std::abs(back[4]) - 90.0), std::abs(offset) + 1e-9);
        }
      }
    }
    EXPECT_LT(worst, 1e-11) << PoseConventionName(c);
  }
}

TEST(PoseGimbalLockTest, NoisyLockedMatrices) {
  // A locked rotation perturbed by rounding-level noise (as after a chain of products).
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> outer(-180.0, 180.0);
  std::normal_distribution<double> normal;
  for (PoseConvention c : kEulerConventions) {
    for (double lock : {90.0, -90.0}) {
      for (double noise : {1e-16, 1e-14, 1e-12, 1e-10}) {
        for (int n = 0; n < 200; ++n) {
          Eigen::Isometry3d pose = Parse(c, WithMiddle(outer(rng), lock, outer(rng)));
          const Vector3d w = Vector3d(normal(rng), normal(rng), normal(rng)) * noise;
          pose.linear() =
              pose.linear() * Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
          const std::vector<double> back = ValuesFromPose(c, pose, 1.0);
          ExpectEulerRange(c, back);
          EXPECT_LT(RotationDistance(Parse(c, back).linear(), pose.linear()), 1e-9)
              << PoseConventionName(c) << " noise " << noise;
        }
      }
    }
  }
}

TEST(PoseGimbalLockTest, NeighbourhoodWithAbsoluteRoundingNoise) {
  // Rotations built by Parse keep the tiny entries (cos B times something) relatively exact,
  // which hides an extraction that reads both outer angles from those entries. G^T (G R) with
  // a generic G adds absolute rounding noise (~1e-16) to every entry, as a real chain of
  // transforms or a printed matrix does; 1e-7 degrees from the lock the tiny entries are
  // ~1.7e-9, so a naive extraction would be off by ~1e-7 while the robust one stays ~1e-15.
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> outer(-180.0, 180.0);
  for (PoseConvention c : kEulerConventions) {
    for (double lock : {90.0, -90.0}) {
      for (double offset : {0.0, 1e-9, -1e-9, 1e-8, -1e-8, 1e-7, -1e-7, 1e-6, -1e-6}) {
        for (int n = 0; n < 100; ++n) {
          const Matrix3d r = Parse(c, WithMiddle(outer(rng), lock + offset, outer(rng))).linear();
          const Matrix3d g = RandomPose(rng).linear();
          Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
          pose.linear() = g.transpose() * (g * r);
          const std::vector<double> back = ValuesFromPose(c, pose, 1.0);
          ExpectEulerRange(c, back);
          EXPECT_LT(RotationDistance(Parse(c, back).linear(), pose.linear()), 1e-12)
              << PoseConventionName(c) << " middle " << lock << " + " << offset;
        }
      }
    }
  }
}

TEST(PoseGimbalLockTest, NearLockValuesWhereUnique) {
  // +-89.999 is away from the lock by more than the conditioning needs: values round-trip.
  for (PoseConvention c : kEulerConventions) {
    for (double middle : {89.999, -89.999, 89.9999, -89.9999}) {
      const std::vector<double> values = WithMiddle(-35, middle, 140);
      const std::vector<double> back = ValuesFromPose(c, Parse(c, values), 1.0);
      // The outer angles are conditioned like 1/cos(middle) ~ 6e5: error ~1e-10 deg.
      for (int i = 3; i < 6; ++i) {
        EXPECT_LT(AngleDistanceDeg(back[i], values[i]), 1e-7)
            << PoseConventionName(c) << " middle " << middle << " value " << i;
      }
    }
  }
}

TEST(PoseGimbalLockTest, BeyondNinetyFoldsBack) {
  // B = 90 + d is the rotation of B = 90 - d with A and C turned by 180.
  for (double d : {1e-6, 1e-3, 10.0}) {
    const Eigen::Isometry3d pose = Parse(PoseConvention::kKukaXyzabc, WithMiddle(20, 90 + d, 30));
    const std::vector<double> back = ValuesFromPose(PoseConvention::kKukaXyzabc, pose, 1.0);
    EXPECT_LT(RotationDistance(HandZyx(back[3], back[4], back[5]), pose.linear()), 1e-12);
    EXPECT_LT(RotationDistance(HandZyx(-160, 90 - d, -150), pose.linear()), 1e-12);
    if (d >= 1e-3) {
      EXPECT_NEAR(back[3], -160, 1e-6) << d;
      EXPECT_NEAR(back[4], 90 - d, 1e-9) << d;
      EXPECT_NEAR(back[5], -150, 1e-6) << d;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Rotation vectors near 0 and pi.

TEST(PoseRotvecTest, NearZero) {
  EXPECT_EQ(ValuesFromPose(PoseConvention::kXyzRotvec, Eigen::Isometry3d::Identity(), 1.0),
            (std::vector<double>{0, 0, 0, 0, 0, 0}));
  for (double scale : {1e-4, 1e-8, 1e-12, 1e-15}) {
    const Vector3d v = Vector3d(1, -2, 3) * scale;
    const Eigen::Isometry3d pose =
        Parse(PoseConvention::kXyzRotvec, {0, 0, 0, v.x(), v.y(), v.z()});
    // First order: R = I + [v]x, hand-computed.
    const Matrix3d first_order = Rows(1, -v.z(), v.y(), v.z(), 1, -v.x(), -v.y(), v.x(), 1);
    EXPECT_LT(RotationDistance(pose.linear(), first_order), 10 * scale * scale + 1e-16);
    const std::vector<double> back = ValuesFromPose(PoseConvention::kXyzRotvec, pose, 1.0);
    // Relative accuracy is kept at tiny angles (no acos of a number near 1).
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(back[3 + i], v[i], 1e-6 * scale) << scale;
    }
  }
}

TEST(PoseRotvecTest, NearPi) {
  std::mt19937 rng(19);
  std::normal_distribution<double> normal;
  for (double delta : {0.0, 1e-15, 1e-12, 1e-9, 1e-6, -1e-9, -1e-6}) {  // angle = pi - delta.
    for (int n = 0; n < 200; ++n) {
      const Vector3d axis = Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
      const Vector3d v = axis * (kPi - delta);
      const Eigen::Isometry3d pose =
          Parse(PoseConvention::kXyzRotvec, {0, 0, 0, v.x(), v.y(), v.z()});
      const std::vector<double> back = ValuesFromPose(PoseConvention::kXyzRotvec, pose, 1.0);
      const Vector3d w(back[3], back[4], back[5]);
      EXPECT_LE(w.norm(), kPi + 1e-15);
      EXPECT_NEAR(w.norm(), kPi - std::abs(delta), 1e-8);
      // Axis either +-axis (both are valid at exactly pi).
      EXPECT_GT(std::abs(w.normalized().dot(axis)), 1 - 1e-12);
      EXPECT_LT(RotationDistance(Parse(PoseConvention::kXyzRotvec, back).linear(), pose.linear()),
                1e-13);
    }
  }
  // Exactly pi about x: +-(pi, 0, 0).
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Rows(1, 0, 0, 0, -1, 0, 0, 0, -1);
  const std::vector<double> back = ValuesFromPose(PoseConvention::kXyzRotvec, pose, 1.0);
  EXPECT_NEAR(std::abs(back[3]), kPi, 1e-15);
  EXPECT_NEAR(back[4], 0.0, 1e-15);
  EXPECT_NEAR(back[5], 0.0, 1e-15);
}

TEST(PoseRotvecTest, AngleBeyondPiWrapsToShorterRotation) {
  // 270 degrees about +z is 90 degrees about -z.
  const Eigen::Isometry3d pose = Parse(PoseConvention::kXyzRotvec, {0, 0, 0, 0, 0, 1.5 * kPi});
  const std::vector<double> back = ValuesFromPose(PoseConvention::kXyzRotvec, pose, 1.0);
  EXPECT_NEAR(back[3], 0, 1e-15);
  EXPECT_NEAR(back[4], 0, 1e-15);
  EXPECT_NEAR(back[5], -0.5 * kPi, 1e-14);
  // 2 pi is the identity.
  EXPECT_LT(RotationDistance(Parse(PoseConvention::kXyzRotvec, {0, 0, 0, 2 * kPi, 0, 0}).linear(),
                             Matrix3d::Identity()),
            1e-15);
}

// ---------------------------------------------------------------------------------------------
// Quaternions.

TEST(PoseQuaternionTest, NegatedQuaternionIsSameRotation) {
  std::mt19937 rng(23);
  std::normal_distribution<double> normal;
  for (int n = 0; n < 1000; ++n) {
    Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
    q.normalize();
    const Eigen::Isometry3d a =
        Parse(PoseConvention::kXyzQuatWxyz, {1, 2, 3, q.w(), q.x(), q.y(), q.z()});
    const Eigen::Isometry3d b =
        Parse(PoseConvention::kXyzQuatWxyz, {1, 2, 3, -q.w(), -q.x(), -q.y(), -q.z()});
    EXPECT_LT(RotationDistance(a.linear(), b.linear()), 1e-15);
    const std::vector<double> va = ValuesFromPose(PoseConvention::kXyzQuatWxyz, a, 1.0);
    const std::vector<double> vb = ValuesFromPose(PoseConvention::kXyzQuatWxyz, b, 1.0);
    EXPECT_GE(va[3], 0.0);
    for (int i = 0; i < 7; ++i) {
      EXPECT_NEAR(va[i], vb[i], 1e-15);
    }
    // Output is q or -q, whichever has w >= 0.
    const double sign = q.w() >= 0 ? 1.0 : -1.0;
    EXPECT_NEAR(va[3], sign * q.w(), 1e-14);
    EXPECT_NEAR(va[4], sign * q.x(), 1e-14);
    EXPECT_NEAR(va[5], sign * q.y(), 1e-14);
    EXPECT_NEAR(va[6], sign * q.z(), 1e-14);
  }
}

TEST(PoseQuaternionTest, HalfTurnHasNonNegativeW) {
  // 180 degrees: w = 0 (to rounding), which must not come out negative beyond rounding.
  for (const Vector3d& axis : {Vector3d(1, 0, 0), Vector3d(0, 1, 0), Vector3d(1, 1, 1).normalized(),
                               Vector3d(-1, 2, -3).normalized()}) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::AngleAxisd(kPi, axis).toRotationMatrix();
    const std::vector<double> v = ValuesFromPose(PoseConvention::kXyzQuatWxyz, pose, 1.0);
    EXPECT_GE(v[3], 0.0);
    EXPECT_NEAR(v[3], 0.0, 1e-15);
    EXPECT_NEAR(std::abs(Vector3d(v[4], v[5], v[6]).dot(axis)), 1.0, 1e-15);
  }
}

TEST(PoseQuaternionTest, NonUnitBeyondToleranceRejected) {
  EXPECT_EQ(ParseError(PoseConvention::kXyzQuatWxyz, {0, 0, 0, 1.02, 0, 0, 0}),
            "quaternion norm 1.0200 differs from 1 by more than 0.001");
  ParseError(PoseConvention::kXyzQuatWxyz, {0, 0, 0, 0.998, 0, 0, 0});
  ParseError(PoseConvention::kXyzQuatWxyz, {0, 0, 0, 0, 0, 0, 0});
  ParseError(PoseConvention::kXyzQuatWxyz, {0, 0, 0, 0.5, 0.5, 0.5, 0.502});  // Norm 1.001.
  // A custom tolerance.
  PoseParseOptions strict;
  strict.quaternion_norm_tolerance = 1e-6;
  EXPECT_EQ(ParseError(PoseConvention::kXyzQuatWxyz, {0, 0, 0, 1.00001, 0, 0, 0}, strict),
            "quaternion norm 1.0000 differs from 1 by more than 1e-06");
}

TEST(PoseQuaternionTest, NonUnitWithinToleranceNormalised) {
  const double h = std::sqrt(0.5);
  for (double scale : {1.0009, 0.9991, 1.0 + 1e-12}) {
    const Eigen::Isometry3d pose =
        Parse(PoseConvention::kXyzQuatWxyz, {0, 0, 0, h * scale, 0, 0, h * scale});
    EXPECT_LT(RotationDistance(pose.linear(), Rows(0, -1, 0, 1, 0, 0, 0, 0, 1)), 1e-15) << scale;
    EXPECT_LT(MaxAbs(pose.linear().transpose() * pose.linear() - Matrix3d::Identity()), 1e-15);
  }
}

// ---------------------------------------------------------------------------------------------
// Matrices.

TEST(PoseMatrixTest, NonOrthonormalBeyondToleranceRejected) {
  Matrix3d r = Matrix3d::Identity();
  r(0, 1) = 2e-4;  // (R^T R - I)(0,1) = 2e-4.
  EXPECT_NE(
      ParseError(PoseConvention::kMatrix, MatrixValues(r, Vector3d::Zero())).find("orthonormal"),
      std::string::npos);
  ParseError(PoseConvention::kMatrix,
             MatrixValues(1.0001 * Matrix3d::Identity(), Vector3d::Zero()));
  ParseError(PoseConvention::kMatrix, MatrixValues(Matrix3d::Zero(), Vector3d::Zero()));
  ParseError(PoseConvention::kMatrix, MatrixValues(2 * CyclicXyz(), Vector3d::Zero()));
}

TEST(PoseMatrixTest, NonOrthonormalWithinToleranceProjected) {
  // R = Q (I + S) with S symmetric: the polar decomposition says the nearest rotation is Q.
  const Matrix3d q = HandZyx(30, -50, 120);
  const Matrix3d s = Rows(2e-5, 1e-5, -1.5e-5, 1e-5, -1e-5, 0.5e-5, -1.5e-5, 0.5e-5, 1e-5);
  const Matrix3d r = q * (Matrix3d::Identity() + s);
  ASSERT_LT(MaxAbs(r.transpose() * r - Matrix3d::Identity()), 1e-4);
  ASSERT_GT(MaxAbs(r - q), 1e-5);
  const Eigen::Isometry3d pose = Parse(PoseConvention::kMatrix, MatrixValues(r, Vector3d(1, 2, 3)));
  EXPECT_LT(RotationDistance(pose.linear(), q), 1e-9);
  EXPECT_LT(MaxAbs(pose.linear().transpose() * pose.linear() - Matrix3d::Identity()), 1e-15);
  EXPECT_NEAR(pose.linear().determinant(), 1.0, 1e-15);
  EXPECT_EQ(pose.translation(), Vector3d(1, 2, 3));
  // A uniform scale of 1.00004 ((R^T R - I) = 8e-5) projects back onto the rotation itself.
  const Eigen::Isometry3d scaled =
      Parse(PoseConvention::kMatrix, MatrixValues(1.00004 * CyclicXyz(), Vector3d::Zero()));
  EXPECT_LT(RotationDistance(scaled.linear(), CyclicXyz()), 1e-15);
  // A custom, looser tolerance accepts 2e-4.
  PoseParseOptions loose;
  loose.orthonormal_tolerance = 1e-3;
  Eigen::Isometry3d loose_pose;
  std::string error;
  EXPECT_TRUE(PoseFromValues(PoseConvention::kMatrix,
                             MatrixValues(1.0001 * Matrix3d::Identity(), Vector3d::Zero()), 1.0,
                             &loose_pose, &error, loose))
      << error;
  EXPECT_LT(RotationDistance(loose_pose.linear(), Matrix3d::Identity()), 1e-15);
}

TEST(PoseMatrixTest, ReflectionRejected) {
  const std::string error = ParseError(
      PoseConvention::kMatrix, MatrixValues(Rows(1, 0, 0, 0, 1, 0, 0, 0, -1), Vector3d::Zero()));
  EXPECT_NE(error.find("determinant"), std::string::npos) << error;
  ParseError(PoseConvention::kMatrix, MatrixValues(-Matrix3d::Identity(), Vector3d::Zero()));
  ParseError(PoseConvention::kMatrix, MatrixValues(-CyclicXyz(), Vector3d(1, 2, 3)));
}

TEST(PoseMatrixTest, LastRowMustBe0001) {
  for (int i = 12; i < 16; ++i) {
    std::vector<double> values = MatrixValues(CyclicXyz(), Vector3d(1, 2, 3));
    values[i] += 1e-3;
    EXPECT_NE(ParseError(PoseConvention::kMatrix, values).find("last row"), std::string::npos);
    values[i] += 1.0;
    ParseError(PoseConvention::kMatrix, values);
  }
  std::vector<double> values = MatrixValues(CyclicXyz(), Vector3d(1, 2, 3));
  values[15] = 0.0;  // An affine matrix with a zero corner.
  ParseError(PoseConvention::kMatrix, values);
  // Within tolerance is accepted.
  values = MatrixValues(CyclicXyz(), Vector3d(1, 2, 3));
  values[14] = 5e-5;
  values[15] = 1 - 5e-5;
  const Eigen::Isometry3d pose = Parse(PoseConvention::kMatrix, values);
  EXPECT_LT(RotationDistance(pose.linear(), CyclicXyz()), 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Input errors.

TEST(PoseErrorTest, WrongCountRejectedForEveryConvention) {
  EXPECT_EQ(ParseError(PoseConvention::kKukaXyzabc, {1, 2, 3, 4, 5}),
            "expected 6 numbers (x y z A B C) for kuka_xyzabc, got 5");
  EXPECT_EQ(ParseError(PoseConvention::kFanucXyzwpr, {1, 2, 3, 4, 5, 6, 7}),
            "expected 6 numbers (x y z W P R) for fanuc_xyzwpr, got 7");
  EXPECT_EQ(ParseError(PoseConvention::kXyzQuatWxyz, {1, 0, 0, 0, 0, 0}),
            "expected 7 numbers (x y z qw qx qy qz) for xyz_quat_wxyz, got 6");
  EXPECT_EQ(ParseError(PoseConvention::kMatrix, std::vector<double>(12, 0.0)),
            "expected 16 numbers (row-major 4x4) for matrix, got 12");
  for (PoseConvention c : AllPoseConventions()) {
    const std::vector<double> good = ValuesFromPose(c, Eigen::Isometry3d::Identity(), 1.0);
    for (size_t count : {size_t{0}, good.size() - 1, good.size() + 1}) {
      std::vector<double> values(good.begin(), good.begin() + std::min(count, good.size()));
      values.resize(count, 0.0);
      const std::string error = ParseError(c, values);
      EXPECT_EQ(error.rfind("expected " + std::to_string(good.size()) + " numbers", 0), 0u)
          << error;
      EXPECT_NE(error.find(PoseConventionName(c)), std::string::npos) << error;
      EXPECT_NE(error.find("got " + std::to_string(count)), std::string::npos) << error;
    }
  }
}

TEST(PoseErrorTest, NonFiniteRejectedAnywhere) {
  EXPECT_EQ(ParseError(PoseConvention::kKukaXyzabc, {1, 2, 3, 4, std::nan(""), 6}),
            "value 4 (B) is not a finite number");
  const double inf = std::numeric_limits<double>::infinity();
  for (PoseConvention c : AllPoseConventions()) {
    const std::vector<double> good = ValuesFromPose(c, Eigen::Isometry3d::Identity(), 1.0);
    const std::vector<std::string> names = PoseValueNames(c);
    for (size_t i = 0; i < good.size(); ++i) {
      for (double bad : {std::nan(""), inf, -inf}) {
        std::vector<double> values = good;
        values[i] = bad;
        EXPECT_EQ(ParseError(c, values),
                  "value " + std::to_string(i) + " (" + names[i] + ") is not a finite number");
      }
    }
  }
}

TEST(PoseErrorTest, NullErrorPointerAllowed) {
  Eigen::Isometry3d pose;
  EXPECT_FALSE(PoseFromValues(PoseConvention::kKukaXyzabc, {1, 2}, 1.0, &pose, nullptr));
  EXPECT_TRUE(PoseFromValues(PoseConvention::kKukaXyzabc, {1, 2, 3, 4, 5, 6}, 1.0, &pose, nullptr));
}

TEST(PoseErrorTest, BadLengthFactorRejected) {
  Eigen::Isometry3d pose;
  std::string error;
  for (double factor : {0.0, -1.0, std::nan("")}) {
    EXPECT_FALSE(
        PoseFromValues(PoseConvention::kKukaXyzabc, {1, 2, 3, 4, 5, 6}, factor, &pose, &error));
  }
}

}  // namespace
}  // namespace spherecal
