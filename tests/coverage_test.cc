// Honest uncertainty: over 100 simulated sessions per noise regime, each component of the true
// translation and rotation error falls inside the reported +-1 sigma in 60-76% of cases
// (a Gaussian gives 68%). Deterministic: fixed seeds.
#include <gtest/gtest.h>

#include "tests/study.h"

namespace spherecal {
namespace {

class CoverageTest : public ::testing::TestWithParam<int> {};

TEST_P(CoverageTest, DefaultMethodOneSigmaCovers60To76Percent) {
  const NoiseRegime regime = StudyRegimes()[GetParam()];
  const StudyResult r = RunStudy(regime, "eiv", 100);
  EXPECT_EQ(r.failed, 0) << regime.name;
  EXPECT_GE(r.coverage_translation, 0.60) << regime.name;
  EXPECT_LE(r.coverage_translation, 0.76) << regime.name;
  EXPECT_GE(r.coverage_rotation, 0.60) << regime.name;
  EXPECT_LE(r.coverage_rotation, 0.76) << regime.name;
}

INSTANTIATE_TEST_SUITE_P(Regimes, CoverageTest, ::testing::Range(0, 4));

// The default method is at least as accurate as the better of the paper's method and the point
// fit in each regime (with 5% slack for the finite number of sessions).
TEST(AccuracyTest, DefaultMethodIsAsGoodAsTheBetterBaseline) {
  for (const NoiseRegime& regime : StudyRegimes()) {
    const StudyResult eiv = RunStudy(regime, "eiv", 40);
    const StudyResult paper = RunStudy(regime, "paper", 40);
    const StudyResult joint = RunStudy(regime, "joint", 40);
    const double best_t = std::min(paper.rms_translation_mm, joint.rms_translation_mm);
    const double best_r = std::min(paper.rms_rotation_deg, joint.rms_rotation_deg);
    EXPECT_LE(eiv.rms_translation_mm, 1.05 * best_t) << regime.name;
    EXPECT_LE(eiv.rms_rotation_deg, 1.05 * best_r) << regime.name;
  }
}

}  // namespace
}  // namespace spherecal
