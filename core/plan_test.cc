// spherecal plan against the simulator's truth (issue 18): the plan's poses are feasible, its
// programs read back, and calibrations from it beat the paper's plan.
#include "core/plan.h"

#include <set>

#include <gtest/gtest.h>

#include "core/calibration.h"
#include "core/error.h"
#include "core/import.h"
#include "core/signs.h"

namespace spherecal {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

TEST(PlanTest, PosesAreSeenWithinTheLimitsAndKeepTranslationGroups) {
  const PlanCell cell = SimulatedPlanCell();
  PlanOptions o;
  o.samples = 24;
  o.max_tilt_deg = 35;
  o.candidates = 3000;
  const Eigen::Vector3d start = cell.start.translation();
  o.box = Eigen::AlignedBox3d(start - Eigen::Vector3d(300, 300, 200),
                              start + Eigen::Vector3d(300, 300, 200));
  const Plan plan = MakePlan(cell, o);
  ASSERT_EQ(plan.poses.size(), 24u);
  std::set<std::string> ids;
  std::map<std::string, int> groups;
  for (size_t i = 0; i < plan.poses.size(); ++i) {
    const PlannedPose& p = plan.poses[i];
    EXPECT_TRUE(ids.insert(p.id).second) << p.id;
    ++groups[p.group];
    const auto ratio = ExpectedRatio(cell, o, p.base_from_flange);
    ASSERT_TRUE(ratio.has_value()) << p.id;
    EXPECT_NEAR(*ratio, plan.r_over_R[i], 1e-12);
    EXPECT_GE(*ratio, 0.3);
    EXPECT_LE(*ratio, 0.97);
    const double tilt =
        Eigen::AngleAxisd(cell.start.linear().transpose() * p.base_from_flange.linear()).angle();
    EXPECT_LE(tilt, 35.0 * kDeg + 1e-9) << p.id;
    EXPECT_TRUE(o.box->contains(p.base_from_flange.translation())) << p.id;
  }
  int translation_groups = 0;
  for (const auto& [g, n] : groups) translation_groups += n >= 3;
  EXPECT_EQ(translation_groups, 3);  // The paper's method runs on it.
  // Within a group only the position changes.
  for (size_t i = 1; i < plan.poses.size(); ++i) {
    if (plan.poses[i].group != plan.poses[i - 1].group) continue;
    EXPECT_LT(Eigen::AngleAxisd(plan.poses[i].base_from_flange.linear().transpose() *
                                plan.poses[i - 1].base_from_flange.linear())
                  .angle(),
              1e-9);
  }
  for (int k = 0; k < 6; ++k) {
    EXPECT_TRUE(std::isfinite(plan.predicted_std[k]));
    EXPECT_LT(plan.predicted_std[k], plan.paper_plan_std[k] * 1.05) << k;
  }
}

// The RMS error per component of calibrations (default method) from `poses` against the
// simulator's truth over `seeds` seeds: rotation deg, translation mm.
Eigen::Matrix<double, 6, 1> AchievedRms(const std::vector<PlannedPose>& poses, unsigned first,
                                        int seeds) {
  Eigen::Matrix<double, 6, 1> sq = Eigen::Matrix<double, 6, 1>::Zero();
  for (int k = 0; k < seeds; ++k) {
    SimulatorOptions so;
    so.preset = "given";
    so.seed = first + static_cast<unsigned>(k);
    for (const PlannedPose& p : poses) {
      so.given_poses.push_back(p.base_from_flange);
      so.given_ids.push_back(p.id);
      so.given_groups.push_back(p.group);
    }
    const SimulatedSession s = Simulate(so);
    const CalibrationResult r = Calibrate(s.session, CalibrationOptions());
    const HandEyeMove e = MoveOf(s.truth.flange_from_sensor, r.solution.flange_from_sensor,
                                 Eigen::Matrix<double, 6, 1>::Ones());
    sq.head<3>() += e.rotation_deg.cwiseAbs2();
    sq.tail<3>() += e.translation_mm.cwiseAbs2();
  }
  return (sq / seeds).cwiseSqrt();
}

// Simulated calibrations from the plan against the truth: more accurate than the paper's plan
// with as many poses, and the predicted 1 sigma of the right size (README: 100 seeds).
TEST(PlanTest, CalibrationsFromThePlanBeatThePaperPlanAgainstTheTruth) {
  const PlanCell cell = SimulatedPlanCell();
  PlanOptions o;
  o.samples = 30;
  const Plan plan = MakePlan(cell, o);
  const std::vector<PlannedPose> paper = PaperPlan(cell, o, 30);
  const int seeds = 8;
  const Eigen::Matrix<double, 6, 1> ours = AchievedRms(plan.poses, 9001, seeds);
  const Eigen::Matrix<double, 6, 1> theirs = AchievedRms(paper, 9001, seeds);
  // The RMS of the error's norm: the norm of the per-component RMS.
  const double rms_t = ours.tail<3>().norm(), rms_r = ours.head<3>().norm();
  EXPECT_LT(rms_t, 0.75 * theirs.tail<3>().norm());
  EXPECT_LT(rms_r, 0.75 * theirs.head<3>().norm());
  // The predicted 1 sigma (norm over the axes) within a factor of 2 of the achieved RMS.
  EXPECT_GT(plan.predicted_std.tail<3>().norm(), 0.5 * rms_t);
  EXPECT_LT(plan.predicted_std.tail<3>().norm(), 2.0 * rms_t);
  EXPECT_GT(plan.predicted_std.head<3>().norm(), 0.5 * rms_r);
  EXPECT_LT(plan.predicted_std.head<3>().norm(), 2.0 * rms_r);
}

// The predicted 1 sigma per component (the default method's, under the simulator's error
// model) against the achieved RMS error per component over 200 seeds not used elsewhere: within
// +-25% for the plans of 30 and 12 poses and for the paper's plan of 30 (here 0.89-1.11; over
// 100 seeds the RMS itself scatters by 7-10%: README, 0.80-1.26 over six ranges of 100; the
// earlier model, an isotropic gradient on the optimal estimator's information, predicted tz
// 2.1x and rx 0.72x the achieved).
TEST(PlanTest, PredictedSigmaIsTheAchievedErrorPerComponent) {
  const PlanCell cell = SimulatedPlanCell();
  const char* names[] = {"rx", "ry", "rz", "tx", "ty", "tz"};
  for (const int samples : {30, 12}) {
    PlanOptions o;
    o.samples = samples;
    const Plan plan = MakePlan(cell, o);
    const Eigen::Matrix<double, 6, 1> achieved = AchievedRms(plan.poses, 60001, 200);
    for (int k = 0; k < 6; ++k) {
      EXPECT_GT(plan.predicted_std[k], 0.75 * achieved[k]) << "N = " << samples << " " << names[k];
      EXPECT_LT(plan.predicted_std[k], 1.25 * achieved[k]) << "N = " << samples << " " << names[k];
    }
    if (samples != 30) continue;
    const Eigen::Matrix<double, 6, 1> paper = AchievedRms(PaperPlan(cell, o, 30), 60001, 200);
    for (int k = 0; k < 6; ++k) {
      EXPECT_GT(plan.paper_plan_std[k], 0.75 * paper[k]) << "paper's plan " << names[k];
      EXPECT_LT(plan.paper_plan_std[k], 1.25 * paper[k]) << "paper's plan " << names[k];
    }
  }
}

TEST(PlanTest, EveryProgramReadsBackAsThePlan) {
  const PlanCell cell = SimulatedPlanCell();
  PlanOptions o;
  o.samples = 12;
  o.candidates = 1000;
  const Plan plan = MakePlan(cell, o);
  for (ProgramFormat f : AllProgramFormats()) {
    const std::vector<ProgramFile> files = WriteProgram(f, plan.poses, "spherecal_plan");
    std::optional<CompanionText> dat;
    if (files.size() == 2) dat = CompanionText{files[1].text, files[1].name};
    const PoseFile read = ParsePoseText(files[0].text, files[0].name, PoseImportOptions(), dat);
    const std::vector<ImportedPose> poses = read.Ordered();
    ASSERT_EQ(poses.size(), plan.poses.size()) << ProgramFormatName(f);
    EXPECT_TRUE(read.warnings.empty()) << ProgramFormatName(f) << ": " << read.warnings[0];
    for (size_t i = 0; i < poses.size(); ++i) {
      const Eigen::Isometry3d& want = plan.poses[i].base_from_flange;
      EXPECT_LT((poses[i].transform.translation() - want.translation()).norm(), 1e-3);
      EXPECT_LT(Eigen::AngleAxisd(poses[i].transform.linear().transpose() * want.linear()).angle(),
                1e-4 * kDeg);
    }
  }
}

TEST(PlanTest, ImpossibleLimitsAndBadOptionsAreRefusedWithWhatToChange) {
  const PlanCell cell = SimulatedPlanCell();
  PlanOptions o;
  o.candidates = 500;
  o.box = Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 1));
  try {
    MakePlan(cell, o);
    ADD_FAILURE() << "no error";
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("--box"), std::string::npos) << e.what();
  }
  PlanCell blind = cell;
  blind.start.translation() += Eigen::Vector3d(0, 0, 500);  // The plane misses the sphere.
  blind.start.linear() = blind.start.linear() * Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitY());
  EXPECT_THROW(MakePlan(blind, PlanOptions()), CalibrationError);
  PlanOptions bad;
  bad.samples = 2;
  EXPECT_THROW(MakePlan(cell, bad), InputError);
  bad = PlanOptions();
  bad.depth = std::array<double, 2>{400, 100};
  EXPECT_THROW(MakePlan(cell, bad), InputError);
}

}  // namespace
}  // namespace spherecal
