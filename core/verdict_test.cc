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

TEST(VerdictTest, HeadlineNamesTheLevelAndTheFirstReason) {
  Verdict v;
  EXPECT_EQ(v.Headline(), "PASS");
  v.Add(VerdictLevel::kWarn, "a mild one");
  v.Add(VerdictLevel::kFail, "the worst");
  EXPECT_EQ(v.level, VerdictLevel::kFail);
  EXPECT_EQ(v.reasons.front(), "fail: the worst");
  EXPECT_EQ(v.Headline(), "FAIL: the worst (+1 more)");
  Verdict read;  // As read from a result.json: reasons without a prefix, even short ones.
  read.level = VerdictLevel::kWarn;
  read.reasons = {"x"};
  EXPECT_EQ(read.Headline(), "WARN: x");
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

double TranslationError(const CalibrationResult& r, const SimulationTruth& t) {
  return (r.solution.flange_from_sensor.translation() - t.flange_from_sensor.translation()).norm();
}

TEST(VerdictTest, ProfileScaleErrorFails) {
  for (unsigned seed = 1; seed <= 8; ++seed) {
    SimulatorOptions o;
    o.seed = seed;
    o.profile_scale_error = 0.005;
    EXPECT_EQ(LevelOf(o), VerdictLevel::kFail) << "scale, seed " << seed;
  }
}

// Wrong sides written in session.json (never changed by the search), and a profile shifted by
// 50 mm (issue 20 #9: 177 deg and 82 mm off with exit 0 before): the robust solve sets those
// samples aside and names them, the result stays as good as without them, the verdict warns.
TEST(VerdictTest, GrossOutliersAreSetAsideNamedAndNeverPass) {
  for (unsigned seed = 1; seed <= 6; ++seed) {
    SimulatorOptions w;
    w.seed = seed;
    w.extra_orientations = 6;
    w.record_side = true;
    SimulatedSession s = Simulate(w);
    const CalibrationResult clean = Calibrate(s.session, CalibrationOptions());
    // Planes at r/R 0.82-0.92: a wrong side there moves the centre by 27-40 mm.
    std::vector<size_t> bad = {2, 13, 22};
    for (size_t i : bad) s.session.samples[i].side = -*s.session.samples[i].side;
    for (auto& p : s.session.samples[26].profile) p += Eigen::Vector2d(50.0, 0.0);
    bad.push_back(26);
    const CalibrationResult r = Calibrate(s.session, CalibrationOptions());
    EXPECT_NE(r.verdict.level, VerdictLevel::kPass) << "seed " << seed;
    for (size_t i : bad) {
      EXPECT_EQ(r.samples[i].status, SampleStatus::kSolveRejected)
          << "seed " << seed << " " << r.samples[i].id;
      EXPECT_EQ(r.samples[i].reason.rfind("outlier", 0), 0u) << r.samples[i].reason;
    }
    EXPECT_LT(TranslationError(r, s.truth), 1.25 * TranslationError(clean, s.truth) + 0.05)
        << "seed " << seed;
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
