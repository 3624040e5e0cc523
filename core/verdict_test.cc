// The verdict against the simulator's truth (issue 15): good cells pass, faulty ones do not.
#include "core/verdict.h"

#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "core/calibration.h"
#include "core/error.h"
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

// A sample's influence (how far leaving it out moves the hand-eye, in sigma) agrees with a
// re-solve of the default method without it, for the most influential sample of each cell.
TEST(VerdictTest, InfluenceAgreesWithAReSolveWithoutTheSample) {
  for (const bool near_centre : {false, true}) {
    for (unsigned seed = 1; seed <= 6; ++seed) {
      SimulatorOptions o;
      o.seed = seed;
      o.extra_orientations = near_centre ? 0 : 1;
      if (near_centre) {
        o.preset = "near-centre";
        o.steps_per_group = 6;
      }
      const SimulatedSession s = Simulate(o);
      const CalibrationResult r = Calibrate(s.session, CalibrationOptions());
      size_t top = 0;
      for (size_t i = 0; i < r.samples.size(); ++i) {
        if (r.samples[i].influence_sigma > r.samples[top].influence_sigma) top = i;
      }
      CalibrationOptions without;
      without.operator_rejected.insert(r.samples[top].id);
      const CalibrationResult w = Calibrate(s.session, without);
      const Eigen::Isometry3d& a = r.solution.flange_from_sensor;
      const Eigen::Isometry3d& b = w.solution.flange_from_sensor;
      const Eigen::AngleAxisd turn(b.linear() * a.linear().transpose());
      const Eigen::Vector3d dw = turn.angle() * turn.axis() * 180.0 / 3.14159265358979323846;
      const Eigen::Vector3d dt = b.translation() - a.translation();
      double moved = 0.0;
      for (int k = 0; k < 3; ++k) {
        moved = std::max(moved, std::abs(dw[k]) / r.judged_sigma[k]);
        moved = std::max(moved, std::abs(dt[k]) / r.judged_sigma[3 + k]);
      }
      EXPECT_NEAR(r.samples[top].influence_sigma, moved, 0.35 + 0.35 * moved)
          << (near_centre ? "near-centre" : "paper + 1") << " seed " << seed << " "
          << r.samples[top].id;
    }
  }
}

// Two orientations leave the translation along their relative rotation axis undetermined; a
// single sample at a third orientation is all that fixes it. Leaving it out leaves the
// hand-eye undetermined: the verdict fails and names it (never a small influence).
TEST(VerdictTest, ASampleTheResultRestsOnFailsAsUndetermined) {
  for (unsigned seed = 1; seed <= 4; ++seed) {
    SimulatorOptions o;
    o.seed = seed;
    Session session = Simulate(o).session;
    std::vector<Sample> kept;
    std::string lone;
    for (const Sample& sample : session.samples) {
      if (sample.group != "z") {
        kept.push_back(sample);
      } else if (lone.empty() && sample.id == "z03") {
        kept.push_back(sample);
        kept.back().group = "";  // Alone at its orientation.
        lone = sample.id;
      }
    }
    ASSERT_FALSE(lone.empty());
    session.samples = kept;
    CalibrationResult r;
    try {
      r = Calibrate(session, CalibrationOptions());
    } catch (const CalibrationError& e) {
      ADD_FAILURE() << "seed " << seed << ": " << e.what();
      continue;
    }
    EXPECT_EQ(r.verdict.level, VerdictLevel::kFail) << "seed " << seed;
    bool named = false;
    for (const std::string& reason : r.verdict.reasons) {
      named = named || (reason.find("leaving out " + lone) != std::string::npos &&
                        reason.find("undetermined") != std::string::npos);
    }
    EXPECT_TRUE(named) << "seed " << seed << ": " << r.verdict.Headline();
  }
}

// A sensor bumped on the flange (1 mm, 0.2 deg) after half the samples: 3 of 20 seeds passed
// before the split test. Now none of these passes, and where the split test speaks it names
// the first bumped sample the solve used.
TEST(VerdictTest, SensorBumpedHalfWayDoesNotPassAndTheSplitIsNamed) {
  int named = 0;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    SimulatorOptions o;
    o.seed = 300 + seed;
    o.bump_mm = 1.0;
    o.bump_deg = 0.2;
    const SimulatedSession s = Simulate(o);
    const CalibrationResult r = Calibrate(s.session, CalibrationOptions());
    EXPECT_NE(r.verdict.level, VerdictLevel::kPass) << "seed " << o.seed;
    // The bump comes with the sample of index ceil(n / 2) (simulator.cc).
    size_t first = (r.samples.size() + 1) / 2;
    while (first < r.samples.size() && r.samples[first].status != SampleStatus::kUsed) ++first;
    ASSERT_LT(first, r.samples.size());
    for (const std::string& reason : r.verdict.reasons) {
      if (reason.find("do not fit one hand-eye and one sphere") == std::string::npos) continue;
      EXPECT_NE(reason.find("the samples from " + r.samples[first].id + " on"), std::string::npos)
          << "seed " << o.seed << ": " << reason;
      ++named;
    }
  }
  EXPECT_GE(named, 5);
}

// The split test's statistic on good cells where the robot errs alike at one orientation (the
// simulator's per-orientation offset and smooth error): below its warning limit in 19 of 20
// seeds.
TEST(VerdictTest, SplitTestHoldsOnGoodCellsWithCorrelatedRobotErrors) {
  int below = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    SimulatorOptions o;
    o.seed = 400 + seed;
    o.sensor_noise_mm = 0.01;
    o.robot_error_mm = 0.25;
    const CalibrationResult r = Calibrate(Simulate(o).session, CalibrationOptions());
    bool split = false;
    for (const std::string& reason : r.verdict.reasons) {
      split = split || reason.find("do not fit one hand-eye and one sphere") != std::string::npos;
    }
    below += !split;
  }
  EXPECT_GE(below, 19);
}

// Wrong sides written in session.json (never changed by the search), and a profile shifted by
// 50 mm (issue 20 #9: 177 deg and 82 mm off with exit 0 before): the robust solve sets those
// samples aside and names them, the result stays as good as without them, the verdict warns.
// The paper cell with 6 single poses at other orientations, its sides written in session.json.
SimulatedSession CellWithSides(unsigned seed) {
  SimulatorOptions w;
  w.seed = seed;
  w.extra_orientations = 6;
  w.record_side = true;
  return Simulate(w);
}

TEST(VerdictTest, GrossOutliersAreSetAsideNamedAndNeverPass) {
  for (unsigned seed = 1; seed <= 6; ++seed) {
    SimulatedSession s = CellWithSides(seed);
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

// Issue 20 #9: two profile files swapped gave 30 mm / 7.3 deg with exit 0. Both are set aside
// and each is told whose pose its profile fits.
TEST(VerdictTest, SwappedProfilesAreSetAsideAndNamedAsSwapped) {
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const SimulatedSession s = CellWithSides(seed);
    const CalibrationResult clean = Calibrate(s.session, CalibrationOptions());
    const size_t n = s.session.samples.size();
    // Another orientation (centimetres apart), and the next pose of the same sweep (5 mm).
    for (const auto& [a, b] : std::vector<std::pair<size_t, size_t>>{{3, n - 2}, {3, 4}}) {
      Session session = s.session;
      auto& samples = session.samples;
      std::swap(samples[a].profile, samples[b].profile);
      std::swap(samples[a].side, samples[b].side);  // As the files carry them.
      const CalibrationResult r = Calibrate(session, CalibrationOptions());
      const std::string at =
          "seed " + std::to_string(seed) + " " + samples[a].id + "/" + samples[b].id;
      EXPECT_NE(r.verdict.level, VerdictLevel::kPass) << at;
      for (size_t i : {a, b}) {
        EXPECT_EQ(r.samples[i].status, SampleStatus::kSolveRejected) << at;
        EXPECT_NE(r.samples[i].reason.find("(swapped files?)"), std::string::npos)
            << at << ": " << r.samples[i].reason;
      }
      EXPECT_NE(r.samples[a].reason.find("fits the pose of " + samples[b].id), std::string::npos)
          << at;
      bool warned = false;
      for (const std::string& line : r.warnings) {
        warned = warned || line.find("the profiles of samples " + samples[a].id + " and " +
                                     samples[b].id + " look swapped") != std::string::npos;
      }
      EXPECT_TRUE(warned) << at;
      EXPECT_LT(TranslationError(r, s.truth), 1.25 * TranslationError(clean, s.truth) + 0.05) << at;
    }
  }
}

// Issue 20 #11: three profiles of 30 replaced by random points (each still gives an "arc" of
// 12-16 points) made the least-squares start, then the side search and the solve, fail with
// "the data do not show one sphere; check the radius and the convention". They are named, as
// corrupt, and the rest calibrates as without them.
TEST(VerdictTest, CorruptProfilesAreNamedNotBlamedOnTheRadius) {
  for (unsigned seed = 1; seed <= 6; ++seed) {
    SimulatorOptions w;
    w.seed = seed;
    const SimulatedSession s = Simulate(w);
    Session session = s.session;
    std::mt19937 random(seed);
    std::uniform_real_distribution<double> u(-30.0, 30.0);
    const std::vector<size_t> corrupt = {2, 11, 20};
    for (size_t i : corrupt) {
      session.samples[i].profile.clear();
      for (int k = 0; k < 300; ++k) session.samples[i].profile.emplace_back(u(random), u(random));
    }
    Session without = s.session;
    without.samples.clear();
    for (size_t i = 0; i < s.session.samples.size(); ++i) {
      if (std::find(corrupt.begin(), corrupt.end(), i) == corrupt.end()) {
        without.samples.push_back(s.session.samples[i]);
      }
    }
    const CalibrationResult clean = Calibrate(without, CalibrationOptions());
    CalibrationResult r;
    ASSERT_NO_THROW(r = Calibrate(session, CalibrationOptions())) << "seed " << seed;
    for (size_t i : corrupt) {
      const SampleResult& sr = r.samples[i];
      EXPECT_NE(sr.status, SampleStatus::kUsed) << "seed " << seed << " " << sr.id;
      if (sr.status == SampleStatus::kSolveRejected) {
        EXPECT_NE(sr.reason.find("corrupt or foreign profile?"), std::string::npos) << sr.reason;
      }
    }
    EXPECT_NE(r.verdict.level, VerdictLevel::kPass) << "seed " << seed;
    EXPECT_LT(TranslationError(r, s.truth), 1.25 * TranslationError(clean, s.truth) + 0.05)
        << "seed " << seed;
  }
}

// Two outliers that are not swapped are not called swapped.
TEST(VerdictTest, UnrelatedOutliersAreNotCalledSwapped) {
  for (unsigned seed = 1; seed <= 4; ++seed) {
    SimulatedSession s = CellWithSides(seed);
    for (auto& p : s.session.samples[5].profile) p += Eigen::Vector2d(40.0, 0.0);
    for (auto& p : s.session.samples[25].profile) p += Eigen::Vector2d(0.0, 30.0);
    const CalibrationResult r = Calibrate(s.session, CalibrationOptions());
    for (size_t i : {5, 25}) {
      EXPECT_EQ(r.samples[i].status, SampleStatus::kSolveRejected) << "seed " << seed;
      EXPECT_EQ(r.samples[i].reason.find("swapped"), std::string::npos) << r.samples[i].reason;
    }
  }
}

TEST(VerdictTest, TargetTurnsALargeSigmaIntoAFailure) {
  SimulatorOptions o;
  o.seed = 4;
  const Session session = Simulate(o).session;
  CalibrationOptions options;
  options.target_mm = 0.001;
  options.target_deg = 0.0001;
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
    options.method = ParseMethod(method, "method");
    const CalibrationResult r = Calibrate(session, options);
    EXPECT_NE(r.verdict.level, VerdictLevel::kPass) << method;
    EXPECT_FALSE(r.sigma_includes_robot) << method;
  }
}

}  // namespace
}  // namespace spherecal
