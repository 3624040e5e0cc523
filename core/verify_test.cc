// Verify against the simulator's truth (issue 18): a reference from a calibration of a
// simulated paper cell, checked with short sessions of the same cell at random orientations,
// the hand-eye as calibrated and moved.
#include "core/verify.h"

#include <gtest/gtest.h>

#include "core/calibration.h"
#include "core/error.h"
#include "core/result_io.h"
#include "core/simulator.h"

namespace spherecal {
namespace {

struct Cell {
  Session calibration;
  ReferenceHandEye reference;
};

Cell Reference(unsigned seed) {
  SimulatorOptions o;
  o.seed = seed;
  const SimulatedSession s = Simulate(o);
  const CalibrationResult r = Calibrate(s.session, CalibrationOptions());
  return {s.session, ReferenceFromJson(ResultToJson(s.session, r), s.session, "result.json")};
}

SimulatedSession Check(unsigned seed, double mm, double deg, int poses = 5) {
  SimulatorOptions o;
  o.preset = "verify";
  o.seed = seed;
  o.extra_orientations = poses;
  o.move_mm = mm;
  o.move_deg = deg;
  return Simulate(o);
}

TEST(VerifyTest, ReferenceFromResultJsonKeepsTheCovariance) {
  const Cell cell = Reference(3001);
  EXPECT_TRUE(cell.reference.has_sphere);
  // The calibration's sphere centre is within a few sigma of the truth (1253.65, -12.48, 599.8).
  EXPECT_NEAR(cell.reference.sphere_center.x(),
              Simulate(SimulatorOptions()).truth.sphere_center.x(), 1.0);
  // Correlations are kept: rotation about the flange axes and translation are coupled.
  const auto& c = cell.reference.covariance;
  const double rho = c(1, 3) / std::sqrt(c(1, 1) * c(3, 3));
  EXPECT_GT(std::abs(rho), 0.3);
  EXPECT_GT(cell.reference.robot_sigma_mm, 0.0);
}

TEST(VerifyTest, UnmovedPassesMovedIsFlaggedAndTheChangeIsWithinTwoSigmaOfTheTruth) {
  int valid = 0, flagged = 0, within = 0, runs = 0;
  for (unsigned k = 0; k < 8; ++k) {
    const Cell cell = Reference(3001 + k);
    const VerifyResult still = Verify(Check(5001 + k, 0, 0).session, cell.reference);
    valid += still.level == VerifyLevel::kStillValid;
    const SimulatedSession moved = Check(5001 + k, 0.5, 0.1);
    const VerifyResult m = Verify(moved.session, cell.reference);
    flagged += m.level == VerifyLevel::kMoved;
    const HandEyeMove truth =
        MoveOf(cell.reference.flange_from_sensor, moved.truth.flange_from_sensor, m.change_sigma);
    bool inside = true;
    for (int a = 0; a < 3; ++a) {
      inside &= std::abs(m.change.rotation_deg[a] - truth.rotation_deg[a]) <= 2 * m.change_sigma[a];
      inside &= std::abs(m.change.translation_mm[a] - truth.translation_mm[a]) <=
                2 * m.change_sigma[3 + a];
    }
    within += inside;
    ++runs;
    // Every used pose's side is the true one (the verify preset records none).
    for (size_t i = 0; i < m.samples.size(); ++i) {
      if (m.samples[i].used) {
        // Where the plane is near the centre (r/R ~ 1) both sides fit and the choice barely
        // matters; elsewhere the two candidate centres are 2 R sqrt(1 - (r/R)^2) apart.
        if (m.samples[i].r_over_R < 0.98) {
          EXPECT_EQ(m.samples[i].side, moved.truth.sides[i])
              << k << " " << i << " r/R " << m.samples[i].r_over_R;
        }
      }
    }
  }
  // README (spherecal_verify_study 50): 49/50, 49/50 and 48/50.
  EXPECT_GE(valid, 7);
  EXPECT_GE(flagged, 7);
  EXPECT_GE(within, 7);
}

TEST(VerifyTest, ALargeMoveIsFlaggedWithTheSphereFreeOrATypedHandEye) {
  const Cell cell = Reference(3002);
  const SimulatedSession moved = Check(5002, 3.0, 0.6, 8);
  VerifyOptions free;
  free.sphere_moved = true;
  EXPECT_EQ(Verify(moved.session, cell.reference, free).level, VerifyLevel::kMoved);
  // The controller's tool frame typed as KUKA X Y Z A B C, exact: the sphere is then free.
  const std::vector<double> v =
      ValuesFromPose(PoseConvention::kKukaXyzabc, cell.reference.flange_from_sensor, 1.0);
  const ReferenceHandEye typed = ReferenceFromValues(v, PoseConvention::kKukaXyzabc, "mm");
  EXPECT_FALSE(typed.has_sphere);
  const VerifyResult r = Verify(moved.session, typed);
  EXPECT_EQ(r.level, VerifyLevel::kMoved);
  EXPECT_TRUE(r.sphere_free);
  // With the centre free, 5 poses cannot vouch for a 0.5 mm / 0.1 deg move: inconclusive, not
  // still valid (spherecal_verify_study 50 5 sphere-moved: a 0.5 mm move then passes the test
  // in half the seeds).
  const VerifyResult weak = Verify(Check(5002, 0, 0).session, cell.reference, free);
  EXPECT_EQ(weak.level, VerifyLevel::kInconclusive) << weak.headline;
  EXPECT_LT(weak.power, 0.9);
  // With the sphere where the calibration found it, the same poses see such a move.
  EXPECT_GT(Verify(Check(5002, 0, 0).session, cell.reference).power, 0.9);
  // Unmoved, the typed hand-eye is not called moved (it is still valid or inconclusive: with the
  // sphere free 5 poses see a 0.5 mm move poorly).
  EXPECT_NE(Verify(Check(5002, 0, 0).session, typed).level, VerifyLevel::kMoved);
}

TEST(VerifyTest, APoseFarOffIsNamed) {
  const Cell cell = Reference(3003);
  SimulatedSession check = Check(5003, 0, 0, 6);
  // The third pose as commanded 3 mm elsewhere (a wrong pose in the program).
  check.session.samples[2].base_from_flange.translation() += Eigen::Vector3d(3.0, 0, 0);
  const VerifyResult r = Verify(check.session, cell.reference);
  EXPECT_EQ(r.level, VerifyLevel::kMoved);
  EXPECT_NE(r.headline.find("not confirmed"), std::string::npos) << r.headline;
  EXPECT_NE(r.headline.find(check.session.samples[2].id), std::string::npos) << r.headline;
}

TEST(VerifyTest, FewerThanThreePosesAndBadReferencesAreRefused) {
  const Cell cell = Reference(3004);
  const SimulatedSession two = Check(5004, 0, 0, 2);
  EXPECT_THROW(Verify(two.session, cell.reference), CalibrationError);
  const SimulatedSession check = Check(5004, 0, 0, 5);
  nlohmann::json j =
      ResultToJson(cell.calibration, Calibrate(cell.calibration, CalibrationOptions()));
  auto message = [&](nlohmann::json bad) {
    try {
      ReferenceFromJson(bad, check.session, "old.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  nlohmann::json bad = j;
  bad["format"] = "spherecal-session/1";
  EXPECT_NE(message(bad).find("old.json: format"), std::string::npos) << message(bad);
  bad = j;
  bad["units"] = "m";
  EXPECT_NE(message(bad).find("old.json: units: the result is in m but the session in mm"),
            std::string::npos)
      << message(bad);
  bad = j;
  bad["pose_convention"] = "fanuc_xyzwpr";
  EXPECT_NE(message(bad).find("old.json: pose_convention"), std::string::npos) << message(bad);
  bad = j;
  bad["hand_eye"]["matrix"][0][0] = 2.0;
  EXPECT_NE(message(bad).find("old.json: hand_eye.matrix: expected a rigid transform"),
            std::string::npos)
      << message(bad);
  bad = j;
  bad["covariance"]["matrix"][0][0] = -1.0;
  EXPECT_NE(message(bad).find("old.json: covariance.matrix: expected a covariance"),
            std::string::npos)
      << message(bad);
  bad = j;
  bad["covariance"]["matrix"][4][4] = std::nan("");
  EXPECT_NE(message(bad).find("old.json: covariance.matrix"), std::string::npos) << message(bad);
  bad = j;
  bad["diagnostics"]["robot_sigma_from_data"] = 1e200;
  EXPECT_NE(message(bad).find("old.json: diagnostics.robot_sigma_from_data"), std::string::npos)
      << message(bad);
  bad = j;
  bad["profile_axes"] = {"z", "y"};
  EXPECT_NE(message(bad).find("old.json: profile_axes"), std::string::npos) << message(bad);
  bad = j;
  bad["hand_eye"]["matrix"][0][3] = 1e12;
  EXPECT_NE(message(bad).find("old.json: hand_eye.matrix: a translation beyond"), std::string::npos)
      << message(bad);
  bad = j;
  bad["sphere"]["center"] = "here";
  EXPECT_NE(message(bad).find("old.json: sphere.center"), std::string::npos) << message(bad);
  bad = j;
  bad["hand_eye"].erase("matrix");
  EXPECT_NE(message(bad).find("old.json: hand_eye: missing field 'matrix'"), std::string::npos)
      << message(bad);
  EXPECT_THROW(ReferenceFromValues({1, 2, 3}, PoseConvention::kKukaXyzabc, "mm"), InputError);
  VerifyOptions o;
  o.false_alarm = 0.7;
  EXPECT_THROW(Verify(check.session, cell.reference, o), InputError);
}

}  // namespace
}  // namespace spherecal
