// The verdict against the simulator's truth (issue 15): good cells pass, faulty ones do not.
#include "core/verdict.h"

#include <gtest/gtest.h>

#include "core/calibration.h"
#include "core/simulator.h"

namespace spherecal {
namespace {

VerdictLevel LevelOf(const SimulatorOptions& o) {
  return Calibrate(Simulate(o).session, CalibrationOptions()).verdict.level;
}

TEST(VerdictTest, Chi2QuantileMatchesTables) {
  EXPECT_NEAR(Chi2Quantile(3, 0.99), 11.345, 0.12);
  EXPECT_NEAR(Chi2Quantile(80, 0.999), 124.84, 1.0);
  EXPECT_NEAR(Chi2Quantile(100, 0.999), 149.45, 1.2);
  EXPECT_NEAR(Chi2Quantile(10, 0.95), 18.307, 0.2);
}

TEST(VerdictTest, GoodCellsPassInNineOfTenSeeds) {
  for (int extra : {0, 6}) {
    int passed = 0;
    for (unsigned seed = 1; seed <= 20; ++seed) {
      SimulatorOptions o;
      o.seed = 2000 + seed;
      o.extra_orientations = extra;
      passed += LevelOf(o) == VerdictLevel::kPass;
    }
    EXPECT_GE(passed, 18) << extra << " extra orientations";
  }
}

TEST(VerdictTest, RadiusOffByThreePercentFails) {
  for (unsigned seed = 1; seed <= 8; ++seed) {
    SimulatorOptions o;
    o.seed = seed;
    o.radius_error = 0.03;
    const CalibrationResult r = Calibrate(Simulate(o).session, CalibrationOptions());
    EXPECT_EQ(r.verdict.level, VerdictLevel::kFail) << "seed " << seed;
    ASSERT_FALSE(r.verdict.reasons.empty());
    bool names_radius = false;
    for (const auto& reason : r.verdict.reasons) {
      names_radius = names_radius || reason.find("radius") != std::string::npos;
    }
    EXPECT_TRUE(names_radius) << r.verdict.reasons.front();
  }
}

TEST(VerdictTest, ProfileScaleErrorAndWrongSidesDoNotPass) {
  for (unsigned seed = 1; seed <= 8; ++seed) {
    SimulatorOptions o;
    o.seed = seed;
    o.profile_scale_error = 0.005;
    EXPECT_EQ(LevelOf(o), VerdictLevel::kFail) << "scale, seed " << seed;
    SimulatorOptions w;
    w.seed = seed;
    w.extra_orientations = 6;
    w.record_side = true;
    SimulatedSession s = Simulate(w);
    for (int k = 0; k < 3; ++k) {
      auto& sample = s.session.samples[5 + 7 * k];
      sample.side = -*sample.side;
    }
    EXPECT_EQ(Calibrate(s.session, CalibrationOptions()).verdict.level, VerdictLevel::kFail)
        << "sides, seed " << seed;
  }
}

TEST(VerdictTest, TargetTurnsALargeSigmaIntoAFailure) {
  SimulatorOptions o;
  o.seed = 4;
  const Session session = Simulate(o).session;
  CalibrationOptions options;
  options.verdict.target_mm = 0.001;
  options.verdict.target_deg = 0.0001;
  const CalibrationResult r = Calibrate(session, options);
  EXPECT_EQ(r.verdict.level, VerdictLevel::kFail);
  EXPECT_NE(r.verdict.reasons.front().find("target"), std::string::npos);
}

// The joint method's sigma is the sensor noise only: never a silent pass.
TEST(VerdictTest, MethodsWithoutCalibratedSigmaSayIt) {
  SimulatorOptions o;
  o.seed = 5;
  const Session session = Simulate(o).session;
  for (const char* method : {"joint", "closed_form", "paper"}) {
    CalibrationOptions options;
    options.method = method;
    const CalibrationResult r = Calibrate(session, options);
    EXPECT_NE(r.verdict.level, VerdictLevel::kPass) << method;
    EXPECT_FALSE(r.sigma_includes_robot) << method;
  }
}

}  // namespace
}  // namespace spherecal
